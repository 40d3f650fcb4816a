// The board's fixed-rate loop: camera frame in, vision and policy, cue out to the tactor thread.
//
//   camera (driver thread / kernel queue)        loop thread                   tactor thread
//   newest frame wins, older ones are  ──Read──▶ Pipeline::Process ──Submit──▶ Scheduler
//   re-queued at once (drop, not queue)          counters, heartbeat   SPSC     (deadlines)
//
// The camera sets the rate: Read() blocks until the newest frame (or a stall timeout). Video
// files stand in for the camera and are paced at their own fps. Nothing is allocated, locked
// across stages or logged per frame; faults are reported to the observer once per episode.
//
// States: kRunning while frames arrive; kStalled when none came for the stall time (every line
// off at once, the background model reset); kRestarting when none came for restart_us or the
// camera failed (Restart(), retried with back-off until it works or the loop is stopped).
// A frame the pipeline cannot read safely (another size, a missing plane, rows shorter than the
// width, an unknown format) counts as a camera failure. Tactor writes that fail are handled by
// the tactor thread (every line off, retried); the loop reports them as their own episode.
//
// What the wearer feels of all this (ring_state.h): ready at the first frame; camera_lost when
// an episode starts and every state.lost_repeat_ms while it lasts, camera_back when frames come
// again; fault when tactor writes work again. The service watchdog is petted on every turn, with
// or without frames (Alive, Idle): it guards against a hung loop, not a missing camera. Commands
// posted by the button thread (Post) pause, resume, switch the mode or repeat the last cue; the
// setup page's (page_commands(), a queue of its own) also pulse one tactor. With a mailbox
// (set_mailbox), every Nth processed frame's luma and state is published for the setup page,
// and the state on each turn without a frame; the page reads it on its own thread.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>

#include "fs/base/status.h"
#include "fs/drivers/frame_source.h"
#include "fs/drivers/tactors.h"
#include "fs/drivers/voice.h"
#include "fs/firmware/button_thread.h"
#include "fs/firmware/config.h"
#include "fs/firmware/counters.h"
#include "fs/firmware/pipeline.h"
#include "fs/firmware/ring_state.h"
#include "fs/firmware/scheduler.h"
#include "fs/firmware/spsc_queue.h"
#include "fs/firmware/stats.h"
#include "fs/firmware/tactor_thread.h"

