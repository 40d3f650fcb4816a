# fs::vision — pure, allocation-free image kernels. Depends on base and the C++ library only.
fs_add_library(NAME vision SOURCES
  src/colour_learn.cc
  src/colour_row.cc
  src/components.cc
  src/edges.cc
  src/exposure.cc
  src/mean_window.cc
  src/morphology.cc
  src/status.cc
  src/support_map.cc
  src/target.cc
  src/tool_tracker.cc
  src/world_shift.cc
  PUBLIC_DEPS fs::base)

# Kernels against OpenCV on real and random images, and the tracker's behaviour; the support
# libraries (OpenCV views, real photos, the plain OpenCV reference) are in tests/.
if(FS_BUILD_TESTS)
  fs_add_test(NAME fs_vision_kernels_test SOURCES tests/vision_kernels_test.cc DEPS fs_test_support)
  fs_add_test(NAME fs_exposure_test SOURCES tests/exposure_test.cc DEPS fs_test_support)
  fs_add_test(NAME fs_colour_learn_test SOURCES tests/colour_learn_test.cc DEPS fs_test_support)
  fs_add_test(NAME fs_target_test SOURCES tests/target_test.cc
              DEPS fs_test_support fs_opencv_reference)
  fs_add_test(NAME fs_world_shift_test SOURCES tests/world_shift_test.cc DEPS fs_test_support)
  fs_add_test(NAME fs_support_map_test SOURCES tests/support_map_test.cc DEPS fs::vision)
  fs_add_test(NAME fs_tool_tracker_test SOURCES tests/tool_tracker_test.cc
              DEPS fs_test_support fs_opencv_reference)
endif()
