# fingersight — the program: CLI11 parsing and one file per subcommand over the libraries.
find_package(CLI11 REQUIRED)
fs_add_executable(NAME fingersight SOURCES main.cc
  DEPS fs::firmware fs::bench fs::study fs::sweep fs::calibrate fs::annotate CLI11::CLI11)
install(TARGETS fingersight RUNTIME DESTINATION bin)
