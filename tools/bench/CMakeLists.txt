# fs::bench — the bench replay, ground truth and its comparison, clip time, the progress bar
# (see README.md). Host tooling on top of the board runtime; the board build has it too, where
# opening a video says to run the bench on the host.
fs_add_library(NAME bench SOURCES bench.cc progress_bar.cc truth.cc truth_file.cc
  PUBLIC_DEPS fs::firmware fs::drivers fs::vision fs::base
  DEPS nlohmann_json::nlohmann_json)

# Tests, beside the module (tools/bench/tests). fs_test_support and the heap guard are support
# code in tests/ (fs_test_support is defined in tests/CMakeLists.txt; target names are global).
if(FS_BUILD_TESTS)
  set(FS_TESTS_DIR ${PROJECT_SOURCE_DIR}/tests)

  # The heap guard interposes malloc for its whole executable: keep it in a binary of its own
  # (FS_CAN_INTERPOSE, the top-level CMakeLists.txt: OFF under a sanitizer).
  if(FS_WITH_VIDEO_FILES AND FS_CAN_INTERPOSE)
    fs_add_test(NAME fs_heap_test SOURCES tests/heap_test.cc ${FS_TESTS_DIR}/support/heap_guard.cc
                DEPS fs_test_support fs_http_client fs::bench)
  endif()

  # Whole runs on the generator's standard suite (about 45 s to make, once per test run). The
  # fixtures are defined here, once, beside the tests that need them. The whole-run test scores
  # the suite made from scoring seeds (clipgen.h, SeedSet), which no default was tuned on; the
  # truth test checks mechanics on the tuning suite.
  if(FS_WITH_VIDEO_FILES)
    set(FS_SUITE_DIR ${CMAKE_BINARY_DIR}/suite)
    set(FS_SCORING_SUITE_DIR ${CMAKE_BINARY_DIR}/suite-scoring)
    add_test(NAME fs_generate_suite COMMAND clipgen_tool --suite ${FS_SUITE_DIR})
    set_tests_properties(fs_generate_suite PROPERTIES FIXTURES_SETUP suite TIMEOUT 900)
    add_test(NAME fs_generate_scoring_suite
             COMMAND clipgen_tool --suite ${FS_SCORING_SUITE_DIR} --seeds scoring)
    set_tests_properties(fs_generate_scoring_suite PROPERTIES FIXTURES_SETUP scoring_suite
                         TIMEOUT 900)
    fs_add_test(NAME fs_whole_run_test SOURCES tests/whole_run_test.cc DEPS fs::bench
                FIXTURES scoring_suite)
    target_compile_definitions(fs_whole_run_test PRIVATE FS_SUITE_DIR="${FS_SCORING_SUITE_DIR}")
    # Many seeds per class: eight clipgen clips of scoring seeds per class, made and replayed by
    # the test itself, pooled. Plain build only: about 70 s, too slow under the sanitizers, and
    # it checks figures, not memory.
    if(NOT FS_SANITIZE)
      fs_add_test(NAME fs_many_seeds_test SOURCES tests/many_seeds_test.cc DEPS fs::bench)
      target_compile_definitions(fs_many_seeds_test PRIVATE
                                 FS_CLIPGEN="$<TARGET_FILE:clipgen_tool>")
      add_dependencies(fs_many_seeds_test clipgen_tool)
    endif()
    fs_add_test(NAME fs_bench_realtime_test SOURCES tests/bench_realtime_test.cc
                DEPS fs::bench fs_test_support)
    # --truth extras: the contact verdicts' confusion matrix, target error, the CSV's err_px
    # column.
    fs_add_test(NAME fs_truth_test SOURCES tests/truth_test.cc
                DEPS fs::bench nlohmann_json::nlohmann_json FIXTURES suite)
    target_compile_definitions(fs_truth_test PRIVATE FS_SUITE_DIR="${FS_SUITE_DIR}")
  endif()
endif()
