# fs::realclip: labelled real frames (a folder of stills + tips.csv), looped into an MJPG AVI with
# the bench's truth CSV (fs/bench/truth_file.h). A bench and test tool on top of OpenCV; nothing
# in the runtime links it. See README.md.
fs_add_library(NAME realclip
  SOURCES labels.cc writer.cc
  PUBLIC_DEPS fs::base fs::bench ${OpenCV_LIBS})

fs_add_executable(NAME realclip_tool SOURCES main.cc DEPS fs::realclip)
set_target_properties(realclip_tool PROPERTIES OUTPUT_NAME fs_realclip)

if(FS_BUILD_TESTS)
  include(GoogleTest)
  # Named realclip.Suite.Test, so `ctest -R realclip` runs them all.
  fs_add_test(NAME fs_realclip_test SOURCES realclip_test.cc DEPS fs::realclip PREFIX realclip.)
  target_compile_definitions(fs_realclip_test PRIVATE
    FS_ADA_DIR="${PROJECT_SOURCE_DIR}/tests/data/ada-wristcam"
    FS_REALCLIP_TOOL="$<TARGET_FILE:realclip_tool>")
  add_dependencies(fs_realclip_test realclip_tool)
endif()
