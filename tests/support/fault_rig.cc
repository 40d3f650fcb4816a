#include "support/fault_rig.h"

#include <array>
#include <atomic>
#include <bit>
#include <cstdint>
#include <memory>
#include <opencv2/imgproc.hpp>

#include "fs/firmware/clock.h"
#include "support/synthetic.h"

namespace fs::testing {

using drivers::ReadResult;
using firmware::MonotonicUs;
using firmware::SleepUntilUs;

const char* FaultName(Fault fault) {
  switch (fault) {
    case Fault::kStall:
      return "camera stall 0.5 s";
    case Fault::kLongStall:
      return "camera stall 1.6 s (restart)";
    case Fault::kDisconnect:
      return "camera unplugged, back after 3 failed restarts";
    case Fault::kShortFrames:
      return "frames of half the size";
    case Fault::kShortRows:
      return "frames with rows shorter than the width";
    case Fault::kWrongFormat:
      return "frames in an unknown pixel format";
    case Fault::kMissingPlane:
      return "frames without a chroma plane";
    case Fault::kNoisePixels:
      return "frames of noise";
    case Fault::kGpioGlitch:
      return "3 GPIO writes refused";
    case Fault::kGpioDown:
      return "GPIO chip refuses writes for 0.5 s";
    case Fault::kOverrunStorm:
      return "overrun storm: loop work 2 frame periods for 1 s";
    case Fault::kLoopHang:
      return "loop thread hangs 1 s";
  }
  return "?";
}

std::span<const Fault> AllFaults() {
  static constexpr std::array kAll = {
      Fault::kStall,      Fault::kLongStall,   Fault::kDisconnect,   Fault::kShortFrames,
      Fault::kShortRows,  Fault::kWrongFormat, Fault::kMissingPlane, Fault::kNoisePixels,
      Fault::kGpioGlitch, Fault::kGpioDown,    Fault::kOverrunStorm, Fault::kLoopHang};
  return kAll;
}

namespace {

constexpr int64_t kFaultUs = 500'000;
constexpr int kWidth = 640;
constexpr int kHeight = 480;

// The window in which a fault is active, armed by the trigger thread and read by the device
// threads. `kind` is stored last (release), so a reader that sees it sees the window.
struct FaultWindow {
  std::atomic<int> kind{-1};
  std::atomic<int64_t> from_us{0};
  std::atomic<int64_t> to_us{0};
  std::atomic<int64_t> onset_us{-1};  // absolute CLOCK_MONOTONIC; first write wins
  std::atomic<int64_t> end_us{-1};

  bool Is(Fault f) const { return kind.load(std::memory_order_acquire) == static_cast<int>(f); }
  bool Active(Fault f, int64_t t_us) const {
    return Is(f) && t_us >= from_us.load() && t_us < to_us.load();
  }
  void MarkOnset(int64_t t_us) {
    int64_t none = -1;
    onset_us.compare_exchange_strong(none, t_us);
  }
};

// A camera on a real-time schedule: frame k is captured at t0 + k * period. Read() hands over
// the newest frame not yet delivered (V4L2 with newest-wins does the same) or waits for the next
// one, up to the timeout.
class LiveCamera final : public drivers::FrameSource {
 public:
  LiveCamera(double fps, int64_t timeout_us, FaultWindow& window)
      : period_us_(static_cast<int64_t>(1e6 / fps + 0.5)), timeout_us_(timeout_us), w_(window) {
    info_ = {"rig camera", kWidth, kHeight, fps, -1, 0, 0, ""};
    for (cv::Mat bgr : MakeScene({.frames = 30, .target = true})) {
      cv::Mat i420;
      cv::cvtColor(bgr, i420, cv::COLOR_BGR2YUV_I420);
      frames_.push_back(i420);
    }
    noise_.create(kHeight * 3 / 2, kWidth, CV_8UC1);
    cv::randu(noise_, 0, 256);
  }

  const drivers::SourceInfo& info() const override { return info_; }
  const std::string& last_error() const override { return error_; }
  int faulty_frames() const { return faulty_frames_; }

