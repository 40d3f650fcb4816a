# fs::vision — pure, allocation-free image kernels. Depends on nothing but the C++ library.
fs_add_library(NAME vision SOURCES
  src/components.cc
  src/mean_window.cc
  src/morphology.cc
  src/status.cc
  src/target.cc
  src/tool_tracker.cc)
