// FS_VECTOR_CLONES: compile a hot function twice on x86-64, for the SSE2 baseline and for
// x86-64-v3 (AVX2, BMI, POPCNT), and let the loader pick the copy the CPU runs (GCC's
// target_clones, an ifunc), as OpenCV dispatches at run time. Hot loops are written to
// auto-vectorise; the baseline has no byte shuffle, AVX2 does. On aarch64 NEON is the baseline
// and there is one copy. Off under ASan and TSan: the sanitized builds test the one plain copy.
#pragma once

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
#define FS_VECTOR_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define FS_VECTOR_CLONES
#endif