  ReadResult Read(drivers::Frame& f) override {
    const int64_t now = MonotonicUs();
    if (t0_us_ < 0) t0_us_ = now;
    if (w_.Is(Fault::kDisconnect) && !restored_) {
      w_.MarkOnset(now);
      gone_ = true;
      error_ = "rig camera was unplugged";
      return ReadResult::kError;
    }
    const int64_t deadline = now + timeout_us_;
    int64_t k = 0;
    int64_t due = 0;
    for (;;) {
      k = std::max(last_k_ + 1, (MonotonicUs() - t0_us_) / period_us_);
      due = t0_us_ + k * period_us_;
      if (Stalled(due)) {
        // Nothing is captured in the window: the next frame is the first one after it. The
        // fault's onset is when the first missing frame was due.
        w_.MarkOnset(due);
        k = (w_.to_us.load() - t0_us_ + period_us_ - 1) / period_us_;
        due = t0_us_ + k * period_us_;
      }
      if (due > deadline) {
        SleepUntilUs(deadline);
        return ReadResult::kTimeout;
      }
      SleepUntilUs(due);
      if (!Stalled(due)) break;  // else the stall began while we waited for this frame
    }
    last_k_ = k;

    const cv::Mat& m = frames_[static_cast<size_t>(k) % frames_.size()];
    f = {};
    f.y = m.data;
    f.u = m.data + kWidth * kHeight;
    f.v = f.u + (kWidth / 2) * (kHeight / 2);
    f.y_stride = kWidth;
    f.chroma_stride = kWidth / 2;
    f.width = kWidth;
    f.height = kHeight;
    f.format = drivers::PixelFormat::kI420;
    f.timestamp_us = due;
    f.sequence = static_cast<uint64_t>(k);
    Corrupt(f);
    return ReadResult::kFrame;
  }

  Status Restart() override {
    if (!gone_) return {};
    if (++restart_calls_ <= 3) return Status::Unavailable("rig camera is still gone");
    gone_ = false;
    restored_ = true;
    w_.end_us.store(MonotonicUs());
    return {};
  }

 private:
  bool Stalled(int64_t captured_us) const {
    return w_.Active(Fault::kStall, captured_us) || w_.Active(Fault::kLongStall, captured_us);
  }
  // Applies the armed frame fault to `f` when it is handed over inside the fault's window (by
  // hand-over time, so the very next frame is broken however far behind the loop runs).
  void Corrupt(drivers::Frame& f) {
    const int kind = w_.kind.load(std::memory_order_acquire);
    if (kind < 0) return;
    const Fault fault = static_cast<Fault>(kind);
    if (!w_.Active(fault, MonotonicUs())) return;
    switch (fault) {
      case Fault::kShortFrames:
        f.width /= 2;
        f.height /= 2;
        f.y_stride /= 2;
        f.chroma_stride /= 2;
        break;
      case Fault::kShortRows:
        f.y_stride = f.width / 2;
        break;
      case Fault::kWrongFormat:
        f.format = static_cast<drivers::PixelFormat>(7);
        break;
      case Fault::kMissingPlane:
        f.u = nullptr;
        f.v = nullptr;
        break;
      case Fault::kNoisePixels:
        f.y = noise_.data;
        f.u = noise_.data + kWidth * kHeight;
        f.v = f.u + (kWidth / 2) * (kHeight / 2);
        break;
      default:
        return;
    }
    w_.MarkOnset(MonotonicUs());
    ++faulty_frames_;
  }

  const int64_t period_us_;
  const int64_t timeout_us_;
  FaultWindow& w_;
  drivers::SourceInfo info_;
  std::string error_;
  std::vector<cv::Mat> frames_;
  cv::Mat noise_;
  int64_t t0_us_ = -1;
  int64_t last_k_ = -1;
  bool gone_ = false;
  bool restored_ = false;
  int restart_calls_ = 0;
  int faulty_frames_ = 0;
};

// A GPIO backend in front of the real one (here the recording backend, so every physical edge
// is logged): refuses writes while the fault says so, and then passes nothing through, so a
// line that was on stays on (the worst case of a chip that stops answering).
class FaultyTactors final : public drivers::TactorOutput {
 public:
  FaultyTactors(drivers::TactorOutput& inner, FaultWindow& window) : inner_(inner), w_(window) {}

  bool Set(int line, bool on, int64_t t_us) override {
    if (Refuse()) return false;
    if (line >= 0 && line < kTactorCount) {
      const unsigned bit = 1u << line;
      mask_.store(on ? (mask_.load() | bit) : (mask_.load() & ~bit));
    }
    return inner_.Set(line, on, t_us);
  }
  bool AllOff(int64_t t_us) override {
    if (Refuse()) return false;
    mask_.store(0);
    return inner_.AllOff(t_us);
  }
  // Any thread.
  int lines_on() const { return std::popcount(mask_.load()); }
  void RefuseNext(int n) { refuse_next_.store(n); }

