# fs::study: the tactor identification study behind `fingersight study` (see README.md). Pulses
# go through the runtime's scheduler, so it sits on fs::firmware; nothing in the runtime needs it.
find_package(nlohmann_json REQUIRED)
fs_add_library(NAME study SOURCES answers.cc report.cc study.cc
  PUBLIC_DEPS fs::firmware fs::drivers
  DEPS nlohmann_json::nlohmann_json)

# Tests, beside the module (tools/study/tests).
if(FS_BUILD_TESTS)
  fs_add_test(NAME fs_study_test SOURCES tests/study_test.cc DEPS fs::study fs::firmware)
endif()
