# In dependency order: the bench first, the tools on it, the program over all of them.
add_subdirectory(bench)
add_subdirectory(study)
add_subdirectory(annotate)
add_subdirectory(sweep)
add_subdirectory(calibrate)
add_subdirectory(perf)
add_subdirectory(fingersight)

# The clip generator (OpenCV videoio/imgcodecs) and the README's sample clip: host only.
if(FS_WITH_VIDEO_FILES)
add_subdirectory(clipgen)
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
endif()
