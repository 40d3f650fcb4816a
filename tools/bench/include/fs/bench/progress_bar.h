// The bench's progress bar for long runs (decode, run, annotate, sweep).
#pragma once

#include <cstdint>
#include <cstdio>

namespace fs::bench {

// A one-line progress bar for long runs, redrawn in place with '\r' at most 10 times a second.
// Off unless `out` is a terminal and the run is not quiet, so logs and pipes get no '\r' noise.
// Update() never allocates (the hot loop calls it). One thread at a time.
class ProgressBar {
 public:
  ProgressBar(std::FILE* out, bool quiet);
  bool enabled() const { return out_ != nullptr; }
  // `what`: a short word ("decode", "run", "annotate"); `total` <= 0 when unknown.
  void Update(const char* what, int64_t done, int64_t total);
  // Erases the bar, so what is printed next starts on a clean line.
  void Finish();

 private:
  std::FILE* out_ = nullptr;
  int64_t last_draw_ns_ = 0;
  bool drawn_ = false;
};

}  // namespace fs::bench
