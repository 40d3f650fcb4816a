cmake_minimum_required(VERSION 3.25)
project(fingersight VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(FsHelpers)

option(FS_BUILD_TESTS "Build unit tests, differential tests and benchmarks" ON)
# Video files (the bench, `camera.source = file`, the clip generator) need OpenCV videoio and
# imgcodecs: a host feature. The board build (preset rpi4-release) turns it
# off; `fingersight bench` then says to run the bench on the host.
# Sanitizers for the whole tree (presets host-asan, host-tsan): "address,undefined" or "thread".
set(FS_SANITIZE "" CACHE STRING "sanitizers to build with, e.g. address,undefined or thread")
if(FS_SANITIZE)
  add_compile_options(-fsanitize=${FS_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${FS_SANITIZE})
endif()
# Tests that interpose malloc, open or ioctl in their own executable cannot run under a
# sanitizer, whose runtime intercepts the same functions; the plain build runs them (drivers/ and
# tools/bench/ register such tests only when FS_CAN_INTERPOSE is ON).
if(FS_SANITIZE)
  set(FS_CAN_INTERPOSE OFF)
else()
  set(FS_CAN_INTERPOSE ON)
endif()
include(FsHardening)

option(FS_WITH_VIDEO_FILES "Video files in place of the camera (OpenCV videoio, imgcodecs)" ON)
option(FS_FUZZ "libFuzzer targets in tests/fuzz (clang; preset host-fuzz, tools/dev fuzz)" OFF)

# OpenCV is for video files, drawing and test oracles; the hot path does not use it.
include(FsOpenCV)
find_package(PkgConfig REQUIRED)
find_package(nlohmann_json REQUIRED)

if(FS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# Install rules without a component belong to the `fingersight` package (cmake/FsPackaging.cmake);
# the libcamera module is a package of its own.
set(CMAKE_INSTALL_DEFAULT_COMPONENT_NAME fingersight)

# Module order is the dependency order: base at the bottom; vision and drivers know nothing of
# each other; firmware wires them; tools sit on top, the fingersight program last. Each module's
# README says what it may use, and fs_add_library enforces it (cmake/FsHelpers.cmake).
add_subdirectory(base)
add_subdirectory(vision)
add_subdirectory(drivers)
add_subdirectory(board)
add_subdirectory(firmware)
add_subdirectory(tools)

if(FS_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(FS_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

fs_write_module_table()
include(FsPackaging)
