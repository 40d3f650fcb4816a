# fs::drivers — camera sources and tactor outputs behind small interfaces. Knows nothing of vision.
fs_add_library(NAME drivers SOURCES
  src/video_file_source.cc
  DEPS ${OpenCV_LIBS})
