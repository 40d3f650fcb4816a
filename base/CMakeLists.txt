# fs::base — the shared error vocabulary (Status, Result, FS_TRY) and the constants every layer
# agrees on (frame sizes, the ring's tactors, the hand). Depends on the C++ library only.
fs_add_library(NAME base)
if(FS_BUILD_TESTS)
  fs_add_test(NAME fs_base_test SOURCES tests/status_test.cc DEPS fs::base)
endif()
