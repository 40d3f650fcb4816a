#include "fs/firmware/loop.h"

#include <algorithm>
#include <string>

#include "fs/firmware/clock.h"
#include "fs/firmware/frame_view.h"

namespace fs::firmware {

const char* LoopStateName(LoopState state) {
  switch (state) {
    case LoopState::kStarting:
      return "starting";
    case LoopState::kRunning:
      return "running";
    case LoopState::kStalled:
      return "stalled";
    case LoopState::kRestarting:
      return "restarting";
    case LoopState::kStopped:
      return "stopped";
  }
  return "?";
}

Loop::Loop(const Config& config, drivers::FrameSource& source, drivers::TactorOutput& tactors,
           std::span<FrameRecord> records)
    : config_(config),
      source_(source),
      scheduler_(tactors, int64_t{config.max_on_ms} * 1000),
      records_(records) {}

Status Loop::Create(const Config& config, drivers::FrameSource& source,
                    drivers::TactorOutput& tactors, std::span<FrameRecord> records,
                    std::unique_ptr<Loop>& out) {
  const drivers::SourceInfo& info = source.info();
  std::unique_ptr<Loop> loop(new Loop(config, source, tactors, records));
  const size_t bytes = Pipeline::BytesNeeded(info.width, info.height, config);
  loop->arena_memory_ = std::make_unique<std::byte[]>(bytes);
  vision::Arena arena({loop->arena_memory_.get(), bytes});
  if (vision::InitError e = loop->pipeline_.Init(info.width, info.height, config, arena);
      e != vision::InitError::kNone) {
    return Status::Error("cannot start the vision pipeline for " + info.name + " (" +
                         std::to_string(info.width) + "x" + std::to_string(info.height) +
                         "): " + vision::Describe(e) + " (check camera.width/height and tool.*)");
  }
  loop->period_us_ = info.fps > 0 ? static_cast<int64_t>(1e6 / info.fps + 0.5) : int64_t{33'333};
  out = std::move(loop);
  return {};
}

Status Loop::Run(const LoopOptions& options, const std::atomic<bool>& stop,
                 LoopObserver* observer) {
  LoopObserver quiet;
  if (observer == nullptr) observer = &quiet;
  const drivers::SourceInfo& info = source_.info();
  const bool is_file = info.frame_count >= 0;

  origin_us_ = MonotonicUs();
  heartbeat_us_.store(0);
  TactorThread tactor_thread(
      scheduler_, origin_us_, /*poll_us=*/1000,
      TactorGuards{&stop, &heartbeat_us_, options.watchdog_us, config_.rt_priority});
  tactor_thread.Start();
  realtime_priority_ = tactor_thread.realtime_priority();
  state_ = LoopState::kStarting;
  last_frame_us_ = 0;
  observer->Ready();

  Status result;
  drivers::Frame frame;
  while (!stop.load(std::memory_order_relaxed)) {
    int64_t now = MonotonicUs() - origin_us_;
    heartbeat_us_.store(now, std::memory_order_relaxed);
    if (options.run_for_us > 0 && now >= options.run_for_us) break;

    if (state_ == LoopState::kRestarting) {
      if (now < next_restart_us_) {
        SleepUntilUs(origin_us_ + std::min(next_restart_us_, now + 50'000));
        continue;
      }
      if (Status s = source_.Restart(); s.ok()) {
        ++counters_.restarts;
        state_ = LoopState::kStalled;  // until the first frame arrives
        last_frame_us_ = now;          // the restart clock starts again
      } else {
        ++counters_.restart_failures;
        if (backoff_us_ == 0) observer->Fault(s.message());  // once per fault episode
        backoff_us_ = std::clamp(backoff_us_ * 2, int64_t{100'000}, options.max_backoff_us);
        next_restart_us_ = now + backoff_us_;
      }
      continue;
    }

    if (options.pace_at_fps) SleepUntilUs(origin_us_ + int64_t{index_} * period_us_);
    const int64_t wait_start = MonotonicUs();
    const drivers::ReadResult r = source_.Read(frame);
    const int64_t arrived = MonotonicUs();
    now = arrived - origin_us_;
    heartbeat_us_.store(now, std::memory_order_relaxed);

    if (r == drivers::ReadResult::kEnd) break;
    if (r == drivers::ReadResult::kFrame &&
        (frame.width != info.width || frame.height != info.height)) {
      // The pipeline's buffers are sized for one frame size; a camera that changed mode is
      // treated as failed and restarted.
      HandleNoFrame(drivers::ReadResult::kError, options, now, tactor_thread, observer);
      continue;
    }
    if (r != drivers::ReadResult::kFrame) {
      if (is_file && r == drivers::ReadResult::kError) {
        result = Status::Error(source_.last_error());
        break;
      }
      HandleNoFrame(r, options, now, tactor_thread, observer);
      continue;
    }

    wait_ns_.Record((arrived - wait_start) * 1000);
    if (fault_since_us_ >= 0) {
      fault_since_us_ = -1;
      backoff_us_ = 0;
      observer->Recovered();
    }
    state_ = LoopState::kRunning;
    if (have_sequence_ && frame.sequence > last_sequence_ + 1) {
      counters_.dropped += frame.sequence - last_sequence_ - 1;
    }
    last_sequence_ = frame.sequence;
    have_sequence_ = true;
    if (counters_.frames > 0) {
      const int64_t interval = now - last_frame_us_;
      interval_ns_.Record(interval * 1000);
      if (interval * 2 > period_us_ * 3) ++counters_.late_frames;
    }
    last_frame_us_ = now;

    const int64_t busy_us = ProcessFrame(frame, now);
    process_ns_.Record(busy_us * 1000);
    if (busy_us > period_us_) ++counters_.overruns;
    observer->Alive(now);
  }

  tactor_thread.Stop();  // joins, then every line off
  tactor_counters_ = tactor_thread.counters();
  state_ = LoopState::kStopped;
  return result;
}

int64_t Loop::ProcessFrame(const drivers::Frame& frame, int64_t t_us) {
  const int64_t start = MonotonicUs();
  FrameRecord scratch;
  FrameRecord& record = records_written_ < records_.size() ? records_[records_written_++] : scratch;
  const Decision d = pipeline_.Process(ToYuvView(frame), index_++, t_us, record);
  ++counters_.frames;
  if (d.cue != Cue::kNone) {
    if (scheduler_.Submit(d.pattern, t_us)) {
      ++counters_.cues;
    } else {
      ++counters_.queue_full;
    }
  }
  return MonotonicUs() - start;
}

void Loop::HandleNoFrame(drivers::ReadResult result, const LoopOptions& options, int64_t now_us,
                         TactorThread& tactor_thread, LoopObserver* observer) {
  if (result == drivers::ReadResult::kTimeout) {
    ++counters_.timeouts;
  } else {
    ++counters_.errors;
  }
  if (fault_since_us_ < 0) {
    // A new episode: the wearer must not feel cues computed from a camera that stopped.
    fault_since_us_ = last_frame_us_;
    ++counters_.stalls;
    tactor_thread.Silence();
    pipeline_.Reset();
    state_ = LoopState::kStalled;
    if (result == drivers::ReadResult::kTimeout) {
      observer->Fault("no frame from " + source_.info().name + " for " +
                      std::to_string((now_us - last_frame_us_) / 1000) +
                      " ms: tactors off until it comes back");
    } else {
      observer->Fault(source_.last_error().empty() ? source_.info().name + " failed"
                                                   : source_.last_error());
    }
  }
  if (result != drivers::ReadResult::kTimeout || now_us - last_frame_us_ >= options.restart_us) {
    state_ = LoopState::kRestarting;
    next_restart_us_ = now_us + backoff_us_;
  }
}

}  // namespace fs::firmware
