// `fingersight bench`: replay a video file in place of the camera and record what the ring does
// on every frame: what vision saw, the cue the policy chose, and every tactor edge the scheduler
// drove on the recording backend. Without --realtime the scheduler runs on clip time
// (frame / fps), so a replay gives the same edges on any machine.
//
// The hot loop (RunPreloaded) is the board's per-frame pipeline on buffers sized before it
// starts; it never allocates.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "fs/base/status.h"
#include "fs/bench/progress_bar.h"
#include "fs/bench/truth.h"
#include "fs/drivers/tactors.h"
#include "fs/drivers/video_file_source.h"
#include "fs/firmware/config.h"
#include "fs/firmware/pipeline.h"
#include "fs/firmware/policy.h"
#include "fs/firmware/pulse_stats.h"
#include "fs/firmware/ring_state.h"
#include "fs/firmware/scheduler.h"
#include "fs/firmware/stats.h"
#include "fs/vision/analyzer.h"

namespace fs::bench {

using firmware::Config;
using firmware::FrameRecord;
using firmware::LatencyHistogram;
using firmware::Pipeline;
using firmware::Scheduler;
using firmware::SchedulerCounters;

// A scripted button press: the command it gives, at clip time t_us.
struct Press {
  int64_t t_us = 0;
  firmware::Command command = firmware::Command::kPauseToggle;
};

// "2.5:short,6:long,9.1:double" (seconds of clip time, in any order) -> presses in time order.
// Errors name the item and the fix.
Result<std::vector<Press>> ParsePresses(std::string_view text);

struct BenchOptions {
  std::string video;
  bool preload = false;
  int repeat = 1;  // passes over the preloaded clip
  std::vector<Press> presses{};  // served before the first frame at or after each press
};

class Bench {
 public:
  // Opens the video and sizes every buffer for its frame size. Errors name the file and the fix.
  static Result<std::unique_ptr<Bench>> Open(const BenchOptions& options, const Config& config);

  // Decodes the whole clip into one buffer (allocated here, once).
  Status Preload();
  // Runs the pipeline over the preloaded frames `repeat` times; records the last pass. Each pass
  // starts from a fresh window, policy and scheduler, so every pass gives the same records and
  // edges. Never allocates.
  void RunPreloaded(int repeat);
  // Decodes and processes frame by frame; decode time is not in the processing statistics.
  // `stop` (a signal's flag), when set, ends the run early, after the current frame.
  Status RunStreaming(const std::atomic<bool>* stop = nullptr);
  // After Preload(): frames paced at the clip's fps on CLOCK_MONOTONIC, the scheduler on its own
  // thread with real deadlines (the recording backend stamps edges with real time from the start
  // of the run). Not deterministic; measures pulse-width error and cue latency. `stop`, when set,
  // turns every line off within a millisecond and ends the run; the edge log stays complete.
  void RunRealtime(const std::atomic<bool>* stop = nullptr);

  struct RealtimeStats {
    bool valid = false;
    firmware::PulseStats pulses;  // widths against the cue's on-time
    double latency_median_ms = 0;  // frame processed -> first edge of its cue
    double latency_p99_ms = 0;
  };
  RealtimeStats Realtime() const;

  const std::vector<FrameRecord>& records() const { return records_; }
  std::span<const drivers::Edge> edges() const { return recorder_.edges(); }
  const LatencyHistogram& processing() const { return processing_; }
  const SchedulerCounters& scheduler_counters() const { return scheduler_->counters(); }
  const drivers::SourceInfo& source() const { return source_->info(); }
  int passes() const { return static_cast<int>(counters_.passes); }
  // The bench's counters and its scheduler's, by name (the summary's `counters`).
  void RegisterCounters(firmware::CounterRegistry& registry) const;
  // Frames done, redrawn on `progress` while decoding and running (null: none). The bar must
  // outlive the runs.
  void set_progress(ProgressBar* progress) { progress_ = progress; }

  // `err_px`, when not empty (one per record, -1 where not computed), adds an err_px column.
  Status WriteCsv(const std::string& path, std::span<const double> err_px = {}) const;
  Status WriteEdges(const std::string& path) const;
  // `truth`, when given, adds the tip and target errors against ground truth and the contact
  // verdicts' confusion matrix.
  Status WriteSummary(const std::string& path, const TruthComparison* truth = nullptr) const;
  // What the ring did, for the person at the terminal: changes of state, cues, then totals.
  void PrintReport(std::FILE* out, const TruthComparison* truth = nullptr) const;

 private:
  Bench() = default;
  void BeginPass();
  // Submits a step's patterns (and notes when, for the cue latency).
  void Submit(const firmware::Outgoing& out, int64_t t_us);
  // drive_scheduler: apply due edges here (clip time); false when the tactor thread does.
  void Step(const vision::YuvView& frame, int32_t index, int64_t t_us, FrameRecord& record,
            bool drive_scheduler = true);
  void EndPass(int64_t t_us);

  Config config_;
  std::unique_ptr<drivers::VideoFileSource> source_;
  Pipeline pipeline_;
  std::vector<drivers::Edge> edge_storage_;
  drivers::RecordingTactors recorder_{{}};
  std::optional<Scheduler> scheduler_;
  std::optional<firmware::RingState> ring_;
  std::vector<Press> presses_;
  size_t next_press_ = 0;
  std::vector<firmware::PatternStart> starts_;  // the scheduler's start log (edge log names)
  std::vector<uint8_t> preloaded_;  // frames x (w * h * 3 / 2), I420
  int preloaded_frames_ = 0;
  std::vector<FrameRecord> records_;
  LatencyHistogram processing_;
  struct Counters {
    uint64_t passes = 0;
    uint64_t realtime_overruns = 0;  // frames that finished after the next frame was due
  };
  static constexpr std::array<firmware::CounterField<Counters>, 2> kCounterFields{{
      {"passes", &Counters::passes},
      {"realtime_overruns", &Counters::realtime_overruns},
  }};
  Counters counters_;
  bool realtime_ = false;
  std::vector<int64_t> submitted_us_;  // realtime: when each cue was handed over (sized at Preload)
  size_t submitted_count_ = 0;
  ProgressBar* progress_ = nullptr;
};

}  // namespace fs::bench
