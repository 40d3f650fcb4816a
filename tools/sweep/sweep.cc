#include "fs/sweep/sweep.h"

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <memory>
#include <mutex>
#include <new>
#include <string>
#include <system_error>
#include <thread>
#include <utility>

#include "fs/bench/truth.h"
#include "fs/drivers/video_file_source.h"
#include "fs/vision/image.h"

namespace fs::sweep {
namespace {

using firmware::Config;

std::string Join(const std::vector<int>& values) {
  std::string s;
  for (int v : values) s += (s.empty() ? "" : ",") + std::to_string(v);
  return s;
}

// An h or k list: not empty, no value twice, every value one the runtime takes.
Status CheckGrid(const Config& base, const std::vector<int>& values, const char* flag,
                 const char* key, const char* example) {
  if (values.empty()) {
    return Status::InvalidArgument(std::string(flag) + " is empty (give at least one value, e.g. " +
                                   flag + " " + example + ")");
  }
  for (size_t i = 0; i < values.size(); ++i) {
    if (std::find(values.begin(), values.begin() + static_cast<ptrdiff_t>(i), values[i]) !=
        values.begin() + static_cast<ptrdiff_t>(i)) {
      return Status::InvalidArgument(std::string(flag) + " " + Join(values) + " lists " +
                                     std::to_string(values[i]) + " twice (give each value once)");
    }
    Config probe = base;
    FS_TRY(firmware::ApplySetting(probe, key, std::to_string(values[i]))
               .WithPrefix(std::string(flag) + " " + std::to_string(values[i]) + ": "));
  }
  return {};
}

bool IsFile(const std::string& path) {
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec);
}

// What a worker needs; read-only once the threads start.
struct Job {
  size_t clip = 0;
  Config config;
};

struct Outcome {
  bool ran = false;
  Status status;
};

std::string ProgressLine(size_t done, size_t total, const std::string& clip, const SweepCell& c) {
  const int width = static_cast<int>(std::to_string(total).size());
  const bench::TipAccuracy& a = c.accuracy;
  char head[64];
  std::snprintf(head, sizeof head, "[%*zu/%zu] ", width, done, total);
  char tail[160];
  if (a.detected > 0) {
    std::snprintf(tail, sizeof tail, " h=%d k=%d: %.1f \u00b1 %.1f px, %d/%d detected", c.h, c.k,
                  a.mean_px, a.std_px, a.detected, a.frames);
  } else {
    std::snprintf(tail, sizeof tail, " h=%d k=%d: no detection, 0/%d detected", c.h, c.k, a.frames);
  }
  return head + clip + tail + "\n";
}

}  // namespace

std::string ClipName(const std::string& path) {
  return std::filesystem::path(path).stem().string();
}