 private:
  bool Refuse() {
    const int64_t now = MonotonicUs();
    if (w_.Active(Fault::kGpioDown, now)) {
      w_.MarkOnset(now);
      return true;
    }
    for (int n = refuse_next_.load(); n > 0;) {
      if (refuse_next_.compare_exchange_weak(n, n - 1)) {
        w_.MarkOnset(now);
        if (n == 1) w_.end_us.store(now);
        return true;
      }
    }
    return false;
  }
  drivers::TactorOutput& inner_;
  FaultWindow& w_;
  std::atomic<unsigned> mask_{0};
  std::atomic<int> refuse_next_{0};
};

// How long the fault lasts once armed (disconnects and glitches end when the device says so).
int64_t DurationUs(Fault fault) {
  switch (fault) {
    case Fault::kLongStall:
      return 1'600'000;
    case Fault::kOverrunStorm:
      return 1'000'000;
    default:
      return kFaultUs;
  }
}

// The loop's observer, and the rig's trigger: Alive() runs on the loop thread after each frame,
// so the fault is armed there, between a frame whose cue has just turned a line on and the next
// Read(). The next read, write or frame meets the fault however slowly the build runs
// (sanitizers, emulation). An overrun storm or a hang is injected here too: the loop's own work
// growing, not the camera's.
class RigObserver final : public firmware::LoopObserver {
 public:
  RigObserver(testing::Fault fault, const RigOptions& options, FaultWindow& window,
              FaultyTactors& tactors, int64_t period_us, std::atomic<bool>& stop)
      : fault_(fault),
        options_(options),
        w_(window),
        tactors_(tactors),
        period_us_(period_us),
        stop_(stop) {}
  void Fault(std::string_view what) override { faults.emplace_back(what); }
  void Recovered(std::string_view what) override { recoveries.emplace_back(what); }
  void Alive(int64_t) override {
    int64_t now = MonotonicUs();
    if (start_us_ < 0) start_us_ = now;
    if (!armed_ && now - start_us_ >= options_.warmup_us) {
      // A cue submitted by this frame reaches its line within the tactor thread's 1 ms poll.
      const int64_t wait_until = now + 5'000;
      while (tactors_.lines_on() == 0 && MonotonicUs() < wait_until) SleepUntilUs(now += 200);
      if (tactors_.lines_on() > 0 || now - start_us_ > options_.warmup_us + 5'000'000) {
        Arm(MonotonicUs());
      }
    }
    now = MonotonicUs();
    if (w_.Active(Fault::kOverrunStorm, now)) {
      w_.MarkOnset(now);
      SleepUntilUs(now + 2 * period_us_);
    } else if (w_.Is(Fault::kLoopHang) && !hung_) {
      hung_ = true;
      w_.MarkOnset(now);
      SleepUntilUs(now + 1'000'000);
      w_.end_us.store(MonotonicUs());
    }
    // Run on until the device has been healthy for after_us.
    const int64_t end = w_.end_us.load();
    if (end >= 0 && MonotonicUs() >= end + options_.after_us) stop_.store(true);
  }
  std::vector<std::string> faults;
  std::vector<std::string> recoveries;