namespace fs::firmware {

class FrameMailbox;  // frame_mailbox.h
struct LoopSnapshot;

// What the setup page may ask of the loop (web.h): the button's commands (Post), a state pattern
// to play (the fitter checks the wearer knows it), and the target's colour bounds to use from the
// next frame on (a colour learnt on the page). One producer thread; no call blocks, each returns
// false when the page's fixed queue is full.
class PageSink : public CommandSink {
 public:
  virtual bool PlayState(Cue state) = 0;
  virtual bool SetTargetColour(const vision::ColourRange& colour) = 0;
};

enum class LoopState : uint8_t { kStarting, kRunning, kStalled, kRestarting, kStopped };
const char* LoopStateName(LoopState state);

struct LoopOptions {
  bool pace_at_fps = false;        // video files: hand frames over at the clip's rate
  int64_t restart_us = 2'000'000;  // no frame this long (or a camera error): restart it
  int64_t max_backoff_us = 2'000'000;
  int64_t watchdog_us = 500'000;  // the tactor thread's guard on the loop heartbeat (0: off)
  int64_t run_for_us = 0;         // 0: until stopped or the source ends
  bool rewind_at_end = false;     // files: play the clip again from the start (soaks)
  // CLOCK_MONOTONIC time that loop time (edges, heartbeats, run_for_us) counts from; 0: the
  // start of Run(). RunRing starts it before waiting for a camera, so one edge log covers both.
  int64_t origin_us = 0;
};

// Fixed storage, written by the loop thread; read them after Run() returns.
struct LoopCounters {
  uint64_t frames = 0;       // processed
  uint64_t dropped = 0;      // frames the camera delivered that the loop never saw
  uint64_t late_frames = 0;  // deadline misses: a frame came more than 1.5 periods after the last
  uint64_t overruns = 0;     // the loop's work for a frame took longer than a frame period
  uint64_t timeouts = 0;     // Read() gave up waiting (each one a stall period)
  uint64_t stalls = 0;       // episodes with no frames (lines silenced each time)
  uint64_t errors = 0;       // Read() failed, or handed over a frame counted in bad_frames
  uint64_t bad_frames = 0;   // frames that could not be read safely (size, planes, strides)
  uint64_t restarts = 0;     // successful camera restarts
  uint64_t restart_failures = 0;
  uint64_t cues = 0;           // cues handed to the scheduler
  uint64_t queue_full = 0;     // cues the scheduler's queue refused
  uint64_t tactor_faults = 0;  // episodes of tactor writes refused (the tactor thread's output)
  uint64_t rewinds = 0;        // rewind_at_end: times the clip started over
  uint64_t commands = 0;       // wearer commands served (button, bench --press)
  uint64_t state_patterns = 0;  // state patterns handed to the scheduler (ready, camera_lost, ...)
};

inline constexpr std::array<CounterField<LoopCounters>, 16> kLoopCounterFields{{
    {"frames", &LoopCounters::frames},
    {"dropped", &LoopCounters::dropped},
    {"late_frames", &LoopCounters::late_frames},
    {"overruns", &LoopCounters::overruns},
    {"timeouts", &LoopCounters::timeouts},
    {"stalls", &LoopCounters::stalls},
    {"errors", &LoopCounters::errors},
    {"bad_frames", &LoopCounters::bad_frames},
    {"restarts", &LoopCounters::restarts},
    {"restart_failures", &LoopCounters::restart_failures},
    {"cues", &LoopCounters::cues},
    {"queue_full", &LoopCounters::queue_full},
    {"tactor_faults", &LoopCounters::tactor_faults},
    {"rewinds", &LoopCounters::rewinds},
    {"commands", &LoopCounters::commands},
    {"state_patterns", &LoopCounters::state_patterns},
}};
static_assert(NamesEveryField(kLoopCounterFields));

// Hooks for the service manager and the terminal, called from the loop thread. Fault() and
// Recovered() happen once per fault episode (not per frame); Alive() once per processed frame.
// `what` is one line for the wearer's helper: what went wrong, or what came back.
class LoopObserver {
 public:
  virtual ~LoopObserver() = default;
  virtual void Ready() {}
  virtual void Alive(int64_t /*t_us*/) {}
  // A turn of the loop without a frame (the camera stalled or is being restarted): the loop is
  // alive, the camera is not.
  virtual void Idle(int64_t /*t_us*/) {}
  virtual void Fault(std::string_view /*what*/) {}
  virtual void Recovered(std::string_view /*what*/) {}
  // A state pattern was handed to the tactors (ready, camera_lost, paused, ...): rare, like
  // faults, never per frame.
  virtual void StatePlayed(Cue /*state*/, int64_t /*t_us*/) {}
};

class Loop final : public CommandSink {
 public:
  // Sizes every buffer for the source's frame size. `records`, when not empty, receives frame i's
  // record at index i until it is full (the run's CSV); it is never grown. `starts`, when not
  // empty, logs each pattern that starts (the edge log's pattern names), likewise.
  static Result<std::unique_ptr<Loop>> Create(const Config& config, drivers::FrameSource& source,
                                              drivers::TactorOutput& tactors,
                                              std::span<FrameRecord> records,
                                              std::span<PatternStart> starts = {});

  // Runs until `stop` is set, the source ends, or run_for_us passes. The tactor thread lives
  // inside this call: every line is off when it returns, whatever the reason. Returns an error
  // only for faults it cannot ride out (none today: camera faults are retried).
  Status Run(const LoopOptions& options, const std::atomic<bool>& stop, LoopObserver* observer);

  // One producer thread (the button's): a command for the loop, served at its next turn, with
  // or without frames. Never blocks; false when the queue is full.
  bool Post(Command command) override { return commands_.Push(command); }
  // The setup page's commands (web.h): a second fixed SPSC queue, so the button thread stays the
  // first one's only producer. One producer thread (the web side serializes its own); never
  // blocks; false when full. Served at the same turn as the button's.
  PageSink& page_commands() { return page_sink_; }

  // Start-up. Publishes every `every`th processed frame (and the state on turns without one) to
  // `mailbox`, sized for the source's frames; nullptr: none. It must outlive Run().
  void set_mailbox(FrameMailbox* mailbox, int every = 1) {
    mailbox_ = mailbox;
    publish_every_ = every < 1 ? 1 : every;
  }

  // Start-up. With a voice (voice.enabled), each state pattern is also said, and a double press
  // (Command::kRepeat) says what the ring sees ("target up and left, near"). Say() copies into a
  // fixed queue: nothing is allocated on the loop thread. The voice must outlive Run().
  void set_voice(drivers::Voice* voice) { voice_ = voice; }

  LoopState state() const { return state_; }
  const RingState& ring() const { return ring_; }
  const LoopCounters& counters() const { return counters_; }
  const TactorThreadCounters& tactor_counters() const { return tactor_counters_; }
  const SchedulerCounters& scheduler_counters() const { return scheduler_.counters(); }
  std::span<const PatternStart> pattern_starts() const { return scheduler_.starts(); }
  // The loop's, the scheduler's and the tactor thread's counters, by name.
  void RegisterCounters(CounterRegistry& registry) const;
  // Per-stage timing in ns: waiting for the camera, vision + policy, frame-to-frame interval.
  const LatencyHistogram& wait_ns() const { return wait_ns_; }
  const LatencyHistogram& process_ns() const { return process_ns_; }
  const LatencyHistogram& interval_ns() const { return interval_ns_; }
  size_t records_written() const { return records_written_; }
  // The tactor thread's SCHED_FIFO priority in the last Run() (0: normal scheduling).
  int realtime_priority() const { return realtime_priority_; }
  int64_t frame_period_us() const { return period_us_; }
  // CLOCK_MONOTONIC time the run started; edges and heartbeats are relative to it.
  int64_t origin_us() const { return origin_us_; }
  // Loop time the last Run() stopped guiding (before the tactor thread turned everything off).
  int64_t stopped_us() const { return stopped_us_; }

