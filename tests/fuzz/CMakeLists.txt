# libFuzzer targets (FS_FUZZ; preset host-fuzz, `tools/dev fuzz`). The project's libraries are
# built with -fsanitize=fuzzer-no-link,address,undefined (FS_SANITIZE in the preset), so the
# fuzzer sees their edges and the sanitizers watch them; each target adds libFuzzer's main.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "FS_FUZZ needs clang (libFuzzer): configure with the host-fuzz preset")
endif()
if(NOT FS_SANITIZE MATCHES "fuzzer-no-link")
  message(FATAL_ERROR "FS_FUZZ needs FS_SANITIZE=fuzzer-no-link,address,undefined "
                      "(the host-fuzz preset sets it)")
endif()

# Clang links the sanitizer runtimes into executables only, so the libcamera module (built
# because fs_drivers depends on it) cannot pass its -Wl,--no-undefined check in this build. The
# fuzz targets never load it.
set_property(TARGET fs_camera_libcamera PROPERTY LINK_OPTIONS "")

# fs_add_fuzzer(NAME) builds fs_NAME_fuzz from NAME_fuzz.cc; seeds are in corpus/NAME.
function(fs_add_fuzzer name)
  add_executable(fs_${name}_fuzz ${name}_fuzz.cc)
  target_compile_options(fs_${name}_fuzz PRIVATE ${FS_WARNINGS})
  target_link_options(fs_${name}_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fs_${name}_fuzz PRIVATE fs::bench)
endfunction()

fs_add_fuzzer(config_file)
fs_add_fuzzer(set_assignment)
fs_add_fuzzer(truth_csv)
fs_add_fuzzer(pipeline)

# Comparison tracing (trace-cmp) in the per-pixel loops of the vision kernels makes a frame ten
# times slower and guides nothing there: edge coverage only for fs_vision.
target_compile_options(fs_vision PRIVATE -fno-sanitize-coverage=trace-cmp)
