# fs::calibrate: the wearer's aim calibration behind `fingersight calibrate` (see README.md).
# The runtime's colour target finder on a clip or a camera; toml++ (header-only, as in
# firmware/src/config.cc) updates the wearer profile. Nothing in the runtime needs it.
fs_add_library(NAME calibrate SOURCES calibrate.cc colour.cc
  PUBLIC_DEPS fs::firmware fs::drivers fs::vision)

# Tests, beside the module (tools/calibrate/tests): the aim calibration on clips made in the
# test. fs_test_support is defined in tests/CMakeLists.txt (target names are global).
if(FS_BUILD_TESTS AND FS_WITH_VIDEO_FILES)
  fs_add_test(NAME fs_calibrate_test SOURCES tests/calibrate_test.cc
              DEPS fs::calibrate fs_test_support)
endif()
