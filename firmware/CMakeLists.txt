# fs::firmware — wires drivers and vision: config, pipeline, policy, scheduler, the loop, the bench.
find_package(CLI11 REQUIRED)
# toml++ is used header-only (see config.cc).

fs_add_library(NAME firmware SOURCES
  src/bench.cc
  src/config.cc
  src/contact.cc
  src/frame_view.cc
  src/loop.cc
  src/output_files.cc
  src/pipeline.cc
  src/policy.cc
  src/pulse_stats.cc
  src/run.cc
  src/safety.cc
  src/scheduler.cc
  src/service.cc
  src/tactor_thread.cc
  src/truth.cc
  src/wearer_profile.cc
  PUBLIC_DEPS fs::vision fs::drivers
  DEPS nlohmann_json::nlohmann_json)

find_package(Threads REQUIRED)
target_link_libraries(fs_firmware PUBLIC Threads::Threads)
# sd_notify (READY, WATCHDOG) for the systemd unit; a no-op when not started by systemd.
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
target_link_libraries(fs_firmware PRIVATE PkgConfig::SYSTEMD)

# `fingersight` also carries the people-facing tools whose code lives in tools/ (study, ...).
fs_add_executable(NAME fingersight SOURCES src/main.cc
                  DEPS fs::firmware fs::study fs::sweep fs::calibrate fs::annotate CLI11::CLI11)
install(TARGETS fingersight RUNTIME DESTINATION bin)
