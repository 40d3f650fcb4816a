# fs::firmware — the board runtime, wired from drivers and vision: config, pipeline, policy,
# scheduler, tactor thread, the loop, safety, the service. No main and no flags (tools/fingersight).
# toml++ is used header-only (see config.cc).

fs_add_library(NAME firmware SOURCES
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
  src/summary.cc
  src/tactor_thread.cc
  src/wearer_profile.cc
  PUBLIC_DEPS fs::base fs::vision fs::drivers nlohmann_json::nlohmann_json)

find_package(Threads REQUIRED)
target_link_libraries(fs_firmware PUBLIC Threads::Threads)
# sd_notify (READY, WATCHDOG) for the systemd unit; a no-op when not started by systemd.
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
target_link_libraries(fs_firmware PRIVATE PkgConfig::SYSTEMD)

if(FS_BUILD_TESTS)
  fs_add_test(NAME fs_ring_geometry_test SOURCES tests/ring_geometry_test.cc DEPS fs::firmware)
endif()
if(FS_BUILD_TESTS)
  fs_add_test(NAME fs_firmware_units_test
              SOURCES tests/spsc_queue_test.cc tests/latency_histogram_test.cc
                      tests/tactor_thread_test.cc tests/counters_test.cc
              DEPS fs::firmware)
endif()
