# fs::clipgen: deterministic synthetic finger-camera clips with per-frame ground truth (see
# README.md). A bench and test tool on top of OpenCV; nothing in the runtime links it. It writes
# the bench's truth CSV (fs/bench/truth_file.h).
fs_add_library(NAME clipgen
  SOURCES camera.cc desk_texture.cc desk_view.cc generator.cc held_tool.cc script.cc sensor.cc
          spec.cc suite.cc target.cc tool.cc writer.cc
  PUBLIC_DEPS fs::base fs::bench ${OpenCV_LIBS})

fs_add_executable(NAME clipgen_tool SOURCES main.cc DEPS fs::clipgen)
set_target_properties(clipgen_tool PROPERTIES OUTPUT_NAME fs_clipgen)

if(FS_BUILD_TESTS)
  include(GoogleTest)
  fs_add_test(NAME fs_clipgen_test SOURCES clipgen_test.cc DEPS fs::clipgen)
endif()
