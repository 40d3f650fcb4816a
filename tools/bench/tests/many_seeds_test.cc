// Whole runs over many seeds per clip class: one lucky seed proves nothing (a real-photo clip's
// mean error ranged from 11 to 101 px over nine seeds). Each class is eight tools/clipgen clips
// from scoring seeds 5201-5208, which no default was tuned on (the defaults were chosen on the
// tuning seeds 101-116 and 11-15, tools/eval/README.md), made here with fs_clipgen and replayed
// with the bench; the tip errors of the eight are pooled. Each class asserts its pooled mean and
// 90th percentile against two bounds:
//   - a ceiling that must never be crossed: the paper's mean error (23.4 px at 7 cm, 68.4 px at
//     10.5 cm, seed 001, h = 13, k = 11); the paper gives no quantile, so p90 has none;
//   - a regression bound from today's result on these very clips (the generator is
//     deterministic): measured value x 1.25 + 1 px. The quarter covers what differs between
//     builds of the same code (the MJPG codec and libm of another suite or architecture) and
//     changes too small to call a regression; anything worse fails. Re-measure and re-set the
//     bounds when perception work moves the results (the test prints them).
// Plain build only (tools/bench/CMakeLists.txt): about 70 s of clips and replays.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "fs/bench/bench.h"
#include "fs/bench/truth.h"
#include "fs/firmware/pulse_stats.h"

namespace fs::bench {
namespace {

constexpr int kSeeds[] = {5201, 5202, 5203, 5204, 5205, 5206, 5207, 5208};  // scoring
constexpr double kPaperNearMeanPx = 23.4;
constexpr double kPaperFarMeanPx = 68.4;

struct Pooled {
  std::vector<double> errors;  // every scored frame of every seed
  int frames = 0;
  int detected = 0;
  double mean = 0;
  double p90 = 0;
  std::vector<double> seed_means;
};

// Makes `clipgen_args` for one seed and replays it; the frames' tip errors go into `pool`.
void ReplaySeed(const std::string& name, const std::string& clipgen_args, int seed,
                Pooled& pool) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "many_seeds";
  std::filesystem::create_directories(dir);
  const std::string base = (dir / (name + "_" + std::to_string(seed))).string();
  const std::string command = std::string(FS_CLIPGEN) + " " + clipgen_args + " --seed " +
                              std::to_string(seed) + " --out " + base + ".avi > /dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;

  Config config;
  auto made = Bench::Open({.video = base + ".avi", .preload = true}, config);
  ASSERT_TRUE(made.ok()) << made.status().message();
  std::unique_ptr<Bench> bench = std::move(made).value();
  ASSERT_TRUE(bench->Preload().ok());
  bench->RunPreloaded(1);
  std::vector<TruthRow> truth;
  ASSERT_TRUE(ReadTruth(base + ".csv", truth).ok());
  const TipAccuracy a = CompareTips(bench->records(), truth, config.vision.tool.n - 1);
  pool.frames += a.frames;
  pool.detected += a.detected;
  pool.seed_means.push_back(a.mean_px);
  for (double e : TipErrors(bench->records(), truth, config.vision.tool.n - 1)) {
    if (e >= 0) pool.errors.push_back(e);
  }
  std::filesystem::remove(base + ".avi");
  std::filesystem::remove(base + ".csv");
}

Pooled ReplayClass(const std::string& name, const std::string& clipgen_args) {
  Pooled pool;
  for (int seed : kSeeds) ReplaySeed(name, clipgen_args, seed, pool);
  if (!pool.errors.empty()) {
    double sum = 0;
    for (double e : pool.errors) sum += e;
    pool.mean = sum / static_cast<double>(pool.errors.size());
    // Copied by range, not by vector's copy constructor: GCC 14 at -O3 (Debian 13) sees a null
    // dereference in the inlined copy constructor that cannot happen (-Wnull-dereference).
    std::vector<double> copy(pool.errors.begin(), pool.errors.end());
    pool.p90 = firmware::SampleQuantile(std::move(copy), 0.9);
  }
  std::string per_seed;
  for (double m : pool.seed_means) per_seed += " " + std::to_string(m).substr(0, 5);
  std::printf("  %-12s reported %d of %d frames, mean %.1f px, p90 %.1f px; per seed:%s\n",
              name.c_str(), pool.detected, pool.frames, pool.mean, pool.p90, per_seed.c_str());
  return pool;
}

double RegressionBound(double measured_px) { return measured_px * 1.25 + 1.0; }

double Reported(const Pooled& p) {
  return p.frames > 0 ? static_cast<double>(p.detected) / p.frames : 0;
}

// Each class: its clipgen arguments, the paper's ceiling, today's pooled figures (measured
// 2026-12-24 on these clips, tools/dev figures: mean, p90, px) from which the regression bounds
// follow, and the share of frames with a reported tip it must keep (today 99.2 %, photo 97.9 %:
// a tip is reported once seen three times, tool.confirm_frames; 99.7-100 % before).
struct Class {
  const char* name;
  const char* clipgen_args;
  double ceiling_mean_px;
  double today_mean_px;
  double today_p90_px;
  double min_reported;
};

constexpr Class kClasses[] = {
    {"spoon_near", "--type checker --tool spoon --distance near", kPaperNearMeanPx,
     4.9, 10.0, 0.985},
    {"spoon_far", "--type checker --tool spoon --distance far", kPaperFarMeanPx, 3.4, 7.1, 0.985},
    {"photo_spoon", "--type photo --tool spoon --distance near", kPaperNearMeanPx,
     5.9, 12.2, 0.97},
    {"fork_near", "--type checker --tool fork --distance near", kPaperNearMeanPx,
     16.5, 36.1, 0.985},
};

void PrintTo(const Class& c, std::ostream* os) { *os << c.name; }

class ManySeeds : public ::testing::TestWithParam<Class> {};

TEST_P(ManySeeds, PooledErrorStaysUnderThePaperAndTodaysFigures) {
  const Class& c = GetParam();
  const Pooled p = ReplayClass(c.name, c.clipgen_args);
  ASSERT_EQ(p.seed_means.size(), std::size(kSeeds));
  EXPECT_GE(Reported(p), c.min_reported);
  EXPECT_LT(p.mean, c.ceiling_mean_px) << "the paper's mean error";
  EXPECT_LT(p.mean, RegressionBound(c.today_mean_px)) << "today: " << c.today_mean_px;
  EXPECT_LT(p.p90, RegressionBound(c.today_p90_px)) << "today: " << c.today_p90_px;
}

INSTANTIATE_TEST_SUITE_P(Scoring, ManySeeds, ::testing::ValuesIn(kClasses),
                         [](const ::testing::TestParamInfo<Class>& param_info) {
                           return std::string(param_info.param.name);
                         });

}  // namespace
}  // namespace fs::bench
