include(GoogleTest)

# Tests that need video files (OpenCV videoio: clips made or replayed) build only with
# FS_WITH_VIDEO_FILES (the host); the board's cross build runs the rest under qemu-user.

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


add_library(fs_opencv_reference STATIC support/opencv_reference.cc)
target_include_directories(fs_opencv_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(fs_opencv_reference PRIVATE ${FS_WARNINGS})
target_link_libraries(fs_opencv_reference PUBLIC ${OpenCV_LIBS})

# Benchmarks: built with the tests, run by `tools/dev bench` (timing is never a unit test).
if(FS_WITH_VIDEO_FILES)
find_package(benchmark REQUIRED)
add_executable(fs_vision_bench bench/vision_bench.cc)
target_compile_options(fs_vision_bench PRIVATE ${FS_WARNINGS})
target_link_libraries(fs_vision_bench PRIVATE fs_test_support fs_opencv_reference benchmark::benchmark)
endif()


# FS_CAN_INTERPOSE (the top-level CMakeLists.txt): OFF under a sanitizer, whose runtime
# intercepts the same functions as the tests that interpose malloc, open or ioctl.

# The bench's tests (heap guard, whole runs on the suite, real time, truth) and the suite fixture
# are registered from tools/bench/CMakeLists.txt.

fs_add_test(NAME fs_study_test SOURCES study_test.cc DEPS fs::study fs::firmware)
# The drivers' tests (V4L2, GPIO, libcamera, RGB to I420) are registered from
# drivers/CMakeLists.txt; their kernel fakes are here, in support/fake_v4l2_kernel.* and
# support/fake_gpio_uapi.*.

# The firmware's tests (scheduler, pulse stats, policy, config, loop, faults) are registered from
# firmware/CMakeLists.txt.

# Faults injected through the driver interfaces into the real loop: the rig is shared by
# fs_fault_test (firmware/tests/fault_test.cc) and the fault report, which prints how fast the
# lines went off (real clock: a figure, run by `tools/dev faults`, never a test).
add_library(fs_fault_rig STATIC support/fault_rig.cc)
target_include_directories(fs_fault_rig PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(fs_fault_rig PRIVATE ${FS_WARNINGS})
target_link_libraries(fs_fault_rig PUBLIC fs::firmware fs_test_support)
add_executable(fs_fault_report bench/fault_report.cc)
target_compile_options(fs_fault_report PRIVATE ${FS_WARNINGS})
target_link_libraries(fs_fault_report PRIVATE fs_fault_rig)

# SIGTERM / SIGINT against the real binary: lines off and the edge log complete.
if(FS_WITH_VIDEO_FILES)
fs_add_test(NAME fs_signal_test SOURCES signal_test.cc DEPS fs::firmware nlohmann_json::nlohmann_json)
target_compile_definitions(fs_signal_test PRIVATE FS_FINGERSIGHT="$<TARGET_FILE:fingersight>"
                           FS_SAMPLE_CLIP="${CMAKE_BINARY_DIR}/clips/sample.avi")
add_dependencies(fs_signal_test fingersight fs_sample_clip)
endif()

# The parameter sweep on short generated clips; the aim calibration on clips made in the test.
if(FS_WITH_VIDEO_FILES)
fs_add_test(NAME fs_sweep_test SOURCES sweep_test.cc DEPS fs::sweep fs::clipgen)
fs_add_test(NAME fs_calibrate_test SOURCES calibrate_test.cc DEPS fs::calibrate fs_test_support)
endif()

if(FS_WITH_VIDEO_FILES)
# The bench's annotated video and stills on scenes made in the test (tools/annotate).
fs_add_test(NAME fs_annotate_test SOURCES annotate_test.cc
            DEPS fs::annotate fs::clipgen fs_test_support)
endif()

# The bad-input table against the real binary (host only: it writes clips with OpenCV).
if(FS_WITH_VIDEO_FILES)
  fs_add_test(NAME fs_bad_input_test SOURCES bad_input_test.cc DEPS ${OpenCV_LIBS})
  target_compile_definitions(fs_bad_input_test PRIVATE FS_FINGERSIGHT="$<TARGET_FILE:fingersight>"
                             FS_SAMPLE_CLIP="${CMAKE_BINARY_DIR}/clips/sample.avi")
  add_dependencies(fs_bad_input_test fingersight fs_sample_clip)
endif()
