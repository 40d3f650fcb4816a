# fs::annotate: the bench's annotated video and stills (see README.md). OpenCV drawing over a
# second pass of vision; only the `fingersight` program links it. Without video files (the
# board's cross build) Annotate() says to run the bench on the host.
if(NOT DEFINED FS_WITH_VIDEO_FILES OR FS_WITH_VIDEO_FILES)
  set(FS_ANNOTATE_SOURCE annotate.cc painter.cc)
else()
  set(FS_ANNOTATE_SOURCE annotate_stub.cc)
endif()
fs_add_library(NAME annotate SOURCES ${FS_ANNOTATE_SOURCE} layout.cc
  PUBLIC_DEPS fs::bench fs::firmware fs::drivers ${OpenCV_LIBS})

# Tests, beside the module (tools/annotate/tests): the bench's annotated video and stills on
# scenes made in the test. fs_test_support is defined in tests/CMakeLists.txt.
if(FS_BUILD_TESTS AND FS_WITH_VIDEO_FILES)
  fs_add_test(NAME fs_annotate_test SOURCES tests/annotate_test.cc
              DEPS fs::annotate fs::clipgen fs_test_support)
endif()
