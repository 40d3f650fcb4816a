#include "fs/bench/progress_bar.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>

namespace fs::bench {
namespace {
using Clock = std::chrono::steady_clock;
}  // namespace

ProgressBar::ProgressBar(std::FILE* out, bool quiet) {
  if (!quiet && out != nullptr && isatty(fileno(out)) == 1) out_ = out;
}

void ProgressBar::Update(const char* what, int64_t done, int64_t total) {
  if (out_ == nullptr) return;
  const int64_t now =
      std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
  const bool last = total > 0 && done >= total;
  if (drawn_ && !last && now - last_draw_ns_ < 100'000'000) return;  // at most 10 a second
  last_draw_ns_ = now;
  drawn_ = true;
  if (total <= 0) {
    std::fprintf(out_, "\r%-9s %lld frames\033[K", what, static_cast<long long>(done));
  } else {
    constexpr int kWidth = 30;
    const int64_t clamped = std::min(done, total);
    const int filled = static_cast<int>(clamped * kWidth / total);
    char bar[kWidth + 1];
    for (int i = 0; i < kWidth; ++i) bar[i] = i < filled ? '#' : '.';
    bar[kWidth] = '\0';
    std::fprintf(out_, "\r%-9s [%s] %lld/%lld frames %3d%%\033[K", what, bar,
                 static_cast<long long>(clamped), static_cast<long long>(total),
                 static_cast<int>(clamped * 100 / total));
  }
  std::fflush(out_);
}

void ProgressBar::Finish() {
  if (out_ == nullptr || !drawn_) return;
  std::fputs("\r\033[K", out_);  // back to the start, erase the line
  std::fflush(out_);
  drawn_ = false;
}

}  // namespace fs::bench
