#include "fs/firmware/loop.h"

#include <algorithm>
#include <string>

#include "fs/firmware/clock.h"
#include "fs/firmware/frame_mailbox.h"
#include "fs/firmware/frame_view.h"
#include "fs/firmware/speech.h"

namespace fs::firmware {

namespace {

// A refused tactor write episode ends after this long without another (two guidance repeats).
constexpr int64_t kTactorQuietUs = 1'000'000;

// Camera restarts back off from 100 ms, doubling up to max_us (which may be shorter).
int64_t NextBackoff(int64_t backoff_us, int64_t max_us) {
  return std::min(std::max(backoff_us * 2, int64_t{100'000}), max_us);
}

// Why the pipeline must not read `f` with buffers sized for width x height (nullptr: it may).
// Drivers check their own buffers; this guards the interface whatever the backend.
const char* FrameDefect(const drivers::Frame& f, int width, int height) {
  if (f.width != width || f.height != height) return "a frame of another size";
  if (f.format != drivers::PixelFormat::kI420 && f.format != drivers::PixelFormat::kNv12) {
    return "a frame in an unknown pixel format";
  }
  if (f.y == nullptr || f.u == nullptr ||
      (f.format == drivers::PixelFormat::kI420 && f.v == nullptr)) {
    return "a frame with a missing plane";
  }
  const int chroma_bytes =
      f.format == drivers::PixelFormat::kNv12 ? 2 * ((width + 1) / 2) : (width + 1) / 2;
  if (f.y_stride < width || f.chroma_stride < chroma_bytes) {
    return "a frame whose rows are shorter than its width";
  }
  return nullptr;
}

}  // namespace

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
      scheduler_(tactors, int64_t{config.tactors.max_on_ms} * 1000),
      ring_(Resolved(config.state, config.guidance.pulse_ms, config.tactors.max_on_ms),
            config.guidance.mode, config.guidance.lost_ms),
      records_(records) {}

Result<std::unique_ptr<Loop>> Loop::Create(const Config& config, drivers::FrameSource& source,
                                           drivers::TactorOutput& tactors,
                                           std::span<FrameRecord> records,
                                           std::span<PatternStart> starts) {
  const drivers::SourceInfo& info = source.info();
  std::unique_ptr<Loop> loop(new Loop(config, source, tactors, records));
  loop->scheduler_.set_start_log(starts);
  FS_TRY(loop->pipeline_.Start(info.width, info.height, config, info.name));
  loop->period_us_ = info.fps > 0 ? static_cast<int64_t>(1e6 / info.fps + 0.5) : int64_t{33'333};
  return loop;
}

void Loop::RegisterCounters(CounterRegistry& registry) const {
  // The three tables name disjoint sets; a clash would be a bug in them (counters_test).
  (void)registry.AddAll(counters_, kLoopCounterFields);
  (void)registry.AddAll(scheduler_.counters(), kSchedulerCounterFields);
  (void)registry.AddAll(tactor_counters_, kTactorThreadCounterFields);
}

Status Loop::Run(const LoopOptions& options, const std::atomic<bool>& stop,
                 LoopObserver* observer) {
  LoopObserver quiet;
  if (observer == nullptr) observer = &quiet;
  observer_ = observer;
  const drivers::SourceInfo& info = source_.info();
  const bool is_file = info.frame_count >= 0;

  origin_us_ = options.origin_us > 0 ? options.origin_us : MonotonicUs();
  const int64_t start_us = MonotonicUs() - origin_us_;  // > 0 after a wait for the camera
  heartbeat_us_.store(start_us);
  TactorThread tactor_thread(
      scheduler_, origin_us_, /*poll_us=*/1000,
      TactorGuards{&stop, &heartbeat_us_, options.watchdog_us, config_.tactors.rt_priority});
  tactor_thread.Start();
  realtime_priority_ = tactor_thread.realtime_priority();
  state_ = LoopState::kStarting;
  last_frame_us_ = start_us;
  tactor_failures_seen_ = 0;
  tactor_fault_last_us_ = -1;
  observer->Ready();

  Status result;
  drivers::Frame frame;
  while (!stop.load(std::memory_order_relaxed)) {
    int64_t now = MonotonicUs() - origin_us_;
    heartbeat_us_.store(now, std::memory_order_relaxed);
    if (options.run_for_us > 0 && now >= options.run_for_us) break;
    ServeCommands(now);

    if (state_ == LoopState::kRestarting) {
      Submit(ring_.OnNoFrame(now, fault_since_us_), now);
      observer->Idle(now);
      PublishIdle(now);
      if (now < next_restart_us_) {
        SleepUntilUs(origin_us_ + std::min(next_restart_us_, now + 50'000));
        continue;
      }
      if (Status s = source_.Restart(); s.ok()) {
        ++counters_.restarts;
        restarted_in_episode_ = true;
        state_ = LoopState::kStalled;  // until the first frame arrives
        last_frame_us_ = now;          // the restart clock starts again
      } else {
        ++counters_.restart_failures;
        if (backoff_us_ == 0) observer->Fault(s.message());  // once per fault episode
        backoff_us_ = NextBackoff(backoff_us_, options.max_backoff_us);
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

    WatchTactors(tactor_thread, now, observer);

    if (r == drivers::ReadResult::kEnd) {
      if (!options.rewind_at_end || !is_file || !source_.Restart().ok()) break;
      ++counters_.rewinds;
      pipeline_.Reset();  // a scene cut: the mean window must not mix the end and the start
      have_sequence_ = false;
      continue;
    }
    if (r == drivers::ReadResult::kFrame) {
      // The pipeline's buffers are sized for one frame geometry; a camera that changed mode or
      // hands over a broken frame is treated as failed and restarted.
      if (const char* defect = FrameDefect(frame, info.width, info.height)) {
        ++counters_.bad_frames;
        HandleNoFrame(drivers::ReadResult::kError, defect, options, now, tactor_thread, observer);
        continue;
      }
    } else {
      if (is_file && r == drivers::ReadResult::kError) {
        result = Status::Unavailable(source_.last_error());
        break;
      }
      HandleNoFrame(r, {}, options, now, tactor_thread, observer);
      continue;
    }

    wait_ns_.Record((arrived - wait_start) * 1000);
    if (fault_since_us_ >= 0) {
      fault_since_us_ = -1;
      backoff_us_ = 0;
      restarted_in_episode_ = false;
      observer->Recovered("camera back, guiding again");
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

    const int64_t process_us = ProcessFrame(frame, now);
    process_ns_.Record(process_us * 1000);
    observer->Alive(now);
    if (MonotonicUs() - arrived > period_us_) ++counters_.overruns;
  }

  stopped_us_ = MonotonicUs() - origin_us_;
  observer_ = nullptr;  // nothing is played from here on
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
  const Outgoing out = ring_.OnFrame(d, record.tool != vision::ToolState::kNone, t_us);
  // What the wearer felt start on this frame: a cue that waited for a state pattern shows where
  // it played, a cue decided while paused not at all.
  record.cue = out.cue;
  record.state = out.state;
  last_record_ = record;
  Submit(out, t_us);
  if (mailbox_ != nullptr && counters_.frames % static_cast<uint64_t>(publish_every_) == 0) {
    LoopSnapshot snapshot;
    FillSnapshot(snapshot, t_us);
    mailbox_->Publish(snapshot, ToYuvView(frame));
  }
  return MonotonicUs() - start;
}

void Loop::Submit(const Outgoing& out, int64_t t_us) {
  for (const Pattern& p : out.list()) {
    if (!scheduler_.Submit(p, t_us)) {
      ++counters_.queue_full;
    } else if (p.priority == CuePriority::kState) {
      ++counters_.state_patterns;
      if (observer_ != nullptr) observer_->StatePlayed(static_cast<Cue>(p.cue), t_us);
      if (voice_ != nullptr) {
        if (const char* phrase = StatePhrase(static_cast<Cue>(p.cue))) (void)voice_->Say(phrase);
      }
    } else {
      ++counters_.cues;
      last_cue_ = static_cast<Cue>(p.cue);
      last_cue_us_ = t_us;
      last_cue_duration_us_ = p.DurationUs();
    }
  }
}

void Loop::FillSnapshot(LoopSnapshot& snapshot, int64_t now_us) const {
  snapshot.t_us = now_us;
  snapshot.record = last_record_;
  snapshot.has_frame = counters_.frames > 0;
  snapshot.state = state_;
  snapshot.mode = ring_.mode();
  snapshot.paused = ring_.paused();
  snapshot.camera_lost = ring_.camera_lost();
  snapshot.counters = counters_;
  snapshot.last_cue = last_cue_;
  snapshot.last_cue_us = last_cue_us_;
  snapshot.last_cue_duration_us = last_cue_duration_us_;
  const vision::TargetParams& t = pipeline_.analyzer().target().params();
  snapshot.target_colour = {t.y_min, t.y_max, t.u_min, t.u_max, t.v_min, t.v_max};
  snapshot.source_width = source_.info().width;
  snapshot.source_height = source_.info().height;
}

void Loop::PublishIdle(int64_t now_us) {
  if (mailbox_ == nullptr) return;
  if (last_idle_publish_us_ >= 0 && now_us - last_idle_publish_us_ < 100'000) return;
  last_idle_publish_us_ = now_us;
  LoopSnapshot snapshot;
  FillSnapshot(snapshot, now_us);
  mailbox_->PublishState(snapshot);
}

void Loop::ServeCommands(int64_t now_us) {
  Command c;
  while (commands_.Pop(c)) Serve(c, now_us);
  PageRequest r;
  while (page_sink_.queue.Pop(r)) ServePage(r, now_us);
}

void Loop::ServePage(const PageRequest& r, int64_t now_us) {
  switch (r.kind) {
    case PageRequest::Kind::kCommand:
      Serve(r.command, now_us);
      return;
    case PageRequest::Kind::kPlayState:
      ++counters_.commands;
      Submit(ring_.OnPlayState(r.state, now_us), now_us);
      return;
    case PageRequest::Kind::kTargetColour:
      // Between frames, on the loop thread: the next frame's colour test uses the new bounds.
      ++counters_.commands;
      if (r.colour.valid()) pipeline_.SetTargetColour(r.colour);
      return;
  }
}

void Loop::Serve(Command c, int64_t now_us) {
  ++counters_.commands;
  if (const int line = PulseLineOf(c); line >= 0) {
    // The fitter's tactor test: one guidance-length pulse at the priority of the ring's own
    // patterns, so neither guidance nor the out-of-view alert cuts or drops it; the scheduler's
    // one-line and on-time caps apply as to every pattern. Not held back by a pause.
    const Pattern pulse = Pattern::Sequence(
        {line}, static_cast<uint32_t>(config_.guidance.pulse_ms) * 1000u, 0, CuePriority::kState,
        static_cast<uint8_t>(CueOf(static_cast<Tactor>(line))));
    if (!scheduler_.Submit(pulse, now_us)) {
      ++counters_.queue_full;
    } else {
      ++counters_.cues;
      last_cue_ = static_cast<Cue>(pulse.cue);
      last_cue_us_ = now_us;
      last_cue_duration_us_ = pulse.DurationUs();
    }
    return;
  }
  const Mode mode_before = ring_.mode();
  const Outgoing out = ring_.OnCommand(c, now_us);
  if (ring_.mode() != mode_before) pipeline_.SetMode(ring_.mode());
  Submit(out, now_us);
  if (c == Command::kRepeat && voice_ != nullptr && !ring_.paused()) {
    // "Tell me again": the cue, and in words what the ring sees now.
    std::array<char, kScenePhraseBytes> phrase{};
    const drivers::SourceInfo& info = source_.info();
    DescribeScene(last_record_, pipeline_.mode(), config_.guidance, info.width, info.height,
                  phrase);
    (void)voice_->Say(phrase.data());
  }
}

void Loop::HandleNoFrame(drivers::ReadResult result, std::string_view defect,
                         const LoopOptions& options, int64_t now_us, TactorThread& tactor_thread,
                         LoopObserver* observer) {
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
    const drivers::SourceInfo& info = source_.info();
    if (!defect.empty()) {
      observer->Fault(info.name + " handed over " + std::string(defect) + " (" +
                      std::to_string(info.width) + "x" + std::to_string(info.height) +
                      " expected): tactors off, restarting it");
    } else if (result == drivers::ReadResult::kTimeout) {
      observer->Fault("no frame from " + info.name + " for " +
                      std::to_string((now_us - last_frame_us_) / 1000) +
                      " ms: tactors off until it comes back");
    } else {
      observer->Fault(source_.last_error().empty() ? source_.info().name + " failed"
                                                   : source_.last_error());
    }
  }
  // After the silence: the state pattern survives it (Scheduler::Silence).
  Submit(ring_.OnNoFrame(now_us, fault_since_us_), now_us);
  observer->Idle(now_us);
  PublishIdle(now_us);
  if (result != drivers::ReadResult::kTimeout || now_us - last_frame_us_ >= options.restart_us) {
    state_ = LoopState::kRestarting;
    // A camera that fails again after a restart that worked (broken frames, say) is backed off
    // like one that cannot be restarted, so it is not restarted at its frame rate.
    if (restarted_in_episode_) backoff_us_ = NextBackoff(backoff_us_, options.max_backoff_us);
    next_restart_us_ = now_us + backoff_us_;
  }
}

void Loop::WatchTactors(const TactorThread& tactor_thread, int64_t now_us, LoopObserver* observer) {
  const uint64_t failures = tactor_thread.write_failures();
  if (failures != tactor_failures_seen_ || !tactor_thread.output_ok()) {
    tactor_failures_seen_ = failures;
    if (tactor_fault_last_us_ < 0) {
      ++counters_.tactor_faults;
      observer->Fault(
          "a tactor write failed: every line driven off, cues paused until the GPIO lines "
          "answer again (check the wiring and tactors.chip)");
    }
    tactor_fault_last_us_ = now_us;
  } else if (tactor_fault_last_us_ >= 0 && now_us - tactor_fault_last_us_ >= kTactorQuietUs) {
    tactor_fault_last_us_ = -1;
    observer->Recovered("tactor writes work again, guiding");
    Submit(ring_.OnTactorsBack(now_us), now_us);
  }
}

}  // namespace fs::firmware
