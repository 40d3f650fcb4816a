include(GoogleTest)

# Shared test code only. Each module's tests live beside it (base/tests, vision/tests,
# drivers/tests, firmware/tests, tools/<tool>/tests) and are registered from that module's
# CMakeLists.txt, which runs before this file: the targets defined here (fs_test_support,
# fs_opencv_reference, fs_fault_rig) are linked by name, resolved when the build is generated.
# The suite fixture (`suite`, FS_SUITE_DIR) is defined once, in tools/bench/CMakeLists.txt.
# Here: the support libraries (fakes, OpenCV views and reference, test images), the benchmarks
# and the fault report (bench/); the libFuzzer targets are in fuzz/ (FS_FUZZ).

# Helpers shared by the tests (OpenCV views, real photos, packed masks).
add_library(fs_test_support STATIC support/test_images.cc support/synthetic.cc)
target_include_directories(fs_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(fs_test_support PRIVATE ${FS_WARNINGS})
target_link_libraries(fs_test_support PUBLIC fs::vision ${OpenCV_LIBS} GTest::gtest)
if(FS_WITH_VIDEO_FILES)
  target_sources(fs_test_support PRIVATE support/real_photos.cc)
else()  # no imgcodecs: the photos (JPEG) through libjpeg
  find_package(JPEG REQUIRED)
  target_sources(fs_test_support PRIVATE support/real_photos_libjpeg.cc)
  target_link_libraries(fs_test_support PRIVATE JPEG::JPEG)
endif()

# The setup page's tests' HTTP client (raw sockets: a test sends malformed bytes as they are).
add_library(fs_http_client STATIC support/http_client.cc)
target_include_directories(fs_http_client PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(fs_http_client PRIVATE ${FS_WARNINGS})

# The browser test's DevTools client: Chromium on --remote-debugging-pipe, forked by the test.
add_library(fs_cdp_client STATIC support/cdp_client.cc)
target_include_directories(fs_cdp_client PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(fs_cdp_client PRIVATE ${FS_WARNINGS})
target_link_libraries(fs_cdp_client PUBLIC fs::base nlohmann_json::nlohmann_json)

add_library(fs_opencv_reference STATIC support/opencv_reference.cc)
target_include_directories(fs_opencv_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(fs_opencv_reference PRIVATE ${FS_WARNINGS})
target_link_libraries(fs_opencv_reference PUBLIC ${OpenCV_LIBS})

# Benchmarks: built with the tests, run by `tools/dev bench` (timing is never a unit test).
if(FS_WITH_VIDEO_FILES)
find_package(benchmark REQUIRED)
# The libcamera module's RGB to I420 conversion from its source, as its test takes it.
add_executable(fs_vision_bench bench/vision_bench.cc ${PROJECT_SOURCE_DIR}/drivers/src/rgb_to_i420.cc)
target_include_directories(fs_vision_bench PRIVATE ${PROJECT_SOURCE_DIR}/drivers/src)
target_compile_options(fs_vision_bench PRIVATE ${FS_WARNINGS})
target_link_libraries(fs_vision_bench PRIVATE fs_test_support fs_opencv_reference benchmark::benchmark)
# The same OpenCV steps as a whole program over a clip, for the ratio timed from outside both
# programs (tools/perf/whole_program.sh). It reads the clip through videoio: host only.
add_executable(fs_opencv_pipeline bench/opencv_pipeline.cc)
target_compile_options(fs_opencv_pipeline PRIVATE ${FS_WARNINGS})
target_link_libraries(fs_opencv_pipeline PRIVATE fs_opencv_reference fs::firmware)
# That it runs every frame of every pass of the sample clip (300 frames, 640x480); no time.
add_test(NAME fs_opencv_pipeline_runs
         COMMAND fs_opencv_pipeline --video ${CMAKE_BINARY_DIR}/clips/sample.avi --repeat 2)
set_tests_properties(fs_opencv_pipeline_runs PROPERTIES
                     PASS_REGULAR_EXPRESSION "frames processed 600 \\(2 x 300 frames, 640x480\\)")
endif()

# The drivers' tests (V4L2, GPIO, libcamera, RGB to I420) are registered from
# drivers/CMakeLists.txt; their kernel fakes are here, in support/fake_v4l2_kernel.* and
# support/fake_gpio_uapi.*, and the heap guard (support/heap_guard.*) that they and
# fs_heap_test (tools/bench/tests) interpose malloc with.

# Faults injected through the driver interfaces into the real loop: the rig is shared by
# fs_fault_test (firmware/tests/fault_test.cc) and the fault report, which prints how fast the
# lines went off (real clock: a figure, run by hand as build/<preset>/tests/fs_fault_report,
# never a test).
add_library(fs_fault_rig STATIC support/fault_rig.cc)
target_include_directories(fs_fault_rig PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(fs_fault_rig PRIVATE ${FS_WARNINGS})
target_link_libraries(fs_fault_rig PUBLIC fs::firmware fs_test_support)
add_executable(fs_fault_report bench/fault_report.cc)
target_compile_options(fs_fault_report PRIVATE ${FS_WARNINGS})
target_link_libraries(fs_fault_report PRIVATE fs_fault_rig)
