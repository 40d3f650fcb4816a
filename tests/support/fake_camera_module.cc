// Stand-ins for fs_camera_libcamera.so that the loader must refuse. Built twice: with no entry
// points at all, and (FS_FAKE_MODULE_ABI defined) claiming another module ABI.
#ifdef FS_FAKE_MODULE_ABI
extern "C" int fs_camera_module_abi() { return FS_FAKE_MODULE_ABI; }
#else
extern "C" int fs_fake_camera_module_without_entry_points() { return 0; }
#endif
