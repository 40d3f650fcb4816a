// Counts every malloc-family call in the process while armed. Linking heap_guard.cc into a test
// executable interposes malloc, calloc, realloc, free, posix_memalign, aligned_alloc, memalign,
// valloc and pvalloc (operator new and every library go through them).
#pragma once

#include <cstdint>

namespace fs::testing {

void ArmHeapGuard();
// Disarms and returns the calls counted since ArmHeapGuard().
int64_t DisarmHeapGuard();

}  // namespace fs::testing
