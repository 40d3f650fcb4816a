include(GoogleTest)

# Helpers shared by the tests (OpenCV views, real photos, packed masks).
add_library(fs_test_support STATIC support/test_images.cc support/synthetic.cc)
target_include_directories(fs_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(fs_test_support PRIVATE ${FS_WARNINGS})
target_link_libraries(fs_test_support PUBLIC fs::vision ${OpenCV_LIBS} GTest::gtest)

fs_add_test(NAME fs_vision_kernels_test SOURCES vision_kernels_test.cc DEPS fs_test_support)

add_library(fs_opencv_reference STATIC support/opencv_reference.cc)
target_include_directories(fs_opencv_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(fs_opencv_reference PRIVATE ${FS_WARNINGS})
target_link_libraries(fs_opencv_reference PUBLIC ${OpenCV_LIBS})

# Benchmarks: built with the tests, run by `tools/dev bench` (timing is never a unit test).
find_package(benchmark REQUIRED)
add_executable(fs_vision_bench bench/vision_bench.cc)
target_compile_options(fs_vision_bench PRIVATE ${FS_WARNINGS})
target_link_libraries(fs_vision_bench PRIVATE fs_test_support fs_opencv_reference benchmark::benchmark)

fs_add_test(NAME fs_tool_tracker_test SOURCES tool_tracker_test.cc
            DEPS fs_test_support fs_opencv_reference)

# The heap guard interposes malloc for its whole executable: keep it in a binary of its own.
fs_add_test(NAME fs_heap_test SOURCES heap_test.cc support/heap_guard.cc
            DEPS fs_test_support fs::firmware)

fs_add_test(NAME fs_scheduler_test SOURCES scheduler_test.cc DEPS fs::firmware)
fs_add_test(NAME fs_policy_test SOURCES policy_test.cc DEPS fs::firmware)
fs_add_test(NAME fs_config_test SOURCES config_test.cc DEPS fs::firmware)

# Whole runs on the generator's standard suite (about 45 s to make, once per test run).
set(FS_SUITE_DIR ${CMAKE_BINARY_DIR}/suite)
add_test(NAME fs_generate_suite COMMAND clipgen_tool --suite ${FS_SUITE_DIR})
set_tests_properties(fs_generate_suite PROPERTIES FIXTURES_SETUP suite TIMEOUT 900)
fs_add_test(NAME fs_whole_run_test SOURCES whole_run_test.cc DEPS fs::firmware FIXTURES suite)
target_compile_definitions(fs_whole_run_test PRIVATE FS_SUITE_DIR="${FS_SUITE_DIR}")
fs_add_test(NAME fs_bench_realtime_test SOURCES bench_realtime_test.cc
            DEPS fs::firmware fs_test_support)
