// Tactor scheduler: turns cue patterns into line edges on absolute deadlines (design §3, §5).
//
// The loop thread Submit()s a pattern with its start time; the tactor thread calls Advance(now)
// whenever it wakes, which applies every edge that is due. The scheduler never reads a clock:
// on the board its thread sleeps with clock_nanosleep(TIMER_ABSTIME) until the next deadline,
// and the bench drives it with clip time, so a replay gives the same edges on any machine.
//
// Rules, in order of precedence:
//   - at most one line is on at any time: a step turns the previous line off before the next on;
//   - no line stays on longer than max_on_us, whatever a pattern says (cut off and counted);
//   - the safety rules above and below are not patterns: they beat every pattern;
//   - then, by priority: a state pattern (the ring saying ready, camera lost, paused, ...;
//     ring_state.h) pre-empts everything, an alert pre-empts sequences and guidance, a corrective
//     sequence pre-empts guidance, a new guidance cue replaces a running guidance cue; a
//     lower-priority cue arriving during a higher one is dropped (guidance repeats anyway),
//     except during a state pattern: there it waits for the pattern's end (one slot, the
//     higher priority and then the newer kept). The ring holds cues back until it thinks a
//     state pattern is over, but this thread may have started the pattern a little late;
//   - Stop() drives every line off and forgets everything; Silence() does the same but keeps the
//     state patterns still queued (the "camera lost" that follows a stall's silence);
//   - a write the output refuses may have left a line stuck on: the scheduler drives every line
//     off, abandons the pattern, and until the output accepts an all-off again (retried at every
//     Advance) plays nothing and drops what arrives.
#pragma once

#include <array>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <span>

#include "fs/drivers/tactors.h"
#include "fs/firmware/counters.h"
#include "fs/firmware/spsc_queue.h"

namespace fs::firmware {

enum class CuePriority : uint8_t { kGuidance = 0, kCorrective = 1, kAlert = 2, kState = 3 };

// A pattern is a short list of steps: line `line` on for on_us, then every line off for gap_us.
// line = -1 is a pause (no line on).
struct Step {
  int8_t line = -1;
  uint32_t on_us = 0;
  uint32_t gap_us = 0;
};

struct Pattern {
  static constexpr int kMaxSteps = 12;
  std::array<Step, kMaxSteps> steps{};
  uint8_t count = 0;
  CuePriority priority = CuePriority::kGuidance;
  uint8_t cue = 0;  // the policy's cue id, for counters and logs

  // `lines` pulsed in order, each on for on_us and followed by gap_us.
  static Pattern Sequence(std::initializer_list<int> lines, uint32_t on_us, uint32_t gap_us,
                          CuePriority priority, uint8_t cue);
  int64_t DurationUs() const;
};

// A pattern that started to play, for the edge log's `pattern` column (which pattern drove an
// edge: the last one started at or before it).
struct PatternStart {
  int64_t t_us = 0;
  uint8_t cue = 0;
  // What it asked of the lines: each lit step's on time (every pattern's lit steps share one,
  // capped at tactors.max_on_ms; 0: none lit) and the whole pattern's length. The pulse
  // statistics measure each pulse against the width its own pattern asked for.
  uint32_t on_us = 0;
  uint32_t duration_us = 0;
};

struct SchedulerCounters {
  uint64_t submitted = 0;
  uint64_t queue_full = 0;  // Submit() found the queue full
  uint64_t started = 0;
  uint64_t preempted = 0;       // a running pattern cut short by an equal or higher priority
  uint64_t dropped = 0;         // arrived during a higher-priority pattern or a failing output
  uint64_t deferred = 0;        // arrived during a state pattern: started at its end
  uint64_t max_on_cutoffs = 0;  // a line forced off at max_on_us
  uint64_t write_failures = 0;  // the output refused an edge or an all-off
  uint64_t output_faults = 0;   // episodes in which the output refused writes
  uint64_t edges = 0;
};

// Named apart from the loop's own `queue_full` and `dropped` (cues, not patterns).
inline constexpr std::array<CounterField<SchedulerCounters>, 10> kSchedulerCounterFields{{
    {"patterns_submitted", &SchedulerCounters::submitted},
    {"scheduler_queue_full", &SchedulerCounters::queue_full},
    {"patterns_started", &SchedulerCounters::started},
    {"preempted", &SchedulerCounters::preempted},
    {"patterns_dropped", &SchedulerCounters::dropped},
    {"patterns_deferred", &SchedulerCounters::deferred},
    {"max_on_cutoffs", &SchedulerCounters::max_on_cutoffs},
    {"write_failures", &SchedulerCounters::write_failures},
    {"output_faults", &SchedulerCounters::output_faults},
    {"edges", &SchedulerCounters::edges},
}};
static_assert(NamesEveryField(kSchedulerCounterFields));

class Scheduler {
 public:
  static constexpr int64_t kIdle = std::numeric_limits<int64_t>::max();

