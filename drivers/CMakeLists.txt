# fs::drivers — camera sources and tactor outputs behind small interfaces. Knows nothing of vision.
# Video files need OpenCV videoio (host only); without it one small file says so.
if(FS_WITH_VIDEO_FILES)
  set(FS_VIDEO_FILE_SOURCE src/video_file_source.cc)
else()
  set(FS_VIDEO_FILE_SOURCE src/video_file_source_stub.cc)
endif()
# libgpiod 1.x and 2.x are different APIs over different kernel uAPIs (v1, v2): one .cc each
# behind the same gpiod_tactors.h, picked here from the installed libgpiod's version (Debian 12
# and Raspberry Pi OS bookworm ship 1.6, Debian 13 and trixie 2.2).
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod)
if(GPIOD_VERSION VERSION_LESS 2)
  set(FS_GPIOD_V2 OFF)
  set(FS_GPIOD_SOURCE src/gpiod_tactors.cc src/gpiod_button.cc)
else()
  set(FS_GPIOD_V2 ON)
  set(FS_GPIOD_SOURCE src/gpiod_v2_tactors.cc src/gpiod_v2_button.cc)
endif()
message(STATUS "libgpiod ${GPIOD_VERSION}: tactors and button through ${FS_GPIOD_SOURCE}")
fs_add_library(NAME drivers SOURCES
  ${FS_VIDEO_FILE_SOURCE}
  src/gpio_lines.cc
  src/button.cc
  ${FS_GPIOD_SOURCE}
  src/v4l2_source.cc
  src/v4l2_controls.cc
  PUBLIC_DEPS fs::base
  DEPS ${OpenCV_LIBS})
target_link_libraries(fs_drivers PRIVATE PkgConfig::GPIOD)

# The voice channel (voice.h): espeak-ng synthesizes, ALSA plays (libespeak-ng-dev,
# libasound2-dev; tools/dev installs both, shlibdeps adds the runtime packages).
pkg_check_modules(ESPEAK_NG REQUIRED IMPORTED_TARGET espeak-ng)
pkg_check_modules(ALSA REQUIRED IMPORTED_TARGET alsa)
target_sources(fs_drivers PRIVATE src/voice.cc)
target_link_libraries(fs_drivers PRIVATE PkgConfig::ESPEAK_NG PkgConfig::ALSA)

# libcamera camera source: a module of its own (fs_camera_libcamera.so), dlopen()ed by
# src/libcamera_loader.cc, so that fingersight links no libcamera (its soname differs between
# Debian and Raspberry Pi OS; on the board, rebuild just this target against its libcamera-dev).
pkg_check_modules(LIBCAMERA REQUIRED IMPORTED_TARGET libcamera)
set(FS_CAMERA_MODULE_DIR ${CMAKE_BINARY_DIR}/lib/fingersight)
add_library(fs_camera_libcamera MODULE src/libcamera_source.cc src/libcamera_controls.cc
            src/rgb_to_i420.cc)
set_target_properties(fs_camera_libcamera PROPERTIES
  PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${FS_CAMERA_MODULE_DIR})
target_include_directories(fs_camera_libcamera PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include
                           ${PROJECT_SOURCE_DIR}/base/include)
target_compile_options(fs_camera_libcamera PRIVATE ${FS_WARNINGS})
target_link_options(fs_camera_libcamera PRIVATE -Wl,--no-undefined)
target_link_libraries(fs_camera_libcamera PRIVATE PkgConfig::LIBCAMERA)  # SYSTEM includes
target_sources(fs_drivers PRIVATE src/libcamera_loader.cc)
set_source_files_properties(src/libcamera_loader.cc PROPERTIES
  COMPILE_DEFINITIONS FS_CAMERA_MODULE_DIR="${FS_CAMERA_MODULE_DIR}")
target_link_libraries(fs_drivers PRIVATE ${CMAKE_DL_LIBS})
add_dependencies(fs_drivers fs_camera_libcamera)  # the build-tree search finds it
# The loader looks in <bin>/../lib/fingersight first, so the module goes there (not a multiarch
# libdir: it is fingersight's private plug-in, not a shared library for others).
install(TARGETS fs_camera_libcamera LIBRARY DESTINATION lib/fingersight COMPONENT libcamera)

