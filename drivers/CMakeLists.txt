# fs::drivers — camera sources and tactor outputs behind small interfaces. Knows nothing of vision.
# Video files need OpenCV videoio (host only); without it one small file says so.
if(FS_WITH_VIDEO_FILES)
  set(FS_VIDEO_FILE_SOURCE src/video_file_source.cc)
else()
  set(FS_VIDEO_FILE_SOURCE src/video_file_source_stub.cc)
endif()
fs_add_library(NAME drivers SOURCES
  ${FS_VIDEO_FILE_SOURCE}
  src/gpio_lines.cc
  src/gpiod_tactors.cc
  src/v4l2_source.cc
  PUBLIC_DEPS fs::base
  DEPS ${OpenCV_LIBS})
# libgpiod 1.6 (Debian 12, v1 uAPI) for src/gpiod_tactors.cc; 2.x needs a different .cc.
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod)
target_link_libraries(fs_drivers PRIVATE PkgConfig::GPIOD)

# libcamera camera source: a module of its own (fs_camera_libcamera.so), dlopen()ed by
# src/libcamera_loader.cc, so that fingersight links no libcamera (its soname differs between
# Debian and Raspberry Pi OS; on the board, rebuild just this target against its libcamera-dev).
pkg_check_modules(LIBCAMERA REQUIRED IMPORTED_TARGET libcamera)
set(FS_CAMERA_MODULE_DIR ${CMAKE_BINARY_DIR}/lib/fingersight)
add_library(fs_camera_libcamera MODULE src/libcamera_source.cc src/rgb_to_i420.cc)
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
