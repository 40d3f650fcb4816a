# fs::bench — the bench replay, ground truth and its comparison, clip time, the progress bar
# (see README.md). Host tooling on top of the board runtime; the board build has it too, where
# opening a video says to run the bench on the host.
fs_add_library(NAME bench SOURCES bench.cc progress_bar.cc truth.cc truth_file.cc
  PUBLIC_DEPS fs::firmware fs::drivers fs::vision fs::base
  DEPS nlohmann_json::nlohmann_json)