namespace {

// Clips and truths exist and parse before any job starts (a typo should not cost a sweep).
Status ReadTruths(const SweepOptions& options, std::vector<std::vector<bench::TruthRow>>& truths,
                  SweepResult& out) {
  truths.assign(options.clips.size(), {});
  for (size_t i = 0; i < options.clips.size(); ++i) {
    const std::string& clip = options.clips[i];
    if (!IsFile(clip)) {
      return Status::NotFound("clip " + clip + ": no such file (check the --clips path)");
    }
    std::string truth = options.truths.empty() ? std::string() : options.truths[i];
    if (truth.empty()) {
      truth = std::filesystem::path(clip).replace_extension(".csv").string();
      if (!IsFile(truth)) {
        return Status::NotFound("no ground truth for " + clip + " (expected " + truth +
                                " next to it; pass --truth)");
      }
    } else if (!IsFile(truth)) {
      return Status::NotFound("ground truth " + truth + " for " + clip +
                              ": no such file (check the --truth path)");
    }
    FS_TRY(bench::ReadTruth(truth, truths[i]));
    // Opened once here, so a clip that cannot be read, or is too large, stops the sweep before
    // any job; its frame count and size are what the truth must match.
    std::unique_ptr<drivers::VideoFileSource> video;
    FS_TRY_ASSIGN(video, drivers::VideoFileSource::Open(clip, vision::kMaxWidth, vision::kMaxHeight,
                                                        options.config.camera.fit_width,
                                                        options.config.camera.fit_height));
    const drivers::SourceInfo& info = video->info();
    FS_TRY(bench::CheckTruthCoversClip(truth, truths[i], info.frame_count));
    bench::ScaleTruth(truths[i], info.file_width, info.file_height, info.width, info.height);
    out.clips.push_back(ClipName(clip));
    out.clip_paths.push_back(clip);
  }
  return {};
}

// One job per clip x h x k, each config checked as the runtime would; out.cells in job order.
Status MakeJobs(const SweepOptions& options, std::vector<Job>& jobs, SweepResult& out) {
  jobs.reserve(options.clips.size() * options.h.size() * options.k.size());
  for (size_t c = 0; c < options.clips.size(); ++c) {
    for (int h : options.h) {
      for (int k : options.k) {
        Job job{c, options.config};
        // Both were accepted by CheckGrid on the same config.
        (void)firmware::ApplySetting(job.config, "tool.h", std::to_string(h));
        (void)firmware::ApplySetting(job.config, "tool.k", std::to_string(k));
        FS_TRY(firmware::Validate(job.config)
                   .WithPrefix("h=" + std::to_string(h) + " k=" + std::to_string(k) + ": "));
        jobs.push_back(std::move(job));
        out.cells.push_back({static_cast<int>(c), h, k, {}, {}});
      }
    }
  }
  return {};
}

// One job: the clip preloaded and replayed, its tips compared with the truth.
Status RunJob(const SweepOptions& options, const Job& job,
              const std::vector<bench::TruthRow>& truth, SweepCell& cell) {
  try {
    // Scoped: the preloaded frames go before this worker takes its next job.
    std::unique_ptr<bench::Bench> bench;
    FS_TRY_ASSIGN(
        bench, bench::Bench::Open({.video = options.clips[job.clip], .preload = true, .repeat = 1},
                                  job.config));
    FS_TRY(bench->Preload());
    bench->RunPreloaded(1);
    cell.accuracy = bench::CompareTips(bench->records(), truth, job.config.vision.tool.n - 1);
    cell.cues = bench::CompareCues(
        bench->records(), truth,
        bench::CueJudgeFor(job.config.guidance, bench->source().width, bench->source().height));
    return {};
  } catch (const std::bad_alloc&) {
    // Every worker holds a whole decoded clip.
    return Status::ResourceExhausted("out of memory preloading " + options.clips[job.clip] +
                                     " (use fewer --threads)");
  }
}

// The jobs on `threads` workers (the calling thread is one); the first failure stops the rest.
// Returns the first failed job by index, so the message does not depend on scheduling.
Status RunJobs(const SweepOptions& options, const std::vector<Job>& jobs,
               const std::vector<std::vector<bench::TruthRow>>& truths, std::FILE* progress,
               SweepResult& out) {
  const size_t total = jobs.size();
  unsigned threads = options.threads > 0 ? static_cast<unsigned>(options.threads)
                                         : std::max(1u, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(std::min<size_t>(threads, total));

  std::vector<Outcome> outcomes(total);
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex progress_mutex;
  size_t done = 0;  // guarded by progress_mutex

  const auto worker = [&] {
    for (;;) {
      if (failed.load(std::memory_order_relaxed)) return;
      const size_t i = next.fetch_add(1, std::memory_order_relaxed);
      if (i >= total) return;
      const Job& job = jobs[i];
      Outcome& outcome = outcomes[i];
      outcome.ran = true;
      SweepCell& cell = out.cells[i];
      outcome.status = RunJob(options, job, truths[job.clip], cell);
      if (!outcome.status.ok()) {
        failed.store(true, std::memory_order_relaxed);
        return;
      }
      std::lock_guard<std::mutex> lock(progress_mutex);
      ++done;
      if (progress != nullptr) {
        std::fputs(ProgressLine(done, total, out.clips[job.clip], cell).c_str(), progress);
        std::fflush(progress);
      }
    }
  };

  std::vector<std::thread> pool;
  pool.reserve(threads);
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();

  for (const Outcome& o : outcomes) {
    if (o.ran && !o.status.ok()) return o.status;
  }
  return {};
}

Status WriteReports(const std::string& out_dir, const SweepResult& out,
                    const firmware::Config& config) {
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) {
    return Status::FromErrno(
        ec.value(), "cannot create " + out_dir + ": " + ec.message() + " (check the --out path)");
  }
  const std::filesystem::path dir(out_dir);
  FS_TRY(WriteSweepCsv((dir / "sweep.csv").string(), out));
  FS_TRY(WriteSweepMarkdown((dir / "sweep.md").string(), out));
  FS_TRY(WriteSweepJson((dir / "sweep.json").string(), out, config));
  FS_TRY(WriteSweepPlot((dir / "sweep.png").string(), out));
  return WriteSweepSvg((dir / "sweep.svg").string(), out);
}

}  // namespace

Status RunSweep(const SweepOptions& options, std::FILE* progress, SweepResult& out) {
  out = SweepResult{};
  if (options.clips.empty()) {
    return Status::InvalidArgument("no clips to sweep (pass --clips A.avi [B.avi ...])");
  }
  if (!options.truths.empty() && options.truths.size() != options.clips.size()) {
    return Status::InvalidArgument("--truth: " + std::to_string(options.truths.size()) +
                                   " truth file(s) for " + std::to_string(options.clips.size()) +
                                   " clips (give one per clip, in the same order, or none to use "
                                   "the CSV next to each clip)");
  }
  // Every run starts from options.config (built by firmware::LoadConfig) and sets h and k.
  FS_TRY(CheckGrid(options.config, options.h, "--h", "tool.h", "1,7,13"));
  FS_TRY(CheckGrid(options.config, options.k, "--k", "tool.k", "11,17,23"));
  std::vector<std::vector<bench::TruthRow>> truths;
  FS_TRY(ReadTruths(options, truths, out));
  out.h = options.h;
  out.k = options.k;
  out.sets = options.sets;
  std::vector<Job> jobs;
  FS_TRY(MakeJobs(options, jobs, out));
  FS_TRY(RunJobs(options, jobs, truths, progress, out));
  if (!options.out_dir.empty()) FS_TRY(WriteReports(options.out_dir, out, options.config));
  return {};
}

}  // namespace fs::sweep
