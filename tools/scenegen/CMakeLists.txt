# fs::scenegen — evaluation clips with ground truth on real photographs, written independently
# of tools/clipgen (see README.md). Host only: added by tools/CMakeLists.txt with video files.
fs_add_library(NAME scenegen SOURCES scene.cc contact.cc camera.cc cli.cc
  PUBLIC_DEPS fs::bench fs::base ${OpenCV_LIBS})
fs_add_executable(NAME scenegen_tool SOURCES main.cc DEPS fs::scenegen)
set_target_properties(scenegen_tool PROPERTIES OUTPUT_NAME fs_scenegen)
if(FS_BUILD_TESTS)
  fs_add_test(NAME fs_scenegen_test SOURCES scenegen_test.cc DEPS fs::scenegen)
endif()
