# fingersight — the program: CLI11 parsing in main.cc, one file per subcommand over the libraries.
find_package(CLI11 REQUIRED)
fs_add_executable(NAME fingersight SOURCES
  main.cc
  common.cc
  bench_command.cc
  calibrate_command.cc
  keys_command.cc
  list_cameras_command.cc
  run_command.cc
  safe_off_command.cc
  study_command.cc
  sweep_command.cc
  DEPS fs::firmware fs::bench fs::study fs::sweep fs::calibrate fs::annotate CLI11::CLI11)
install(TARGETS fingersight RUNTIME DESTINATION bin)
