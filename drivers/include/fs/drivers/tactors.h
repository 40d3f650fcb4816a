// The four vibration motors behind one small interface. Lines are numbered in ring order,
// fs::LineOf(fs::Tactor::kUp) .. kLeft: 0 up, 1 right, 2 down, 3 left (finger-centric; the ring's
// vocabulary, kTactorCount and TactorName, is in fs/base/ring.h). Backends: libgpiod
// (gpiod_tactors.h) and the recording backend the bench and the tests use.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "fs/base/ring.h"

namespace fs::drivers {

class TactorOutput {
 public:
  virtual ~TactorOutput() = default;
  // Drives one line. `t_us` is the time the edge is due on the scheduler's clock (recorded by
  // the recording backend; hardware ignores it). Returns false when the write failed.
  virtual bool Set(int line, bool on, int64_t t_us) = 0;
  // Drives every line off. Must work whatever state the backend is in; safe to call twice.
  // Returns false when a write failed: a line may still be on, and the caller should retry.
  virtual bool AllOff(int64_t t_us) = 0;
};

struct Edge {
  int64_t t_us = 0;
  uint8_t line = 0;
  bool on = false;
  friend bool operator==(const Edge&, const Edge&) = default;
};

// Lines on after the last edge of a log (a recorder's edges(), or a copy taken while it runs).
inline int LinesOnAfter(std::span<const Edge> edges) {
  std::array<bool, kTactorCount> on{};
  for (const Edge& e : edges) {
    if (e.line < on.size()) on[e.line] = e.on;
  }
  int n = 0;
  for (bool l : on) n += l;
  return n;
}

// Records every edge into storage the owner sized at start-up; when it is full, further edges
// are counted in dropped() (never reallocated). Keeps the current level of each line.
class RecordingTactors final : public TactorOutput {
 public:
  explicit RecordingTactors(std::span<Edge> storage) : storage_(storage) {}

  bool Set(int line, bool on, int64_t t_us) override {
    if (line < 0 || line >= kTactorCount) return false;
    if (level_[static_cast<size_t>(line)] == on) return true;  // no edge
    level_[static_cast<size_t>(line)] = on;
    Append({t_us, static_cast<uint8_t>(line), on});
    return true;
  }
  bool AllOff(int64_t t_us) override {
    for (int line = 0; line < kTactorCount; ++line) (void)Set(line, false, t_us);
    return true;
  }

  std::span<const Edge> edges() const { return storage_.first(count_); }
  bool level(int line) const { return level_[static_cast<size_t>(line)]; }
  int lines_on() const {
    int n = 0;
    for (bool l : level_) n += l;
    return n;
  }
  uint64_t dropped() const { return dropped_; }
  void Clear() {
    count_ = 0;
    dropped_ = 0;
  }

 private:
  void Append(const Edge& e) {
    if (count_ < storage_.size()) {
      storage_[count_++] = e;
    } else {
      ++dropped_;
    }
  }
  std::span<Edge> storage_;
  size_t count_ = 0;
  uint64_t dropped_ = 0;
  std::array<bool, kTactorCount> level_{};
};

}  // namespace fs::drivers
