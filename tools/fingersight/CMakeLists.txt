# fingersight — the program: CLI11 parsing in main.cc, one file per subcommand over the libraries.
find_package(CLI11 REQUIRED)
fs_add_executable(NAME fingersight SOURCES
  main.cc
  common.cc
  bench_command.cc
  calibrate_command.cc
  help_command.cc
  keys_command.cc
  list_cameras_command.cc
  run_command.cc
  safe_off_command.cc
  study_command.cc
  sweep_command.cc
  DEPS fs::firmware fs::bench fs::study fs::sweep fs::calibrate fs::annotate CLI11::CLI11)
target_compile_definitions(fingersight PRIVATE FS_VERSION="${PROJECT_VERSION}")
install(TARGETS fingersight RUNTIME DESTINATION bin)

# Tests of the real binary, beside it (tools/fingersight/tests); host only (video files). The
# sample clip (fs_sample_clip) is made by tools/CMakeLists.txt.
if(FS_BUILD_TESTS AND FS_WITH_VIDEO_FILES)
  # SIGTERM / SIGINT against the real binary: lines off and the edge log complete.
  fs_add_test(NAME fs_signal_test SOURCES tests/signal_test.cc
              DEPS fs::firmware nlohmann_json::nlohmann_json)
  target_compile_definitions(fs_signal_test PRIVATE FS_FINGERSIGHT="$<TARGET_FILE:fingersight>"
                             FS_SAMPLE_CLIP="${CMAKE_BINARY_DIR}/clips/sample.avi")
  add_dependencies(fs_signal_test fingersight fs_sample_clip)

  # The bad-input table against the real binary (it writes clips with OpenCV).
  fs_add_test(NAME fs_bad_input_test SOURCES tests/bad_input_test.cc
              DEPS ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
  target_compile_definitions(fs_bad_input_test PRIVATE FS_FINGERSIGHT="$<TARGET_FILE:fingersight>"
                             FS_VERSION="${PROJECT_VERSION}"
                             FS_SAMPLE_CLIP="${CMAKE_BINARY_DIR}/clips/sample.avi")
  add_dependencies(fs_bad_input_test fingersight fs_sample_clip)
endif()
