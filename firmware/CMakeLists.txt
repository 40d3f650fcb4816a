# fs::firmware — the board runtime, wired from drivers and vision: config, pipeline, policy,
# scheduler, tactor thread, the loop, safety, the service. No main and no flags (tools/fingersight).
# toml++ is used header-only (see config.cc).

fs_add_library(NAME firmware SOURCES
  src/aim.cc
  src/config.cc
  src/contact.cc
  src/frame_mailbox.cc
  src/frame_view.cc
  src/loop.cc
  src/output_files.cc
  src/pipeline.cc
  src/policy.cc
  src/preemption.cc
  src/ring_state.cc
  src/speech.cc
  src/button_thread.cc
  src/pulse_stats.cc
  src/run.cc
  src/safety.cc
  src/scheduler.cc
  src/service.cc
  src/summary.cc
  src/tactor_thread.cc
  src/wearer_profile.cc
  src/web_overlay.cc
  src/web_page.cc
  src/web_server.cc
  PUBLIC_DEPS fs::base fs::vision fs::drivers nlohmann_json::nlohmann_json)

find_package(Threads REQUIRED)
target_link_libraries(fs_firmware PUBLIC Threads::Threads)
# The summaries record the version that wrote them.
set_source_files_properties(src/summary.cc PROPERTIES
  COMPILE_DEFINITIONS FS_VERSION="${PROJECT_VERSION}")
# sd_notify (READY, WATCHDOG) for the systemd unit; a no-op when not started by systemd.
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
target_link_libraries(fs_firmware PRIVATE PkgConfig::SYSTEMD)
# The setup page (web.h): civetweb (web_server.cc says why not cpp-httplib) and libturbojpeg.
# Required, not optional: tools/dev installs both on every machine it sets up (host, trixie
# root, arm64 cross). civetweb's -dev ships no .pc file, only a CMake package; a plain
# find_library works the same native and cross (CMAKE_LIBRARY_ARCHITECTURE).
find_path(CIVETWEB_INCLUDE_DIR civetweb.h)
find_library(CIVETWEB_LIBRARY civetweb)
if(NOT CIVETWEB_INCLUDE_DIR OR NOT CIVETWEB_LIBRARY)
  message(FATAL_ERROR "civetweb not found (the setup page's HTTP server): install libcivetweb-dev "
                      "(tools/dev deps; libcivetweb-dev:arm64 for the cross build)")
endif()
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)
target_include_directories(fs_firmware SYSTEM PRIVATE ${CIVETWEB_INCLUDE_DIR})
target_link_libraries(fs_firmware PRIVATE ${CIVETWEB_LIBRARY} PkgConfig::TURBOJPEG)

if(FS_BUILD_TESTS)
  fs_add_test(NAME fs_ring_geometry_test SOURCES tests/ring_geometry_test.cc DEPS fs::firmware)
  # fsync and rename wrapped at link time: the test sees what the profile writer flushes.
  fs_add_test(NAME fs_wearer_profile_test SOURCES tests/wearer_profile_test.cc DEPS fs::firmware)
  target_link_options(fs_wearer_profile_test PRIVATE -Wl,--wrap=fsync -Wl,--wrap=rename)
endif()
if(FS_BUILD_TESTS)
  fs_add_test(NAME fs_firmware_units_test
              SOURCES tests/spsc_queue_test.cc tests/latency_histogram_test.cc
                      tests/tactor_thread_test.cc tests/counters_test.cc
                      tests/preemption_test.cc
              DEPS fs::firmware)
endif()

# The firmware's unit and behaviour tests, beside the module (firmware/tests). The shared support
# libraries (fs_test_support, fs_fault_rig) are defined in tests/CMakeLists.txt, added after the
# modules: target names are global and resolved when the build is generated.
if(FS_BUILD_TESTS)
  fs_add_test(NAME fs_scheduler_test SOURCES tests/scheduler_test.cc DEPS fs::firmware)
  fs_add_test(NAME fs_pulse_stats_test SOURCES tests/pulse_stats_test.cc DEPS fs::firmware)
  fs_add_test(NAME fs_policy_test SOURCES tests/policy_test.cc DEPS fs::firmware)
  fs_add_test(NAME fs_ring_state_test SOURCES tests/ring_state_test.cc DEPS fs::firmware)
  fs_add_test(NAME fs_speech_test SOURCES tests/speech_test.cc DEPS fs::firmware)
  fs_add_test(NAME fs_config_test SOURCES tests/config_test.cc DEPS fs::firmware)
  target_compile_definitions(fs_config_test PRIVATE
                             FS_BOARD_PROFILE="${PROJECT_SOURCE_DIR}/board/rpi4.toml"
                             FS_BOARD_PROFILE_PI5="${PROJECT_SOURCE_DIR}/board/rpi5.toml"
                             FS_BOARD_PROFILE_ZERO2W="${PROJECT_SOURCE_DIR}/board/zero2w.toml")

  # The board loop on a scripted camera (stalls, errors, restarts, stop requests).
  fs_add_test(NAME fs_loop_test SOURCES tests/loop_test.cc DEPS fs::firmware fs_test_support)

  # The button thread at the kernel boundary: the fake GPIO uAPI interposes libc, so a binary of
  # its own and none in the sanitizer builds (drivers/CMakeLists.txt, FS_CAN_INTERPOSE).
  if(FS_CAN_INTERPOSE)
    fs_add_test(NAME fs_button_thread_test
                SOURCES tests/button_thread_test.cc ${PROJECT_SOURCE_DIR}/tests/support/fake_gpio_uapi.cc
                DEPS fs::firmware ${CMAKE_DL_LIBS})
    target_include_directories(fs_button_thread_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  endif()

  # Faults injected through the driver interfaces into the real loop; the rig
  # (tests/support/fault_rig.*) is shared with the fault report (tests/bench/fault_report.cc).
  fs_add_test(NAME fs_fault_test SOURCES tests/fault_test.cc DEPS fs_fault_rig)

  # The setup page: the loop-to-page triple buffer, the server over raw sockets on an ephemeral
  # port (fs_http_client, tests/support), and a pulse asked for over HTTP felt through the loop.
  fs_add_test(NAME fs_frame_mailbox_test SOURCES tests/frame_mailbox_test.cc DEPS fs::firmware)
  fs_add_test(NAME fs_web_test SOURCES tests/web_test.cc
              DEPS fs::firmware fs_http_client PkgConfig::TURBOJPEG)
  fs_add_test(NAME fs_web_loop_test SOURCES tests/web_loop_test.cc DEPS fs::firmware fs_http_client)
  # The page in Debian's headless Chromium, clicked over the DevTools pipe (fs_cdp_client,
  # tests/support); skipped where chromium is not installed. libpng
  # (OpenCV's dependency on the host) reads the screenshots back; a build root without it (the
  # arm64 cross root, where no browser runs either) does without the test.
  pkg_check_modules(PNG IMPORTED_TARGET libpng)
  if(PNG_FOUND)
    fs_add_test(NAME fs_web_chromium_test SOURCES tests/web_chromium_test.cc
                DEPS fs::firmware fs_cdp_client PkgConfig::PNG)
  endif()
endif()