 private:
  Loop(const Config& config, drivers::FrameSource& source, drivers::TactorOutput& tactors,
       std::span<FrameRecord> records);
  // One processed frame: vision, policy, cue. Returns the processing time in us.
  int64_t ProcessFrame(const drivers::Frame& frame, int64_t t_us);
  // No frame: silence once per episode, restart when it has lasted too long. `defect`, when not
  // empty, says why a delivered frame was refused (the episode's report).
  void HandleNoFrame(drivers::ReadResult result, std::string_view defect,
                     const LoopOptions& options, int64_t now_us, TactorThread& tactor_thread,
                     LoopObserver* observer);
  // Hands a step's patterns to the scheduler, counted.
  void Submit(const Outgoing& out, int64_t t_us);
  // Serves the commands posted since the last turn.
  void ServeCommands(int64_t now_us);
  void Serve(Command command, int64_t now_us);
  // The mailbox's snapshot of the loop now (no image).
  void FillSnapshot(LoopSnapshot& snapshot, int64_t now_us) const;
  // A turn without a frame: the state for the setup page, at most every 100 ms.
  void PublishIdle(int64_t now_us);
  // Once per frame: reports a tactor-write episode when it starts and when it has passed.
  void WatchTactors(const TactorThread& tactor_thread, int64_t now_us, LoopObserver* observer);

  Config config_;
  drivers::FrameSource& source_;
  Scheduler scheduler_;
  RingState ring_;
  SpscQueue<Command, 8> commands_;
  // The page's requests, fixed size: a command, a state to play, or colour bounds.
  struct PageRequest {
    enum class Kind : uint8_t { kCommand, kPlayState, kTargetColour };
    Kind kind = Kind::kCommand;
    Command command = Command::kPause;
    Cue state = Cue::kNone;
    vision::ColourRange colour;
  };
  class PageQueue final : public PageSink {
   public:
    bool Post(Command command) override {
      return queue.Push({PageRequest::Kind::kCommand, command, Cue::kNone, {}});
    }
    bool PlayState(Cue state) override {
      return queue.Push({PageRequest::Kind::kPlayState, Command::kPause, state, {}});
    }
    bool SetTargetColour(const vision::ColourRange& colour) override {
      return queue.Push({PageRequest::Kind::kTargetColour, Command::kPause, Cue::kNone, colour});
    }
    SpscQueue<PageRequest, 8> queue;
  };
  void ServePage(const PageRequest& request, int64_t now_us);
  PageQueue page_sink_;
  FrameMailbox* mailbox_ = nullptr;
  int publish_every_ = 1;
  int64_t last_idle_publish_us_ = -1;
  Cue last_cue_ = Cue::kNone;  // the last cue that started, for the page
  int64_t last_cue_us_ = -1;
  int64_t last_cue_duration_us_ = 0;
  LoopObserver* observer_ = nullptr;  // during Run()
  drivers::Voice* voice_ = nullptr;
  FrameRecord last_record_;  // the last frame's, for the spoken description
  std::span<FrameRecord> records_;
  size_t records_written_ = 0;
  Pipeline pipeline_;
  int64_t period_us_ = 33'333;

  LoopState state_ = LoopState::kStarting;
  int realtime_priority_ = 0;
  LoopCounters counters_;
  TactorThreadCounters tactor_counters_;
  LatencyHistogram wait_ns_;
  LatencyHistogram process_ns_;
  LatencyHistogram interval_ns_;
  std::atomic<int64_t> heartbeat_us_{0};
  int64_t origin_us_ = 0;
  int64_t stopped_us_ = 0;
  int64_t last_frame_us_ = -1;  // loop time of the last frame
  uint64_t last_sequence_ = 0;
  bool have_sequence_ = false;
  int64_t fault_since_us_ = -1;  // start of the current fault episode
  int64_t next_restart_us_ = 0;
  int64_t backoff_us_ = 0;
  bool restarted_in_episode_ = false;  // a restart worked, yet the fault went on
  int32_t index_ = 0;
  uint64_t tactor_failures_seen_ = 0;
  int64_t tactor_fault_last_us_ = -1;  // loop time a refused write was last seen (-1: healthy)
};

}  // namespace fs::firmware
