#include "fs/bench/bench.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <optional>

#include "fs/bench/clip_time.h"
#include "fs/firmware/clock.h"
#include "fs/firmware/frame_view.h"
#include "fs/firmware/output_files.h"
#include "fs/firmware/pulse_stats.h"
#include "fs/firmware/summary.h"
#include "fs/firmware/tactor_thread.h"

namespace fs::bench {
namespace {

using Clock = std::chrono::steady_clock;
using firmware::CopyToI420;
using firmware::Cue;
using firmware::CueName;
using firmware::Decision;
using firmware::MeasurePulses;
using firmware::MonotonicUs;
using firmware::Motion;
using firmware::MotionName;
using firmware::Pattern;
using firmware::PulseStats;
using firmware::SampleQuantile;
using firmware::SleepUntilUs;
using firmware::TactorGuards;
using firmware::TactorThread;
using firmware::ToYuvView;
using firmware::WriteEdgeLog;
using firmware::WriteFrameCsv;
using firmware::WriteText;

size_t I420Bytes(int w, int h) { return static_cast<size_t>(w) * h * 3 / 2; }

using firmware::Json;

// The summary's `truth` section: tip and target error against ground truth, and the contact
// verdicts' confusion matrix.
Json TruthJson(const TruthComparison& truth) {
  Json j;
  const TipAccuracy& tip = truth.tip;
  const auto px = firmware::ToHundredthPx;
  j["tip_err_px"] = {{"mean", px(tip.mean_px)}, {"median", px(tip.median_px)},
                     {"std", px(tip.std_px)},   {"q1", px(tip.q1_px)},
                     {"q3", px(tip.q3_px)},     {"p90", px(tip.p90_px)}};
  j["frames"] = tip.frames;
  j["detect_rate"] = tip.frames > 0 ? static_cast<double>(tip.detected) / tip.frames : 0.0;
  j["wrong_tip_rate"] = tip.frames > 0 ? static_cast<double>(tip.wrong) / tip.frames : 0.0;
  const TargetAccuracy& ta = truth.target;
  j["target_err_px"] = {{"mean", px(ta.mean_px)}, {"median", px(ta.median_px)}};
  j["target_frames"] = ta.frames;
  j["target_detect_rate"] = ta.frames > 0 ? static_cast<double>(ta.detected) / ta.frames : 0.0;
  j["target_false_frames"] = ta.false_seen;
  const MotionConfusion& m = truth.motion;
  Json columns = Json::array();
  for (Motion v : MotionConfusion::kVerdicts) columns.push_back(MotionName(v));
  columns.push_back("none");
  Json rows = Json::object();
  for (const MotionConfusion::Row& r : m.rows) {
    Json row = Json::object();
    for (size_t c = 0; c < r.counts.size(); ++c) row[columns[c].get<std::string>()] = r.counts[c];
    rows[r.event] = row;
  }
  j["motion_confusion"] = {
      {"window_frames", m.window_frames}, {"columns", columns}, {"rows", rows}};
  j["motion_events"] = m.events;
  j["motion_correct"] = m.correct;
  j["motion_accuracy"] = m.events > 0 ? Json(m.accuracy()) : Json(nullptr);
  j["motion_unmatched_verdicts"] = m.unmatched;
  j["motion_unsure"] = m.unsure;
  j["wrong_sequences"] = m.wrong_sequences;
  const CueAccuracy& c = truth.cues;
  j["direction_cues"] = c.cues;
  j["cues_judged"] = c.judged;
  j["wrong_cues"] = c.wrong;
  j["wrong_cue_rate"] = c.has_rate() ? Json(c.wrong_rate()) : Json(nullptr);
  j["wrong_cues_without_truth"] = c.no_truth;
  return j;
}

// One line per change of what the ring believes, at clip time. Seen and held both mean the
// ring has a tip; the switch between them is in the CSV, not here.
void PrintTimeline(std::FILE* out, std::span<const FrameRecord> records, double fps) {
  bool last_tool = false;
  bool last_target = false;
  for (const FrameRecord& r : records) {
    const double t = static_cast<double>(r.frame) / fps;
    const bool has_tool = r.tool != vision::ToolState::kNone;
    if (has_tool != last_tool) {
      if (has_tool) {
        std::fprintf(out, "  %6.2f s  frame %4d  tool found, tip (%d, %d)\n", t, r.frame, r.tip.x,
                     r.tip.y);
      } else {
        std::fprintf(out, "  %6.2f s  frame %4d  tool lost (%s)\n", t, r.frame,
                     vision::Describe(r.reason));
      }
      last_tool = has_tool;
    }
    if (r.target != last_target) {
      if (r.target) {
        std::fprintf(out, "  %6.2f s  frame %4d  target seen at (%.0f, %.0f), %d px\n", t, r.frame,
                     r.target_x, r.target_y, r.target_area);
      } else {
        std::fprintf(out, "  %6.2f s  frame %4d  target out of view\n", t, r.frame);
      }
      last_target = r.target;
    }
    if (r.state != Cue::kNone) {
      std::fprintf(out, "  %6.2f s  frame %4d  state %s\n", t, r.frame, CueName(r.state));
    }
    if (r.motion != Motion::kNone) {
      std::fprintf(out, "  %6.2f s  frame %4d  contact: %s -> %s sequence\n", t, r.frame,
                   MotionName(r.motion), CueName(r.cue));
    } else if (r.cue != Cue::kNone) {
      std::fprintf(out, "  %6.2f s  frame %4d  cue %s%s\n", t, r.frame, CueName(r.cue),
                   r.tool == vision::ToolState::kHeld ? " (tip held)" : "");
    }
  }
}

// The truth comparison in three lines: tip, target, contact verdicts.
void PrintTruth(std::FILE* out, const TruthComparison& truth) {
  const TipAccuracy& tip = truth.tip;
  std::fprintf(out,
               "truth: tip reported on %d of %d frames; error mean %.1f px, median %.1f px, "
               "std %.1f px; %d tips off by more than %.0f px\n",
               tip.detected, tip.frames, tip.mean_px, tip.median_px, tip.std_px, tip.wrong,
               TipAccuracy::kWrongTipPx);
  const TargetAccuracy& ta = truth.target;
  std::fprintf(out,
               "truth: target found on %d of %d frames that show it; centroid error mean "
               "%.1f px, median %.1f px; %d frames with a target the truth does not show\n",
               ta.detected, ta.frames, ta.mean_px, ta.median_px, ta.false_seen);
  const MotionConfusion& m = truth.motion;
  std::string pairs;
  for (const MotionConfusion::Row& r : m.rows) {
    for (size_t c = 0; c < r.counts.size(); ++c) {
      if (r.counts[c] == 0) continue;
      const char* verdict = c < MotionConfusion::kVerdicts.size()
                                ? MotionName(MotionConfusion::kVerdicts[c])
                                : "none";
      pairs += (pairs.empty() ? "" : ", ") + r.event + " -> " + verdict;
      if (r.counts[c] > 1) pairs += " x" + std::to_string(r.counts[c]);
    }
  }
  std::fprintf(out,
               "truth: %d contact event%s, verdict right on %d (%.0f%%) within %d frames%s%s; "
               "%d verdict%s outside any event; %d wrong sequence%s\n",
               m.events, m.events == 1 ? "" : "s", m.correct, 100.0 * m.accuracy(), m.window_frames,
               pairs.empty() ? "" : ": ", pairs.c_str(), m.unmatched, m.unmatched == 1 ? "" : "s",
               m.wrong_sequences, m.wrong_sequences == 1 ? "" : "s");
  const CueAccuracy& c = truth.cues;
  if (c.has_rate()) {
    std::fprintf(out,
                 "truth: %d direction cue%s, %d wrong (%.1f%%: sent the hand away from the target, "
                 "along the smaller axis, or from a tip or target that was not there: %d)\n",
                 c.cues, c.cues == 1 ? "" : "s", c.wrong, 100.0 * c.wrong_rate(), c.no_truth);
  } else {
    std::fprintf(out, "truth: %d direction cue%s, not judged (the truth labels no target)\n",
                 c.cues, c.cues == 1 ? "" : "s");
  }
}

}  // namespace

Result<std::vector<Press>> ParsePresses(std::string_view text) {
  std::vector<Press> presses;
  while (!text.empty()) {
    const size_t comma = text.find(',');
    const std::string item(text.substr(0, comma));
    text = comma == std::string_view::npos ? std::string_view{} : text.substr(comma + 1);
    const size_t colon = item.find(':');
    const auto bad = [&item](const std::string& why) {
      return Status::InvalidArgument("--press " + item + ": " + why +
                                     " (write SECONDS:short|long|double, e.g. 2.5:short)");
    };
    if (colon == std::string::npos) return bad("no ':'");
    char* end = nullptr;
    const std::string seconds = item.substr(0, colon);
    const double t = std::strtod(seconds.c_str(), &end);
    if (seconds.empty() || *end != '\0' || !(t >= 0) || t > 1e6) {
      return bad("'" + seconds + "' is not a time in seconds");
    }
    const std::optional<firmware::Command> c = firmware::CommandForPress(item.substr(colon + 1));
    if (!c) return bad("'" + item.substr(colon + 1) + "' is not a press");
    presses.push_back({static_cast<int64_t>(std::llround(t * 1e6)), *c});
  }
  std::stable_sort(presses.begin(), presses.end(),
                   [](const Press& a, const Press& b) { return a.t_us < b.t_us; });
  return presses;
}

Result<std::unique_ptr<Bench>> Bench::Open(const BenchOptions& options, const Config& config) {
  std::unique_ptr<Bench> bench(new Bench());
  bench->config_ = config;
  bench->presses_ = options.presses;
  FS_TRY_ASSIGN(bench->source_,
                drivers::VideoFileSource::Open(options.video, vision::kMaxWidth, vision::kMaxHeight,
                                               config.camera.fit_width, config.camera.fit_height));
  const drivers::SourceInfo& info = bench->source_->info();
  FS_TRY(bench->pipeline_.Start(info.width, info.height, config, info.name));
  const size_t frames_hint =
      info.frame_count > 0 ? static_cast<size_t>(info.frame_count) + 16 : 1024;
  bench->records_.reserve(frames_hint);
  // A cue is at most Pattern::kMaxSteps pulses (two edges each); at most one starts per frame.
  bench->edge_storage_.resize(frames_hint * 2 * Pattern::kMaxSteps + 64);
  bench->recorder_ = drivers::RecordingTactors(bench->edge_storage_);
  bench->starts_.resize(frames_hint * 2 + options.presses.size() + 64);
  bench->BeginPass();
  return bench;
}

void Bench::BeginPass() {
  pipeline_.Reset();
  pipeline_.SetMode(config_.guidance.mode);  // a pressed mode switch does not outlive its pass
  recorder_.Clear();
  scheduler_.emplace(recorder_, int64_t{config_.tactors.max_on_ms} * 1000);
  scheduler_->set_start_log(starts_);
  ring_.emplace(firmware::Resolved(config_.state, config_.guidance.pulse_ms,
                                   config_.tactors.max_on_ms),
                config_.guidance.mode, config_.guidance.lost_ms);
  next_press_ = 0;
  submitted_count_ = 0;
  counters_.realtime_overruns = 0;
}

void Bench::Step(const vision::YuvView& frame, int32_t index, int64_t t_us, FrameRecord& record,
                 bool drive_scheduler) {
  const Clock::time_point start = Clock::now();
  // The presses due by this frame, as the board loop serves its button at each turn.
  Cue answered = Cue::kNone;
  for (; next_press_ < presses_.size() && presses_[next_press_].t_us <= t_us; ++next_press_) {
    const firmware::Command c = presses_[next_press_].command;
    const firmware::Outgoing answer = ring_->OnCommand(c, t_us);
    if (c == firmware::Command::kModeToggle) pipeline_.SetMode(ring_->mode());
    if (answer.state != Cue::kNone) answered = answer.state;
    Submit(answer, t_us);
  }
  const Decision d = pipeline_.Process(frame, index, t_us, record);
  const firmware::Outgoing out =
      ring_->OnFrame(d, record.tool != vision::ToolState::kNone, t_us);
  // As the board loop records it: the cue that started on this frame (ring_state.h).
  record.cue = out.cue;
  record.state = out.state != Cue::kNone ? out.state : answered;
  Submit(out, t_us);
  if (drive_scheduler) (void)scheduler_->Advance(t_us, /*stamp_due_time=*/true);
  processing_.Record(
      std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - start).count());
}

