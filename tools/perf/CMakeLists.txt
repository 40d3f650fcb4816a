# fs_pipeline_count: the per-frame pipeline on N generated frames with marker instructions around
# each stage, for the instruction-counting QEMU plugin (insn_plugin.c, run by run.sh through
# `tools/dev insn-count`), or for timing on a board. Not installed. Needs libjpeg for the photo.
find_package(JPEG REQUIRED)
# The libcamera module's RGB to I420 conversion is compiled in from its source, as its test does
# (the module itself is dlopen()ed, and the conversion is not part of fs::drivers).
fs_add_executable(NAME fs_pipeline_count
                  SOURCES pipeline_count.cc ${PROJECT_SOURCE_DIR}/drivers/src/rgb_to_i420.cc
                  DEPS fs::firmware ${OpenCV_LIBS} JPEG::JPEG)
target_include_directories(fs_pipeline_count PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                           ${PROJECT_SOURCE_DIR}/drivers/src)

# --video: the bench's per-frame path on the sample clip (host builds only: it reads a video
# file). The test checks that the opened-up path decides what Pipeline::Process decides, frame by
# frame, so the profile's rows time the bench's real work; it asserts no time.
if(FS_BUILD_TESTS AND FS_WITH_VIDEO_FILES)
  add_test(NAME fs_pipeline_count_clip
           COMMAND fs_pipeline_count --video ${CMAKE_BINARY_DIR}/clips/sample.avi --repeat 1)
  set_tests_properties(fs_pipeline_count_clip PROPERTIES
                       PASS_REGULAR_EXPRESSION "300 frames, 640x480, .*opened up: the same records")
endif()
