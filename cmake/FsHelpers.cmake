# Small helpers so each folder's CMakeLists.txt stays a few lines long.

# Warnings for our own code only; third-party headers come in as SYSTEM.
set(FS_WARNINGS -Wall -Wextra -Werror -Wshadow -Wnon-virtual-dtor -Wold-style-cast
    -Wcast-align -Wunused -Woverloaded-virtual -Wnull-dereference -Wimplicit-fallthrough
    # GCC 12 at -O3 reports std::string concatenation inside libstdc++ as overlapping memcpy
    # (GCC bug 105329, a false positive). Clang (the fuzz build) has no such warning.
    $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)

# fs_add_library(NAME vision SOURCES a.cc b.cc DEPS fs::other PUBLIC_DEPS ...)
# builds fs_<NAME>, alias fs::<NAME>, public headers in <folder>/include.
function(fs_add_library)
  cmake_parse_arguments(A "" "NAME" "SOURCES;DEPS;PUBLIC_DEPS" ${ARGN})
  set(target fs_${A_NAME})
  if(A_SOURCES)
    add_library(${target} STATIC ${A_SOURCES})
    target_include_directories(${target} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_compile_options(${target} PRIVATE ${FS_WARNINGS})
    target_link_libraries(${target} PUBLIC ${A_PUBLIC_DEPS} PRIVATE ${A_DEPS})
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(${target} INTERFACE ${A_PUBLIC_DEPS})
  endif()
  add_library(fs::${A_NAME} ALIAS ${target})
endfunction()

# fs_add_executable(NAME fingersight SOURCES main.cc DEPS fs::firmware)
function(fs_add_executable)
  cmake_parse_arguments(A "" "NAME" "SOURCES;DEPS" ${ARGN})
  add_executable(${A_NAME} ${A_SOURCES})
  target_compile_options(${A_NAME} PRIVATE ${FS_WARNINGS})
  target_link_libraries(${A_NAME} PRIVATE ${A_DEPS})
endfunction()

# fs_add_test(NAME vision_test SOURCES a_test.cc DEPS fs::vision [NO_MAIN] [LABELS slow]
#             [FIXTURES suite])
# one GoogleTest executable, registered with ctest test by test.
function(fs_add_test)
  cmake_parse_arguments(A "NO_MAIN" "NAME" "SOURCES;DEPS;LABELS;FIXTURES" ${ARGN})
  add_executable(${A_NAME} ${A_SOURCES})
  target_compile_options(${A_NAME} PRIVATE ${FS_WARNINGS})
  if(A_NO_MAIN)
    target_link_libraries(${A_NAME} PRIVATE ${A_DEPS} GTest::gtest)
  else()
    target_link_libraries(${A_NAME} PRIVATE ${A_DEPS} GTest::gtest GTest::gtest_main)
  endif()
  set(properties "")
  if(A_LABELS)
    list(APPEND properties LABELS "${A_LABELS}")
  endif()
  if(A_FIXTURES)
    list(APPEND properties FIXTURES_REQUIRED "${A_FIXTURES}")
  endif()
  if(properties)
    set(properties PROPERTIES ${properties})
  endif()
  gtest_discover_tests(${A_NAME} DISCOVERY_TIMEOUT 60
                       WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} ${properties})
endfunction()
