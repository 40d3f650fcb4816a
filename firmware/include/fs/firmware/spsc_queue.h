// Fixed-capacity single-producer single-consumer queue: the loop thread pushes cues, the
// tactor thread pops them. Lock-free, wait-free, never allocates after construction.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>

namespace fs::firmware {

template <class T, size_t kCapacity>
class SpscQueue {
  static_assert(kCapacity >= 2 && (kCapacity & (kCapacity - 1)) == 0, "capacity: a power of two");

 public:
  // Producer only. Returns false when full (the caller counts it; nothing blocks).
  bool Push(const T& value) {
    const size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail - head_.load(std::memory_order_acquire) == kCapacity) return false;
    slots_[tail & (kCapacity - 1)] = value;
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }
  // Consumer only. Returns false when empty.
  bool Pop(T& out) {
    const size_t head = head_.load(std::memory_order_relaxed);
    if (head == tail_.load(std::memory_order_acquire)) return false;
    out = slots_[head & (kCapacity - 1)];
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  bool Empty() const {
    return head_.load(std::memory_order_acquire) == tail_.load(std::memory_order_acquire);
  }

 private:
  std::array<T, kCapacity> slots_{};
  alignas(64) std::atomic<size_t> head_{0};  // separate cache lines: no false sharing
  alignas(64) std::atomic<size_t> tail_{0};
};

}  // namespace fs::firmware
