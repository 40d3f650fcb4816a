# OpenCV for this build, into OpenCV_LIBS (a list of targets, as OpenCV's own config gives).
# With FS_WITH_VIDEO_FILES (the host): core, imgproc, imgcodecs and videoio from OpenCV's CMake
# config. Without (the board's cross build): core and imgproc only — Debian's arm64
# libopencv-core-dev/-imgproc-dev coinstall with the host's OpenCV but ship no CMake config
# (it lives in libopencv-dev, which does not), so the libraries are found directly.
if(FS_WITH_VIDEO_FILES)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
  return()
endif()

find_package(OpenCV QUIET COMPONENTS core imgproc)
if(OpenCV_FOUND)
  set(OpenCV_LIBS opencv_core opencv_imgproc)
  return()
endif()

find_path(FS_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
# cvconfig.h is per architecture (/usr/include/<multiarch>/opencv4).
find_path(FS_OPENCV_CONFIG_INCLUDE_DIR opencv2/cvconfig.h
          PATHS /usr/include/${CMAKE_LIBRARY_ARCHITECTURE} PATH_SUFFIXES opencv4 NO_DEFAULT_PATH
          REQUIRED)
set(OpenCV_LIBS "")
foreach(module core imgproc)
  find_library(FS_OPENCV_${module}_LIBRARY opencv_${module} REQUIRED)
  add_library(opencv_${module} SHARED IMPORTED)
  set_target_properties(opencv_${module} PROPERTIES
    IMPORTED_LOCATION ${FS_OPENCV_${module}_LIBRARY}
    INTERFACE_INCLUDE_DIRECTORIES "${FS_OPENCV_INCLUDE_DIR};${FS_OPENCV_CONFIG_INCLUDE_DIR}")
  list(APPEND OpenCV_LIBS opencv_${module})
endforeach()
set_property(TARGET opencv_imgproc PROPERTY INTERFACE_LINK_LIBRARIES opencv_core)
message(STATUS "OpenCV core/imgproc (no CMake config): ${FS_OPENCV_core_LIBRARY}")
