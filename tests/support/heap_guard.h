// Counts every malloc-family call in the process while armed. Linking heap_guard.cc into a test
// executable interposes malloc, calloc, realloc, free, posix_memalign, aligned_alloc, memalign,
// valloc and pvalloc (operator new and every library go through them).
#pragma once

#include <cstdint>

namespace fs::testing {

void ArmHeapGuard();
// Disarms and returns the calls counted since ArmHeapGuard().
int64_t DisarmHeapGuard();

// The same for the calling thread only: what one thread (the loop's) allocates while others (a
// voice thread) may. Arm and disarm on the same thread.
void ArmHeapGuardOnThisThread();
int64_t DisarmHeapGuardOnThisThread();

}  // namespace fs::testing