void Bench::Submit(const firmware::Outgoing& out, int64_t t_us) {
  for (const Pattern& p : out.list()) {
    if (scheduler_->Submit(p, t_us) && submitted_count_ < submitted_us_.size()) {
      submitted_us_[submitted_count_++] = t_us;
    }
  }
}

void Bench::EndPass(int64_t t_us) {
  // Let the last cue finish on clip time, then everything off.
  for (int64_t next = scheduler_->Advance(t_us, true); next != Scheduler::kIdle;) {
    t_us = next;
    next = scheduler_->Advance(t_us, true);
  }
  scheduler_->Stop(t_us);
}

Status Bench::Preload() {
  const drivers::SourceInfo& info = source_->info();
  const size_t frame_bytes = I420Bytes(info.width, info.height);
  // Size from the container's count when it has one; grow (here, not in the loop) if it lied.
  preloaded_.reserve(frame_bytes *
                     static_cast<size_t>(info.frame_count > 0 ? info.frame_count : 300));
  drivers::Frame f;
  int frames = 0;
  for (;;) {
    const drivers::ReadResult r = source_->Read(f);
    if (r == drivers::ReadResult::kEnd) break;
    if (r != drivers::ReadResult::kFrame) return Status::Unavailable(source_->last_error());
    const size_t at = preloaded_.size();
    preloaded_.resize(at + frame_bytes);
    CopyToI420(f, preloaded_.data() + at);
    ++frames;
    if (progress_ != nullptr) progress_->Update("decode", frames, info.frame_count);
  }
  preloaded_frames_ = frames;
  records_.assign(static_cast<size_t>(frames), FrameRecord{});
  // A cue and a state pattern per frame at most, and each press's answer.
  submitted_us_.assign(static_cast<size_t>(frames) * 2 + presses_.size(), 0);
  return {};
}

