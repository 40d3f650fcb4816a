// `fingersight sweep`: the tool-detection parameter sweep of seed 001 §2.2.1 (Fig. 4, design §6).
// For every clip and every (h, k) of the grid, the bench replays the clip with tool.h = h and
// tool.k = k and the tip it reports is compared with the clip's ground truth: mean, standard
// deviation and median of the tip error S, and N, the frames with a tip.
//
// Jobs (one per clip x setting) run on a small pool of threads, each job on a Bench of its own
// (a Bench holds only per-instance state; its Config is fixed at Open, so every job opens and
// preloads its clip itself). Results land in a slot per job, so they do not depend on the
// thread count or on the order jobs finish.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "fs/base/status.h"
#include "fs/bench/bench.h"
#include "fs/bench/truth.h"
#include "fs/firmware/config.h"

namespace fs::sweep {

struct SweepOptions {
  // Videos; clip i's truth CSV is truths[i] when given, else the video's path with .csv.
  std::vector<std::string> clips;
  std::vector<std::string> truths;  // empty, or one per clip in the same order
  std::vector<int> h{1, 7, 13};     // tool.h values (rows of the tables)
  std::vector<int> k{11, 17, 23};   // tool.k values (columns)
  // The settings `config` was built with ("key=value"), for the report; not applied here.
  std::vector<std::string> sets;
  int threads = 0;      // 0: std::thread::hardware_concurrency()
  std::string out_dir;  // the tables and plots go here (made if missing); empty: none
  // What every run starts from, built by firmware::LoadConfig; each run sets tool.h and tool.k.
  firmware::Config config;
};

// One clip at one setting.
struct SweepCell {
  int clip = 0;  // index into SweepResult::clips
  int h = 0;
  int k = 0;
  bench::TipAccuracy accuracy;  // frames compared, detected (N), mean/std/median S in px
  bench::CueAccuracy cues;      // direction cues against the true tip-to-target direction
};

struct SweepResult {
  std::vector<std::string> clips;       // display names: each video's file name without extension
  std::vector<std::string> clip_paths;  // as given
  std::vector<int> h;
  std::vector<int> k;
  std::vector<std::string> sets;
  std::vector<SweepCell> cells;  // clip-major, then h, then k (cells.size() = clips x h x k)

  const SweepCell& At(size_t clip, size_t h_index, size_t k_index) const {
    return cells[(clip * h.size() + h_index) * k.size() + k_index];
  }
};

// Runs the sweep and, when out_dir is set, writes sweep.csv, sweep.md, sweep.json, sweep.png and
// sweep.svg there.
// `progress` (nullptr: quiet) gets one line per finished job, in the order jobs finish:
//   "[ 7/45] checker_spoon_near h=13 k=11: 7.2 ± 5.0 px, 240/240 detected".
// Errors (one line naming the thing and the fix), all found before any job starts except the
// bench's own (a clip OpenCV cannot decode): no clips, a missing clip or truth file, a truth
// count that does not match the clips, an empty or repeated h/k list, an h or k the runtime
// refuses (ApplySetting's message), a bad --set, a truth whose rows are not the clip's frames
// (the truth of another clip). A clip scaled on input (camera.fit_*) has its truth scaled alike.
// On an error `out` is unspecified.
// Call from one thread; it starts and joins its own workers.
Status RunSweep(const SweepOptions& options, std::FILE* progress, SweepResult& out);

// The files RunSweep writes, for callers that build a SweepResult themselves. Errors name the
// file and the fix. Each path may be "-" (stdout).
//
// sweep.csv: clip,h,k,frames,detections,mean_px,std_px,median_px,cues_judged,wrong_cues,p10_px,
// q1_px,q3_px,p90_px (one row per cell, in order; the cue columns count direction cues judged
// against the truth's target and the wrong ones, as bench --truth's wrong_cue_rate: 0,0 on a clip
// whose truth has no target; the last four the spread of S).
Status WriteSweepCsv(const std::string& path, const SweepResult& result);
// sweep.md: per clip a table (rows h, columns k, cells "mean ± std, median [q1–q3] (N)"), the
// best setting, the paper's figures for comparison, and the version that made it.
std::string SweepMarkdown(const SweepResult& result);
Status WriteSweepMarkdown(const std::string& path, const SweepResult& result);
// sweep.json: the version, the effective config every run started from, the settings, the grid
// and every cell with its figures (px to 0.01).
Status WriteSweepJson(const std::string& path, const SweepResult& result,
                      const firmware::Config& config);
// sweep.png (1000x600) and sweep.svg (the same drawing): Fig. 4's layout. One group per (h, k),
// one colour per clip; per clip a box plot of S (quartiles, the median, whiskers at the 10th and
// 90th percentiles) beside the mean with a +-std bar, N above; a setting with N = 0 has only an
// "N=0" label.
Status WriteSweepPlot(const std::string& path, const SweepResult& result);
Status WriteSweepSvg(const std::string& path, const SweepResult& result);

// The name a clip goes by in tables and plots: the file name without its extension.
std::string ClipName(const std::string& path);

}  // namespace fs::sweep
