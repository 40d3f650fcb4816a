#include "heap_guard.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstddef>

// glibc's own entry points, which the interposers forward to.
extern "C" {
void* __libc_malloc(size_t size);
void* __libc_calloc(size_t count, size_t size);
void* __libc_realloc(void* ptr, size_t size);
void* __libc_memalign(size_t alignment, size_t size);
void __libc_free(void* ptr);
}

namespace {

std::atomic<bool> g_armed{false};
std::atomic<int64_t> g_calls{0};
// Plain thread_locals of the executable: static TLS, no allocation to reach them.
thread_local bool t_armed = false;
thread_local int64_t t_calls = 0;

inline void Count() {
  if (g_armed.load(std::memory_order_relaxed)) g_calls.fetch_add(1, std::memory_order_relaxed);
  if (t_armed) ++t_calls;
}

}  // namespace

extern "C" {

void* malloc(size_t size) {
  Count();
  return __libc_malloc(size);
}
void* calloc(size_t count, size_t size) {
  Count();
  return __libc_calloc(count, size);
}
void* realloc(void* ptr, size_t size) {
  Count();
  return __libc_realloc(ptr, size);
}
void free(void* ptr) {
  if (ptr != nullptr) Count();
  __libc_free(ptr);
}
int posix_memalign(void** out, size_t alignment, size_t size) {
  Count();
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
void* aligned_alloc(size_t alignment, size_t size) {
  Count();
  return __libc_memalign(alignment, size);
}
void* memalign(size_t alignment, size_t size) {
  Count();
  return __libc_memalign(alignment, size);
}
void* valloc(size_t size) {
  Count();
  return __libc_memalign(static_cast<size_t>(sysconf(_SC_PAGESIZE)), size);
}
void* pvalloc(size_t size) {
  Count();
  const size_t page = static_cast<size_t>(sysconf(_SC_PAGESIZE));
  return __libc_memalign(page, (size + page - 1) / page * page);
}

}  // extern "C"

namespace fs::testing {

void ArmHeapGuard() {
  g_calls.store(0);
  g_armed.store(true);
}

int64_t DisarmHeapGuard() {
  g_armed.store(false);
  return g_calls.load();
}

}  // namespace fs::testing

namespace fs::testing {

void ArmHeapGuardOnThisThread() {
  t_calls = 0;
  t_armed = true;
}

int64_t DisarmHeapGuardOnThisThread() {
  t_armed = false;
  return t_calls;
}

}  // namespace fs::testing
