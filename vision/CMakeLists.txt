# fs::vision — pure, allocation-free image kernels. Depends on base and the C++ library only.
fs_add_library(NAME vision SOURCES
  src/components.cc
  src/mean_window.cc
  src/morphology.cc
  src/status.cc
  src/target.cc
  src/tool_tracker.cc
  PUBLIC_DEPS fs::base)