# Tests, beside the module (drivers/tests). The fakes of a kernel live in tests/support, and
# fs_test_support is defined in tests/CMakeLists.txt (target names are global).
if(FS_BUILD_TESTS)
  set(FS_TESTS_DIR ${PROJECT_SOURCE_DIR}/tests)

  # V4L2 at the kernel boundary: the fake kernel interposes open/ioctl/mmap/poll (and the heap
  # guard malloc) for its whole executable, so it is a binary of its own. One file per behaviour.
  if(FS_CAN_INTERPOSE)
    fs_add_test(NAME fs_v4l2_source_test
                SOURCES tests/v4l2_open_test.cc tests/v4l2_format_test.cc
                        tests/v4l2_streaming_test.cc tests/v4l2_recovery_test.cc
                        tests/v4l2_controls_test.cc
                        ${FS_TESTS_DIR}/support/fake_v4l2_kernel.cc
                        ${FS_TESTS_DIR}/support/heap_guard.cc
                DEPS fs::drivers ${OpenCV_LIBS} ${CMAKE_DL_LIBS})
    target_include_directories(fs_v4l2_source_test PRIVATE ${FS_TESTS_DIR})
  endif()

  # Fakes the GPIO chardev uAPI (v1 and v2) by interposing open/ioctl/stat/realpath/... (and
  # malloc, to prove Set never allocates) for its whole executable: a binary of its own. The
  # firmware's Scheduler drives the lines as the tactor thread does. The same tests run on either
  # backend; FS_GPIOD_V2 tells them which one this build has, where the two truly differ.
  if(FS_CAN_INTERPOSE)
    fs_add_test(NAME fs_gpiod_tactors_test
                SOURCES tests/gpiod_tactors_test.cc ${FS_TESTS_DIR}/support/fake_gpio_uapi.cc
                        ${FS_TESTS_DIR}/support/heap_guard.cc
                DEPS fs::firmware ${CMAKE_DL_LIBS})
    target_include_directories(fs_gpiod_tactors_test PRIVATE ${FS_TESTS_DIR})
    target_compile_definitions(fs_gpiod_tactors_test PRIVATE
                               FS_GPIOD_V2=$<IF:$<BOOL:${FS_GPIOD_V2}>,1,0>)
  endif()

  # The button at the kernel boundary: the same fake GPIO uAPI (v1 event requests, v2 edge
  # flags and debounce, poll/ppoll and the event reads), through whichever libgpiod this build
  # has; a binary of its own for the same reason.
  if(FS_CAN_INTERPOSE)
    fs_add_test(NAME fs_gpio_button_test
                SOURCES tests/gpio_button_test.cc ${FS_TESTS_DIR}/support/fake_gpio_uapi.cc
                        ${FS_TESTS_DIR}/support/heap_guard.cc
                DEPS fs::drivers ${CMAKE_DL_LIBS})
    target_include_directories(fs_gpio_button_test PRIVATE ${FS_TESTS_DIR})
    target_compile_definitions(fs_gpio_button_test PRIVATE
                               FS_GPIOD_V2=$<IF:$<BOOL:${FS_GPIOD_V2}>,1,0>)
  endif()
  # The gesture decoder and the button.* checks: pure logic on a fake clock, no interposing (so
  # it runs in the sanitizer builds too).
  fs_add_test(NAME fs_button_gestures_test SOURCES tests/button_gestures_test.cc
              DEPS fs::drivers)

  # The voice channel rendered to WAV files (no sound card needed), a missing ALSA PCM, the queue,
  # and Say() under the heap guard (interposes malloc: a binary of its own).
  if(FS_CAN_INTERPOSE)
    fs_add_test(NAME fs_voice_test
                SOURCES tests/voice_test.cc ${FS_TESTS_DIR}/support/heap_guard.cc
                DEPS fs::drivers)
    target_include_directories(fs_voice_test PRIVATE ${FS_TESTS_DIR})
  endif()

  # The libcamera module and its loader (no camera here: loading, errors, no libcamera in
  # fingersight). Two stand-in modules the loader must refuse.
  add_library(fs_test_module_no_entry_points MODULE ${FS_TESTS_DIR}/support/fake_camera_module.cc)
  add_library(fs_test_module_other_abi MODULE ${FS_TESTS_DIR}/support/fake_camera_module.cc)
  target_compile_definitions(fs_test_module_other_abi PRIVATE FS_FAKE_MODULE_ABI=999)
  target_compile_options(fs_test_module_no_entry_points PRIVATE ${FS_WARNINGS})
  target_compile_options(fs_test_module_other_abi PRIVATE ${FS_WARNINGS})
  fs_add_test(NAME fs_libcamera_source_test SOURCES tests/libcamera_source_test.cc
              DEPS fs::drivers)
  target_compile_definitions(fs_libcamera_source_test PRIVATE
    FS_TEST_CAMERA_MODULE="$<TARGET_FILE:fs_camera_libcamera>"
    FS_TEST_NO_ENTRY_POINTS_MODULE="$<TARGET_FILE:fs_test_module_no_entry_points>"
    FS_TEST_OTHER_ABI_MODULE="$<TARGET_FILE:fs_test_module_other_abi>" FS_TEST_OTHER_ABI=999
    FS_TEST_FINGERSIGHT="$<TARGET_FILE:fingersight>")
  add_dependencies(fs_libcamera_source_test fingersight fs_test_module_no_entry_points
                   fs_test_module_other_abi)

  # The module's camera.* control lists, against hand-made ControlInfoMaps (no camera needed).
  fs_add_test(NAME fs_libcamera_controls_test
              SOURCES tests/libcamera_controls_test.cc src/libcamera_controls.cc
              DEPS PkgConfig::LIBCAMERA)
  target_include_directories(fs_libcamera_controls_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src
                             ${CMAKE_CURRENT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/base/include)

  # The libcamera module's RGB888/BGR888 to I420 conversion, without libcamera, against OpenCV.
  fs_add_test(NAME fs_rgb_to_i420_test SOURCES tests/rgb_to_i420_test.cc src/rgb_to_i420.cc
              DEPS fs_test_support)
  target_include_directories(fs_rgb_to_i420_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)

  # The tail the module keeps libcamera's log in, without libcamera.
  fs_add_test(NAME fs_log_tail_test SOURCES tests/log_tail_test.cc)
  target_include_directories(fs_log_tail_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
endif()