 private:
  void Arm(int64_t now) {
    armed_ = true;
    const int64_t to = now + DurationUs(fault_);
    w_.from_us.store(now);
    w_.to_us.store(to);
    // Most faults end with their window; these three say when they end.
    if (fault_ != Fault::kDisconnect && fault_ != Fault::kGpioGlitch &&
        fault_ != Fault::kLoopHang) {
      w_.end_us.store(to);
    }
    if (fault_ == Fault::kGpioGlitch) tactors_.RefuseNext(3);
    w_.kind.store(static_cast<int>(fault_), std::memory_order_release);
  }
  const testing::Fault fault_;
  const RigOptions options_;
  FaultWindow& w_;
  FaultyTactors& tactors_;
  const int64_t period_us_;
  std::atomic<bool>& stop_;
  int64_t start_us_ = -1;
  bool armed_ = false;
  bool hung_ = false;
};

// The pattern that drove an edge at t: the last one started at or before it.
firmware::Cue PatternAt(const FaultResult& r, int64_t t) {
  firmware::Cue c = firmware::Cue::kNone;
  for (const firmware::PatternStart& s : r.starts) {
    if (s.t_us > t) break;
    c = static_cast<firmware::Cue>(s.cue);
  }
  return c;
}

void Measure(FaultResult& r) {
  for (const firmware::PatternStart& s : r.starts) {
    const auto cue = static_cast<firmware::Cue>(s.cue);
    if (firmware::IsStateCue(cue) && r.onset_us >= 0 && s.t_us >= r.onset_us &&
        (r.fault_end_us < 0 || s.t_us < r.fault_end_us)) {
      r.states_in_fault.push_back(cue);
    }
  }
  std::array<int64_t, kTactorCount> on_since{-1, -1, -1, -1};
  unsigned mask = 0;
  bool met = false;
  const auto close_onset = [&](int64_t t) {
    if (met || r.onset_us < 0 || t < r.onset_us) return;
    met = true;
    r.line_on_at_onset = mask != 0;
    if (mask == 0) r.all_off_us = r.onset_us;
  };
  for (const drivers::Edge& e : r.edges) {
    close_onset(e.t_us);
    const unsigned bit = 1u << e.line;
    if (e.on) {
      mask |= bit;
      on_since[e.line] = e.t_us;
      r.max_lines_on = std::max(r.max_lines_on, std::popcount(mask));
      const bool state = firmware::IsStateCue(PatternAt(r, e.t_us));
      if (r.all_off_us >= 0 && e.t_us > r.all_off_us &&
          (r.fault_end_us < 0 || e.t_us < r.fault_end_us) && !state) {
        ++r.on_edges_in_fault;
      }
      if (r.fault_end_us >= 0 && e.t_us >= r.fault_end_us && r.first_on_after_us < 0) {
        r.first_on_after_us = e.t_us;
      }
    } else {
      mask &= ~bit;
      if (on_since[e.line] >= 0) {
        const int64_t since = on_since[e.line];
        r.longest_on_us = std::max(r.longest_on_us, e.t_us - since);
        const firmware::Cue cue = PatternAt(r, since);
        if (r.onset_us >= 0 && since >= r.onset_us && since < r.fault_end_us &&
            cue >= firmware::Cue::kUp && cue <= firmware::Cue::kLeft) {
          r.guidance_widths_in_fault.push_back(e.t_us - since);
        }
      }
      on_since[e.line] = -1;
      if (met && mask == 0 && r.all_off_us < 0) r.all_off_us = e.t_us;
    }
  }
  close_onset(INT64_MAX);
  r.lines_on_at_end = std::popcount(mask);
}

}  // namespace

FaultResult RunFault(Fault fault, const RigOptions& options) {
  FaultResult r;
  r.fault = fault;
  FaultWindow window;
  firmware::Config config;
  const int64_t period_us = static_cast<int64_t>(1e6 / options.fps + 0.5);
  LiveCamera camera(options.fps, /*timeout_us=*/2 * period_us, window);
  std::vector<drivers::Edge> storage(1 << 14);
  drivers::RecordingTactors recorder(storage);
  FaultyTactors tactors(recorder, window);
  std::atomic<bool> stop{false};
  RigObserver observer(fault, options, window, tactors, period_us, stop);

  std::unique_ptr<firmware::Loop> loop;
  std::vector<firmware::PatternStart> starts(1 << 12);
  auto loop_made = firmware::Loop::Create(config, camera, tactors, {}, starts);
  r.status = loop_made.status();
  if (loop_made.ok()) loop = std::move(loop_made).value();
  if (!r.status.ok()) return r;
  // run_for_us: a bound for a fault the loop never gets past (the test then fails on it).
  r.status = loop->Run({.restart_us = 1'000'000,
                        .max_backoff_us = 2'000'000,
                        .run_for_us = options.warmup_us + 30'000'000},
                       stop, &observer);

  const int64_t origin = loop->origin_us();
  const auto rel = [origin](int64_t t) { return t < 0 ? int64_t{-1} : t - origin; };
  r.onset_us = rel(window.onset_us.load());
  r.fault_end_us = rel(window.end_us.load());
  r.faulty_frames = camera.faulty_frames();
  r.loop = loop->counters();
  r.scheduler = loop->scheduler_counters();
  r.tactor = loop->tactor_counters();
  r.faults = observer.faults;
  r.recoveries = observer.recoveries;
  r.edges.assign(recorder.edges().begin(), recorder.edges().end());
  r.starts.assign(loop->pattern_starts().begin(), loop->pattern_starts().end());
  Measure(r);
  return r;
}

}  // namespace fs::testing
