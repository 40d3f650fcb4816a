#include "fs/firmware/scheduler.h"

#include <algorithm>

namespace fs::firmware {

Pattern Pattern::Sequence(std::initializer_list<int> lines, uint32_t on_us, uint32_t gap_us,
                          CuePriority priority, uint8_t cue) {
  Pattern p;
  p.priority = priority;
  p.cue = cue;
  for (int line : lines) {
    if (p.count == kMaxSteps) break;
    p.steps[p.count++] = {static_cast<int8_t>(line), on_us, gap_us};
  }
  return p;
}

int64_t Pattern::DurationUs() const {
  int64_t total = 0;
  for (int i = 0; i < count; ++i) total += int64_t{steps[i].on_us} + steps[i].gap_us;
  return total;
}

bool Scheduler::Submit(const Pattern& pattern, int64_t start_us) {
  if (!queue_.Push({pattern, start_us})) {
    ++counters_.queue_full;
    return false;
  }
  ++counters_.submitted;
  return true;
}

void Scheduler::SetLine(int line, bool on, int64_t t_us) {
  bool ok = true;
  if (on) {
    if (line_on_ >= 0 && line_on_ != line) ok = output_.Set(line_on_, false, t_us);
    ok = ok && output_.Set(line, true, t_us);
    line_on_ = line;
    line_on_since_ = t_us;
  } else {
    ok = output_.Set(line, false, t_us);
    line_on_ = -1;
  }
  counters_.edges += 1;
  if (!ok) OutputFailed(t_us);
}

void Scheduler::OutputFailed(int64_t t_us) {
  // A line we could not drive might be stuck on: everything off now, and if the output refuses
  // that too, again at every Advance() until it takes it. Nothing plays in between.
  ++counters_.write_failures;
  if (output_ok_) ++counters_.output_faults;
  output_ok_ = false;
  active_ = false;
  have_deferred_ = false;
  line_on_ = -1;
  DriveAllOff(t_us);
}

void Scheduler::DriveAllOff(int64_t t_us) {
  const bool ok = output_.AllOff(t_us);
  if (!ok) {
    ++counters_.write_failures;
    if (output_ok_) ++counters_.output_faults;
  }
  output_ok_ = ok;
}

void Scheduler::Start(const Pending& p) {
  ++counters_.started;
  if (starts_logged_ < start_log_.size()) {
    PatternStart& log = start_log_[starts_logged_++];
    log = {p.start_us, p.pattern.cue, 0, static_cast<uint32_t>(p.pattern.DurationUs())};
    for (int i = 0; i < p.pattern.count; ++i) {
      const Step& s = p.pattern.steps[static_cast<size_t>(i)];
      if (s.line < 0) continue;
      log.on_us = static_cast<uint32_t>(std::min<int64_t>(s.on_us, max_on_us_));
      break;
    }
  }
  pattern_ = p.pattern;
  active_ = pattern_.count > 0;
  step_ = 0;
  in_gap_ = false;
  next_due_ = p.start_us;
}

void Scheduler::Defer(const Pending& p) {
  if (have_deferred_ && p.pattern.priority < deferred_.pattern.priority) {
    ++counters_.dropped;
    return;
  }
  if (have_deferred_) ++counters_.dropped;  // the older one, replaced
  ++counters_.deferred;
  deferred_ = p;
  have_deferred_ = true;
}

void Scheduler::RunUntil(int64_t until, int64_t now_us, bool stamp_due_time) {
  while (active_ && next_due_ <= until) {
    const int64_t t = next_due_;
    const int64_t stamp = stamp_due_time ? t : now_us;
    if (step_ == pattern_.count) {  // the last gap has passed
      active_ = false;
      if (have_deferred_) {  // what waited for this state pattern starts where it ended
        have_deferred_ = false;
        Start({deferred_.pattern, std::max(deferred_.start_us, t)});
        continue;
      }
      break;
    }
    const Step& s = pattern_.steps[static_cast<size_t>(step_)];
    if (!in_gap_) {
      const int64_t on = std::min<int64_t>(s.on_us, max_on_us_);
      if (s.line >= 0 && s.line < kTactorCount && on > 0) SetLine(s.line, true, stamp);
      in_gap_ = true;
      // On the real clock the pulse runs its full width from when the line really rose: a
      // thread woken late (a busy kernel) would otherwise cut it short, or to nothing at all.
      next_due_ = stamp + on;
    } else {
      if (line_on_ >= 0) SetLine(line_on_, false, stamp);
      in_gap_ = false;
      ++step_;
      next_due_ = t + s.gap_us;
    }
  }
}

int64_t Scheduler::Advance(int64_t now_us, bool stamp_due_time) {
  Pending p;
  if (!output_ok_) {
    DriveAllOff(now_us);
    if (!output_ok_) {
      while (queue_.Pop(p)) ++counters_.dropped;
      return kIdle;  // the caller's poll brings the next retry
    }
  }
  while (queue_.Pop(p)) {
    // The old pattern's edges that fell before the new one began still happen, in order.
    RunUntil(std::min(p.start_us, now_us), now_us, stamp_due_time);
    if (active_ && p.pattern.priority < pattern_.priority) {
      if (pattern_.priority == CuePriority::kState) {
        Defer(p);
      } else {
        ++counters_.dropped;
      }
      continue;
    }
    if (active_) ++counters_.preempted;
    if (line_on_ >= 0) SetLine(line_on_, false, stamp_due_time ? p.start_us : now_us);
    // On the real clock a cue picked up late starts now, so its pulses keep their full width.
    Start({p.pattern, stamp_due_time ? p.start_us : std::max(p.start_us, now_us)});
  }
  RunUntil(now_us, now_us, stamp_due_time);
  // Safety net: nothing in a pattern can exceed max_on_us, but a failed off-write could.
  if (line_on_ >= 0 && now_us - line_on_since_ > max_on_us_) {
    ++counters_.max_on_cutoffs;
    SetLine(line_on_, false, stamp_due_time ? line_on_since_ + max_on_us_ : now_us);
  }
  return NextDue();
}

int64_t Scheduler::NextDue() const {
  int64_t due = active_ ? next_due_ : kIdle;
  if (line_on_ >= 0) due = std::min(due, line_on_since_ + max_on_us_);
  return due;
}

void Scheduler::DiscardQueued() {
  have_deferred_ = false;
  Pending discard;
  while (queue_.Pop(discard)) {
  }
}

void Scheduler::Silence(int64_t now_us) {
  // A state pattern already playing is no cue computed from the camera: it plays on (it may be
  // the very "camera lost" the loop queued just before this silence was served).
  have_deferred_ = false;
  if (!(active_ && pattern_.priority == CuePriority::kState)) {
    active_ = false;
    line_on_ = -1;
    DriveAllOff(now_us);
  }
  Pending p;
  while (queue_.Pop(p)) {
    if (p.pattern.priority != CuePriority::kState || !output_ok_) continue;
    if (active_) ++counters_.preempted;
    Start({p.pattern, std::max(p.start_us, now_us)});
  }
}

void Scheduler::Stop(int64_t now_us) {
  DiscardQueued();
  active_ = false;
  line_on_ = -1;
  DriveAllOff(now_us);
}

}  // namespace fs::firmware
