include(GoogleTest)

# Helpers shared by the tests (OpenCV views, real photos, packed masks).
add_library(fs_test_support STATIC support/test_images.cc)
target_include_directories(fs_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(fs_test_support PRIVATE ${FS_WARNINGS})
target_link_libraries(fs_test_support PUBLIC fs::vision ${OpenCV_LIBS} GTest::gtest)

fs_add_test(NAME fs_vision_kernels_test SOURCES vision_kernels_test.cc DEPS fs_test_support)
