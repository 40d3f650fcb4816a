# fs::sweep: the tool-detection parameter sweep behind `fingersight sweep` (see README.md). Runs
# the runtime's own bench on every clip x (h, k); OpenCV draws the plot. Only the `fingersight`
# program links it. Without video files (the board's cross build: no imgcodecs) the PNG writer
# says to run the sweep on the host; the bench says the same about the clips first.
if(NOT DEFINED FS_WITH_VIDEO_FILES OR FS_WITH_VIDEO_FILES)
  set(FS_SWEEP_PNG_SOURCE png.cc)
else()
  set(FS_SWEEP_PNG_SOURCE png_stub.cc)
endif()
find_package(Threads REQUIRED)
fs_add_library(NAME sweep SOURCES report.cc sweep.cc ${FS_SWEEP_PNG_SOURCE}
  PUBLIC_DEPS fs::bench fs::firmware fs::drivers
  DEPS ${OpenCV_LIBS} Threads::Threads)

# Tests, beside the module (tools/sweep/tests): the parameter sweep on short generated clips.
if(FS_BUILD_TESTS AND FS_WITH_VIDEO_FILES)
  fs_add_test(NAME fs_sweep_test SOURCES tests/sweep_test.cc DEPS fs::sweep fs::clipgen)
endif()
