# In dependency order: the bench first, the tools on it, the program over all of them.
add_subdirectory(bench)
add_subdirectory(study)
add_subdirectory(annotate)
add_subdirectory(sweep)
add_subdirectory(calibrate)
add_subdirectory(perf)
add_subdirectory(fingersight)

# The clip generator and the real-footage clip maker (OpenCV videoio/imgcodecs), the README's
# sample clip and the ADA clip: host only.
if(FS_WITH_VIDEO_FILES)
add_subdirectory(clipgen)
add_subdirectory(realclip)
# The evaluation-clip generator, independent of clipgen (scoring only, never tuning).
add_subdirectory(scenegen)
# The README's sample clip (the generator's `demo`: waving over a checkerboard with a spoon,
# then an approach to a red target that rolls off to the left), made at build time.
set(FS_CLIPS_DIR ${CMAKE_BINARY_DIR}/clips)
add_custom_command(
  OUTPUT ${FS_CLIPS_DIR}/sample.avi ${FS_CLIPS_DIR}/sample.csv
  COMMAND ${CMAKE_COMMAND} -E make_directory ${FS_CLIPS_DIR}
  COMMAND clipgen_tool --name demo --out ${FS_CLIPS_DIR}/sample.avi --truth ${FS_CLIPS_DIR}/sample.csv
  DEPENDS clipgen_tool
  COMMENT "Generating the sample clip")
add_custom_target(fs_sample_clip ALL DEPENDS ${FS_CLIPS_DIR}/sample.avi)
# Real footage scored (tools/realclip): the 17 ADA wrist-camera frames in tests/data with their
# hand-labelled fork tips, looped 6 times at 30 fps (102 frames), and their truth CSV.
set(FS_ADA_DIR ${PROJECT_SOURCE_DIR}/tests/data/ada-wristcam)
file(GLOB FS_ADA_FRAMES CONFIGURE_DEPENDS ${FS_ADA_DIR}/*.jpg)
add_custom_command(
  OUTPUT ${FS_CLIPS_DIR}/ada.avi ${FS_CLIPS_DIR}/ada.csv
  COMMAND ${CMAKE_COMMAND} -E make_directory ${FS_CLIPS_DIR}
  COMMAND realclip_tool --frames ${FS_ADA_DIR} --labels ${FS_ADA_DIR}/tips.csv --loops 6 --fps 30
          --out ${FS_CLIPS_DIR}/ada.avi --truth ${FS_CLIPS_DIR}/ada.csv
  DEPENDS realclip_tool ${FS_ADA_DIR}/tips.csv ${FS_ADA_FRAMES}
  COMMENT "Making the ADA clip from tests/data/ada-wristcam")
add_custom_target(fs_ada_clip ALL DEPENDS ${FS_CLIPS_DIR}/ada.avi)
endif()