void Bench::RunPreloaded(int repeat) {
  const drivers::SourceInfo& info = source_->info();
  const size_t frame_bytes = I420Bytes(info.width, info.height);
  for (int pass = 0; pass < repeat; ++pass) {
    if (pass > 0 || counters_.passes > 0) BeginPass();
    for (int32_t i = 0; i < preloaded_frames_; ++i) {
      const vision::YuvView view = firmware::PackedI420View(
          preloaded_.data() + frame_bytes * static_cast<size_t>(i), info.width, info.height);
      Step(view, i, ClipTimeUs(i, info.fps), records_[static_cast<size_t>(i)]);
      if (progress_ != nullptr) {
        progress_->Update("run", int64_t{pass} * preloaded_frames_ + i + 1,
                          int64_t{repeat} * preloaded_frames_);
      }
    }
    EndPass(ClipTimeUs(preloaded_frames_, info.fps));
    ++counters_.passes;
  }
}

void Bench::RunRealtime(const std::atomic<bool>* stop) {
  const drivers::SourceInfo& info = source_->info();
  const size_t frame_bytes = I420Bytes(info.width, info.height);
  if (counters_.passes > 0) BeginPass();
  realtime_ = true;
  const int64_t origin = MonotonicUs();
  TactorThread tactors(*scheduler_, origin, /*poll_us=*/1000,
                       TactorGuards{stop, nullptr, 0, config_.tactors.rt_priority});
  tactors.Start();
  const auto stopped = [stop] { return stop != nullptr && stop->load(std::memory_order_relaxed); };
  int32_t i = 0;
  for (; i < preloaded_frames_ && !stopped(); ++i) {
    const int64_t due = ClipTimeUs(i, info.fps);
    SleepUntilUs(origin + due);
    const vision::YuvView view = firmware::PackedI420View(
        preloaded_.data() + frame_bytes * static_cast<size_t>(i), info.width, info.height);
    Step(view, i, MonotonicUs() - origin, records_[static_cast<size_t>(i)],
         /*drive_scheduler=*/false);
    if (MonotonicUs() - origin > ClipTimeUs(i + 1, info.fps)) ++counters_.realtime_overruns;
    if (progress_ != nullptr) progress_->Update("realtime", i + 1, preloaded_frames_);
  }
  records_.resize(static_cast<size_t>(i));  // stopped early: only the frames that ran
  // Let the last cue play out (the longest sequence is well under a second), then all off.
  for (int ms = 0; ms < 1000 && !stopped(); ms += 10) SleepUntilUs(MonotonicUs() + 10'000);
  tactors.Stop();
  ++counters_.passes;
}

Bench::RealtimeStats Bench::Realtime() const {
  RealtimeStats st;
  if (!realtime_) return st;
  st.valid = true;
  st.pulses = MeasurePulses(edges(), scheduler_->starts());
  std::vector<double> latencies;
  // Latency: from handing a cue over to the first edge at or after it.
  size_t e = 0;
  const auto all = edges();
  for (size_t c = 0; c < submitted_count_; ++c) {
    while (e < all.size() && !(all[e].on && all[e].t_us >= submitted_us_[c])) ++e;
    if (e == all.size()) break;
    latencies.push_back(static_cast<double>(all[e].t_us - submitted_us_[c]) / 1000.0);
  }
  st.latency_median_ms = SampleQuantile(latencies, 0.5);
  st.latency_p99_ms = SampleQuantile(latencies, 0.99);
  return st;
}

Status Bench::RunStreaming(const std::atomic<bool>* stop) {
  const drivers::SourceInfo& info = source_->info();
  drivers::Frame f;
  records_.clear();
  int32_t i = 0;
  for (;; ++i) {
    if (stop != nullptr && stop->load(std::memory_order_relaxed)) break;
    const drivers::ReadResult r = source_->Read(f);
    if (r == drivers::ReadResult::kEnd) break;
    if (r != drivers::ReadResult::kFrame) {
      scheduler_->Stop(ClipTimeUs(i, info.fps));
      return Status::Unavailable(source_->last_error());
    }
    records_.emplace_back();
    Step(ToYuvView(f), i, ClipTimeUs(i, info.fps), records_.back());
    if (progress_ != nullptr) progress_->Update("run", i + 1, info.frame_count);
  }
  EndPass(ClipTimeUs(i, info.fps));
  counters_.passes = 1;
  return {};
}

Status Bench::WriteCsv(const std::string& path, std::span<const double> err_px) const {
  return WriteFrameCsv(path, records_, err_px);
}

Status Bench::WriteEdges(const std::string& path) const {
  return WriteEdgeLog(path, edges(), scheduler_->starts());
}

void Bench::RegisterCounters(firmware::CounterRegistry& registry) const {
  (void)registry.AddAll(counters_, kCounterFields);
  (void)registry.AddAll(scheduler_->counters(), firmware::kSchedulerCounterFields);
}

Status Bench::WriteSummary(const std::string& path, const TruthComparison* truth) const {
  Json j = firmware::SummaryHead("bench", source(), config_, records_.size());
  j["perception"] = firmware::PerceptionJson(records_);
  firmware::CounterRegistry counters;
  RegisterCounters(counters);
  j["counters"] = firmware::CountersJson(counters);
  j["timing_ms"] = {{"process", firmware::DurationsMsJson(processing_)}};
  if (const RealtimeStats rt = Realtime(); rt.valid) {
    j["pulses"] = firmware::PulsesJson(rt.pulses);
    j["cue_latency_ms"] = {{"median", firmware::ToMicrosecond(rt.latency_median_ms)},
                           {"p99", firmware::ToMicrosecond(rt.latency_p99_ms)}};
  }
  j["tactors"] = firmware::RecordingJson(recorder_);
  if (truth != nullptr) j["truth"] = TruthJson(*truth);
  return WriteText(path, j.dump(2) + "\n");
}

void Bench::PrintReport(std::FILE* out, const TruthComparison* truth) const {
  const drivers::SourceInfo& info = source();
  const vision::ToolParams& p = config_.vision.tool;
  std::fprintf(out, "bench: %s, %dx%d at %.1f fps, %zu frames; tool n=%d h=%d k=%d %s hand%s\n",
               info.name.c_str(), info.width, info.height, info.fps, records_.size(), p.n, p.h, p.k,
               p.hand == Hand::kRight ? "right" : "left",
               p.entry == Entry::kBottom ? ", from the bottom centre" : "");
  PrintTimeline(out, records_, info.fps);
  const firmware::PerceptionCounts seen = firmware::CountPerception(records_);
  std::fprintf(out,
               "summary: tool on %.0f%% of frames, target on %.0f%%; %zu tactor edges; processing "
               "per frame median %.3g ms, p99 %.3g ms (%d pass%s)\n",
               100.0 * seen.Rate(seen.tool), 100.0 * seen.Rate(seen.target), edges().size(),
               static_cast<double>(processing_.Estimate(0.5)) / 1e6,
               static_cast<double>(processing_.Estimate(0.99)) / 1e6, passes(),
               passes() == 1 ? "" : "es");
  if (const RealtimeStats rt = Realtime(); rt.valid) {
    std::fprintf(out,
                 "realtime: %d pulses, width median %.2f ms, p99 |error| %.2f ms; cue to first "
                 "edge median %.2f ms, p99 %.2f ms; %d frame overruns; %d pulses pre-empted\n",
                 rt.pulses.pulses, rt.pulses.median_ms, rt.pulses.p99_abs_error_ms,
                 rt.latency_median_ms, rt.latency_p99_ms,
                 static_cast<int>(counters_.realtime_overruns), rt.pulses.preempted);
  }
  if (truth != nullptr) PrintTruth(out, *truth);
}

}  // namespace fs::bench