  Scheduler(drivers::TactorOutput& output, int64_t max_on_us)
      : output_(output), max_on_us_(max_on_us) {}

  // Loop thread. Never blocks; false (and counted) when the queue is full.
  bool Submit(const Pattern& pattern, int64_t start_us);

  // Tactor thread. Applies every edge due at or before now_us and returns the next deadline
  // (kIdle when nothing is pending). With stamp_due_time, edges carry their due time (clip-time
  // replay); without, they carry now_us (the real clock, so the log shows real lateness).
  int64_t Advance(int64_t now_us, bool stamp_due_time);

  // Tactor thread (or after it has stopped). Every line off, queue and pattern forgotten.
  void Stop(int64_t now_us);
  // Tactor thread. Every line off, the running pattern and the queued and waiting cues
  // forgotten, except state patterns: a running one plays on, queued ones start (the camera
  // stalled: no guidance, but "camera lost").
  void Silence(int64_t now_us);
  // Tactor thread. Drops queued and waiting cues without touching the lines (while cues are
  // suppressed).
  void DiscardQueued();
  // Start-up. Each pattern that starts is logged here until it is full (then counted only).
  void set_start_log(std::span<PatternStart> log) {
    start_log_ = log;
    starts_logged_ = 0;
  }
  std::span<const PatternStart> starts() const { return start_log_.first(starts_logged_); }

  bool active() const { return active_; }
  // False from a refused write until the output accepts an all-off again.
  bool output_ok() const { return output_ok_; }
  int line_on() const { return line_on_; }
  const SchedulerCounters& counters() const { return counters_; }

 private:
  struct Pending {
    Pattern pattern;
    int64_t start_us = 0;
  };
  void Start(const Pending& p);
  // A cue that arrived during a state pattern, kept for the pattern's end.
  void Defer(const Pending& p);
  // Applies the running pattern's edges due at or before `until`.
  void RunUntil(int64_t until, int64_t now_us, bool stamp_due_time);
  void SetLine(int line, bool on, int64_t t_us);
  // A refused write: everything off (or the retry armed), the pattern abandoned.
  void OutputFailed(int64_t t_us);
  // Every line off. A refusal is counted (a new episode if the output was fine) and leaves
  // output_ok_ false, so the next Advance() tries again.
  void DriveAllOff(int64_t t_us);
  int64_t NextDue() const;

  drivers::TactorOutput& output_;
  const int64_t max_on_us_;
  SpscQueue<Pending, 16> queue_;

  // Tactor-thread state.
  bool active_ = false;
  Pattern pattern_;
  bool have_deferred_ = false;
  Pending deferred_;
  int step_ = 0;
  bool in_gap_ = false;       // false: the step's on phase is next or running
  int64_t next_due_ = kIdle;  // time of the next edge of the running pattern
  int line_on_ = -1;
  int64_t line_on_since_ = 0;
  bool output_ok_ = true;
  SchedulerCounters counters_;
  std::span<PatternStart> start_log_;
  size_t starts_logged_ = 0;
};

}  // namespace fs::firmware
