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
