// The tactor identification study (seed 001 §2.1) on a fake clock and the recording tactors:
// balanced reproducible orders, exact confusion matrices, one pulse of exactly the duration per
// signal, all lines off on every exit, a profile that loads as a config; and the terminal's raw
// mode on a pseudo-terminal.
#include "fs/study/study.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "fs/drivers/tactors.h"
#include "fs/firmware/config.h"
#include "fs/firmware/policy.h"
#include "fs/firmware/ring_state.h"

namespace fs::study {
namespace {

using drivers::Edge;
using Matrix = std::array<std::array<int, 4>, 4>;
constexpr int kUp = LineOf(Tactor::kUp), kRight = LineOf(Tactor::kRight),
              kDown = LineOf(Tactor::kDown), kLeft = LineOf(Tactor::kLeft);
constexpr int kPerBlock = 40;  // 10 signals per direction
constexpr int kBlocks = 3;     // 60, 90, 120 ms

struct Rig {
  std::vector<Edge> storage = std::vector<Edge>(4096);
  drivers::RecordingTactors tactors{storage};
  FakeStudyClock clock;
  StudyResult result;

  Status Run(const StudyOptions& options, const std::string& script) {
    std::istringstream in(script);
    ScriptedAnswers answers(in);
    return RunStudy(options, tactors, answers, clock, nullptr, result);
  }
};

StudyOptions NoTraining() {
  StudyOptions o;
  o.training = false;
  return o;
}

std::vector<int> BlockOrder(const StudyOptions& o, int block) {
  return MakeTrialOrder(o.per_direction, BlockSeed(o.seed, block));
}

std::string Words(const std::vector<int>& answers) {
  std::string s;
  for (int a : answers) s += std::string(TactorName(a)) + "\n";
  return s;
}

// The order of one block answered correctly except for `count` signals of `truth` per mistake,
// which are answered `answer` instead.
struct Mistake {
  int truth;
  int answer;
  int count;
};
std::vector<int> AnswersWith(const std::vector<int>& order, const std::vector<Mistake>& mistakes) {
  std::vector<int> answers = order;
  for (const Mistake& m : mistakes) {
    int left = m.count;
    for (size_t i = 0; i < order.size() && left > 0; ++i) {
      if (order[i] == m.truth && answers[i] == order[i]) {
        answers[i] = m.answer;
        --left;
      }
    }
  }
  return answers;
}

std::array<int, 4> Counts(const std::vector<int>& order) {
  std::array<int, 4> n{};
  for (int d : order) ++n[static_cast<size_t>(d)];
  return n;
}

std::filesystem::path TempPath(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("fs_study_test_" + std::to_string(::getpid()) + "_" + name);
}

std::string ReadAll(const std::filesystem::path& path) {
  std::ostringstream text;
  text << std::ifstream(path).rdbuf();
  return text.str();
}

DurationResult Rate(int duration_ms, int errors, int trials) {
  DurationResult d;
  d.duration_ms = duration_ms;
  d.errors = errors;
  d.trials = trials;
  return d;
}

TEST(TrialOrder, FortyTrialsHoldEachDirectionExactlyTenTimes) {
  const std::vector<int> order = MakeTrialOrder(10, 1);
  ASSERT_EQ(order.size(), 40u);
  EXPECT_EQ(Counts(order), (std::array<int, 4>{10, 10, 10, 10}));
}

TEST(TrialOrder, EveryPerDirectionCountIsBalanced) {
  for (int per : {1, 3, 7, 25, 100}) {
    for (uint64_t seed : {0u, 1u, 2u, 99u}) {
      const std::vector<int> order = MakeTrialOrder(per, seed);
      ASSERT_EQ(order.size(), static_cast<size_t>(4 * per));
      EXPECT_EQ(Counts(order), (std::array<int, 4>{per, per, per, per}))
          << "per_direction " << per << ", seed " << seed;
    }
  }
}

TEST(TrialOrder, SameSeedGivesSameOrder) {
  EXPECT_EQ(MakeTrialOrder(10, 1), MakeTrialOrder(10, 1));
  EXPECT_EQ(MakeTrialOrder(10, 12345), MakeTrialOrder(10, 12345));
}

// Pinned (and checked against an independent Python mt19937_64): a change of the shuffle, the
// generator or the bounded draw would silently change every study.
TEST(TrialOrder, FirstTwelveTrialsOfSeedOneArePinned) {
  const std::vector<int> order = MakeTrialOrder(10, 1);
  const std::vector<int> first(order.begin(), order.begin() + 12);
  EXPECT_EQ(first, (std::vector<int>{2, 3, 1, 1, 2, 2, 1, 3, 0, 1, 1, 0}));
}

TEST(TrialOrder, DifferentSeedsGiveDifferentOrders) {
  std::set<std::vector<int>> orders;
  for (uint64_t seed = 0; seed < 50; ++seed) orders.insert(MakeTrialOrder(10, seed));
  EXPECT_EQ(orders.size(), 50u);
}

TEST(TrialOrder, EachDurationBlockHasItsOwnOrder) {
  const StudyOptions o;
  EXPECT_NE(BlockSeed(o.seed, 0), BlockSeed(o.seed, 1));
  EXPECT_NE(BlockSeed(o.seed, 0), o.seed);
  EXPECT_NE(BlockOrder(o, 0), BlockOrder(o, 1));
  EXPECT_NE(BlockOrder(o, 1), BlockOrder(o, 2));
}

TEST(BestDuration, LowestErrorRateWins) {
  EXPECT_EQ(BestDuration({Rate(60, 0, 40), Rate(90, 1, 40)}), 60);
  // Rates, not counts: 1 of 20 beats 1 of 10.
  EXPECT_EQ(BestDuration({Rate(90, 1, 10), Rate(120, 1, 20)}), 120);
}

TEST(BestDuration, TiesGoToNinetyThenToTheShorter) {
  EXPECT_EQ(BestDuration({Rate(60, 2, 40), Rate(90, 2, 40), Rate(120, 2, 40)}), 90);
  EXPECT_EQ(BestDuration({Rate(120, 2, 40), Rate(60, 2, 40)}),
            60);  // both 30 ms from 90: the shorter
  EXPECT_EQ(BestDuration({Rate(30, 0, 40), Rate(120, 0, 40)}),
            120);  // closer to 90
  EXPECT_EQ(BestDuration({}), 0);
}

TEST(Study, AllAnswersRightGiveNoErrorsAndADiagonalMatrix) {
  const StudyOptions o = NoTraining();
  std::string script;
  for (int b = 0; b < kBlocks; ++b) script += Words(BlockOrder(o, b));
  Rig rig;
  ASSERT_TRUE(rig.Run(o, script).ok());
  ASSERT_EQ(rig.result.durations.size(), 3u);
  for (const DurationResult& d : rig.result.durations) {
    EXPECT_EQ(d.trials, kPerBlock);
    EXPECT_EQ(d.errors, 0);
    EXPECT_EQ(d.error_rate, 0.0);
    EXPECT_EQ(d.confusion, (Matrix{{{10, 0, 0, 0}, {0, 10, 0, 0}, {0, 0, 10, 0}, {0, 0, 0, 10}}}));
  }
  EXPECT_EQ(rig.result.best_duration_ms, 90);  // a three-way tie
}

// The paper's figures: 27.5 % at 60 ms, 5 % at 90 ms, 10 % at 120 ms.
TEST(Study, ChosenMistakesGiveExactlyTheExpectedMatrices) {
  const StudyOptions o = NoTraining();
  const std::string script =
      Words(AnswersWith(BlockOrder(o, 0), {{kUp, kRight, 5}, {kDown, kLeft, 3}, {kLeft, kUp, 3}})) +
      Words(AnswersWith(BlockOrder(o, 1), {{kRight, kDown, 2}})) +
      Words(AnswersWith(BlockOrder(o, 2), {{kLeft, kDown, 4}}));
  Rig rig;
  ASSERT_TRUE(rig.Run(o, script).ok());
  const std::vector<DurationResult>& d = rig.result.durations;
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d[0].duration_ms, 60);
  EXPECT_EQ(d[0].confusion, (Matrix{{{5, 5, 0, 0}, {0, 10, 0, 0}, {0, 0, 7, 3}, {3, 0, 0, 7}}}));
  EXPECT_EQ(d[0].errors, 11);
  EXPECT_DOUBLE_EQ(d[0].error_rate, 0.275);
  EXPECT_EQ(d[1].duration_ms, 90);
  EXPECT_EQ(d[1].confusion, (Matrix{{{10, 0, 0, 0}, {0, 8, 2, 0}, {0, 0, 10, 0}, {0, 0, 0, 10}}}));
  EXPECT_EQ(d[1].errors, 2);
  EXPECT_DOUBLE_EQ(d[1].error_rate, 0.05);
  EXPECT_EQ(d[2].duration_ms, 120);
  EXPECT_EQ(d[2].confusion, (Matrix{{{10, 0, 0, 0}, {0, 10, 0, 0}, {0, 0, 10, 0}, {0, 0, 4, 6}}}));
  EXPECT_EQ(d[2].errors, 4);
  EXPECT_DOUBLE_EQ(d[2].error_rate, 0.10);
  EXPECT_EQ(rig.result.best_duration_ms, 90);
  EXPECT_EQ(d[0].order, BlockOrder(o, 0));
  EXPECT_EQ(d[0].answers.size(), 40u);
}

TEST(Study, EverySignalIsOnePulseOfExactlyTheDuration) {
  StudyOptions o;  // with training
  std::string script;
  for (int b = 0; b < kBlocks; ++b) script += Words(BlockOrder(o, b));
  Rig rig;
  ASSERT_TRUE(rig.Run(o, script).ok());

  // Training: up, right, down, left at the longest duration; then each block's order.
  std::vector<int> lines = {kUp, kRight, kDown, kLeft};
  std::vector<int64_t> durations_us(4, 120'000);
  for (int b = 0; b < kBlocks; ++b) {
    for (int line : BlockOrder(o, b)) {
      lines.push_back(line);
      durations_us.push_back(int64_t{o.durations_ms[static_cast<size_t>(b)]} * 1000);
    }
  }
  const std::span<const Edge> edges = rig.tactors.edges();
  ASSERT_EQ(edges.size(), 2 * lines.size());
  int64_t last_off = 0;
  for (size_t i = 0; i < lines.size(); ++i) {
    const Edge& on = edges[2 * i];
    const Edge& off = edges[2 * i + 1];
    SCOPED_TRACE("pulse " + std::to_string(i));
    EXPECT_EQ(on.line, lines[i]);
    EXPECT_TRUE(on.on);
    EXPECT_EQ(off.line, lines[i]);
    EXPECT_FALSE(off.on);
    EXPECT_EQ(off.t_us - on.t_us, durations_us[i]);
    EXPECT_EQ(on.t_us - last_off, int64_t{o.gap_ms} * 1000);  // answers take no fake time
    last_off = off.t_us;
  }
  EXPECT_EQ(rig.tactors.lines_on(), 0);
  EXPECT_EQ(rig.tactors.dropped(), 0u);
}

TEST(Study, InputEndingEarlyLeavesLinesOffAndCountsTheMissingAnswers) {
  const StudyOptions o = NoTraining();
  const std::vector<int> order = BlockOrder(o, 0);
  Rig rig;
  const Status s = rig.Run(o, Words({order.begin(), order.begin() + 13}));
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("after 13 of 120 answers (107 missing)"), std::string::npos)
      << s.message();
  EXPECT_NE(s.message().find("input ended"), std::string::npos) << s.message();
  EXPECT_EQ(rig.tactors.lines_on(), 0);
  EXPECT_FALSE(rig.tactors.edges().back().on);
  ASSERT_EQ(rig.result.durations.size(), 1u);
  EXPECT_EQ(rig.result.durations[0].trials, 13);
  EXPECT_EQ(rig.result.best_duration_ms, 0);
}

TEST(Study, QuitAndUnknownWordsStopWithTheReason) {
  Rig quit;
  const Status q = quit.Run(NoTraining(), "u r q d");
  ASSERT_FALSE(q.ok());
  EXPECT_NE(q.message().find("after 2 of 120 answers (118 missing): quit"), std::string::npos)
      << q.message();
  EXPECT_EQ(quit.tactors.lines_on(), 0);

  Rig typo;
  const Status t = typo.Run(NoTraining(), "up upp");
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.message().find("unknown answer 'upp' (word 2"), std::string::npos) << t.message();
}

// A clock that fails while a line is on: the study's guard must still drive every line off.
class ThrowingClock final : public StudyClock {
 public:
  int64_t NowUs() override { return now_us_; }
  void SleepUntilUs(int64_t t_us) override {
    if (++sleeps_ == 2) throw std::runtime_error("clock failed");  // mid-pulse
    now_us_ = std::max(now_us_, t_us);
  }

 private:
  int64_t now_us_ = 0;
  int sleeps_ = 0;
};

TEST(Study, AnExceptionMidPulseStillTurnsTheLineOff) {
  std::vector<Edge> storage(64);
  drivers::RecordingTactors tactors(storage);
  ThrowingClock clock;
  std::istringstream in("up");
  ScriptedAnswers answers(in);
  StudyResult result;
  EXPECT_THROW((void)RunStudy(StudyOptions{}, tactors, answers, clock, nullptr, result),
               std::runtime_error);
  ASSERT_EQ(tactors.edges().size(), 2u);
  EXPECT_TRUE(tactors.edges()[0].on);  // the line was on when the clock failed
  EXPECT_EQ(tactors.lines_on(), 0);
}

TEST(Study, OptionsOutsideTheRuntimesRulesAreRejected) {
  StudyOptions too_long;
  too_long.durations_ms = {90, 300};
  EXPECT_NE(CheckOptions(too_long).message().find("300 ms: guidance.pulse_ms"), std::string::npos)
      << CheckOptions(too_long).message();
  StudyOptions over_cap;
  over_cap.durations_ms = {200};
  over_cap.max_on_ms = 150;
  EXPECT_NE(CheckOptions(over_cap).message().find("max_on_ms"), std::string::npos)
      << CheckOptions(over_cap).message();
  StudyOptions none;
  none.durations_ms = {};
  EXPECT_FALSE(CheckOptions(none).ok());
  StudyOptions zero;
  zero.per_direction = 0;
  EXPECT_FALSE(CheckOptions(zero).ok());

  Rig rig;
  EXPECT_FALSE(rig.Run(too_long, "up").ok());
  EXPECT_TRUE(rig.tactors.edges().empty());  // nothing was sent
}

class StudyFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    const StudyOptions o = NoTraining();
    const std::string script =
        Words(
            AnswersWith(BlockOrder(o, 0), {{kUp, kRight, 5}, {kDown, kLeft, 3}, {kLeft, kUp, 3}})) +
        Words(AnswersWith(BlockOrder(o, 1), {{kRight, kDown, 2}})) +
        Words(AnswersWith(BlockOrder(o, 2), {{kLeft, kDown, 4}}));
    ASSERT_TRUE(rig_.Run(o, script).ok());
  }
  void TearDown() override { std::filesystem::remove(path_); }
  Rig rig_;
  std::filesystem::path path_;
};

TEST_F(StudyFiles, ProfileLoadsBackAsARuntimeConfig) {
  path_ = TempPath("profile.toml");
  ASSERT_TRUE(WriteProfile(path_.string(), rig_.result).ok());
  firmware::Config config;
  EXPECT_TRUE(firmware::LoadConfigFile(config, path_.string()).ok());
  EXPECT_EQ(config.guidance.pulse_ms, 90);
  const std::string text = ReadAll(path_);
  EXPECT_NE(text.find("# fingersight study: guidance.pulse_ms, seed 1 "), std::string::npos)
      << text;
  EXPECT_NE(text.find("60 ms: 11 of 40 wrong (27.5 %)"), std::string::npos) << text;
  EXPECT_NE(text.find("[guidance]\npulse_ms = 90\n"), std::string::npos) << text;
}

TEST_F(StudyFiles, TheStudyKeepsTheAimOffsetACalibrationWrote) {
  // Calibrate first, study second (or twice): the aim offset and other keys survive, the
  // study's own comment lines are replaced, not repeated.
  path_ = TempPath("both.toml");
  {
    std::ofstream f(path_);
    f << "# fingersight calibrate: guidance.aim_dx, aim_dy\n[guidance]\naim_dx = 12\naim_dy = -7\n"
         "[tool]\nhand = \"left\"\n";
  }
  ASSERT_TRUE(WriteProfile(path_.string(), rig_.result).ok());
  ASSERT_TRUE(WriteProfile(path_.string(), rig_.result).ok());
  firmware::Config config;
  EXPECT_TRUE(firmware::LoadConfigFile(config, path_.string()).ok());
  EXPECT_EQ(config.guidance.pulse_ms, 90);
  EXPECT_EQ(config.guidance.aim_dx, 12);
  EXPECT_EQ(config.guidance.aim_dy, -7);
  EXPECT_EQ(config.vision.tool.hand, Hand::kLeft);
  const std::string text = ReadAll(path_);
  EXPECT_NE(text.find("# fingersight calibrate:"), std::string::npos) << text;
  EXPECT_EQ(text.find("guidance.pulse_ms, seed 1"), text.rfind("guidance.pulse_ms, seed 1"))
      << "the study's lines appear once\n"
      << text;
}

TEST_F(StudyFiles, NoProfileFromAnUnfinishedStudy) {
  path_ = TempPath("unfinished.toml");
  StudyResult unfinished = rig_.result;
  unfinished.best_duration_ms = 0;
  EXPECT_FALSE(WriteProfile(path_.string(), unfinished).ok());
  EXPECT_FALSE(std::filesystem::exists(path_));
}

TEST_F(StudyFiles, ResultsHoldMatricesOrderAndAnswers) {
  path_ = TempPath("results.json");
  ASSERT_TRUE(WriteResults(path_.string(), rig_.result).ok());
  const nlohmann::json j = nlohmann::json::parse(ReadAll(path_));
  EXPECT_EQ(j["seed"], 1);
  EXPECT_EQ(j["best_duration_ms"], 90);
  ASSERT_EQ(j["durations"].size(), 3u);
  const nlohmann::json& d90 = j["durations"][1];
  EXPECT_EQ(d90["duration_ms"], 90);
  EXPECT_EQ(d90["errors"], 2);
  EXPECT_DOUBLE_EQ(d90["error_rate"].get<double>(), 0.05);
  EXPECT_EQ(d90["confusion"].get<Matrix>(), rig_.result.durations[1].confusion);
  EXPECT_EQ(d90["seed"].get<uint64_t>(), BlockSeed(1, 1));
  std::vector<std::string> names;
  for (int line : BlockOrder(NoTraining(), 1)) names.emplace_back(TactorName(line));
  EXPECT_EQ(d90["order"].get<std::vector<std::string>>(), names);
  EXPECT_EQ(d90["answers"].size(), 40u);
}

TEST_F(StudyFiles, UnwritablePathNamesTheFile) {
  const Status s = WriteResults("/nonexistent-dir/results.json", rig_.result);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("/nonexistent-dir/results.json"), std::string::npos);
}

TEST_F(StudyFiles, ConfusionPrintShowsEveryRowAndTheBest) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  PrintConfusion(f, rig_.result);
  std::rewind(f);
  std::string text;
  for (int c; (c = std::fgetc(f)) != EOF;) text += static_cast<char>(c);
  std::fclose(f);
  EXPECT_NE(text.find("60 ms: 11 of 40 wrong, error rate 27.5 %"), std::string::npos) << text;
  EXPECT_NE(text.find("  up                    5      5      0      0\n"), std::string::npos)
      << text;
  EXPECT_NE(text.find("  left                  0      0      4      6\n"), std::string::npos)
      << text;
  EXPECT_NE(text.find("best: 90 ms"), std::string::npos) << text;
}

// ---- The state study (--states) ----

using StateMatrix = std::array<std::array<int, kStatePatternCount>, kStatePatternCount>;
constexpr int kReady = 0, kCameraLost = 1, kCameraBack = 2, kFault = 9;  // kStateCues indexes

StateStudyOptions StateOptions(bool training) {
  StateStudyOptions o;
  o.training = training;
  o.state = firmware::Resolved({}, /*guidance_pulse_ms=*/90, /*max_on_ms=*/250);  // 200 ms
  return o;
}

std::string StateWord(int index) {
  return firmware::CueName(firmware::kStateCues[static_cast<size_t>(index)]);
}

std::string StateWords(const std::vector<int>& answers) {
  std::string s;
  for (int a : answers) s += StateWord(a) + "\n";
  return s;
}

std::vector<int> StateOrder(const StateStudyOptions& o) {
  return MakeTrialOrder(o.per_pattern, kStatePatternCount, BlockSeed(o.seed, 0));
}

struct StateRig {
  std::vector<Edge> storage = std::vector<Edge>(4096);
  drivers::RecordingTactors tactors{storage};
  FakeStudyClock clock;
  StateStudyResult result;
  std::string prompts;

  Status Run(const StateStudyOptions& options, const std::string& script) {
    std::istringstream in(script);
    ScriptedAnswers answers(in);
    std::FILE* f = std::tmpfile();
    const Status s = RunStateStudy(options, tactors, answers, clock, f, result);
    std::rewind(f);
    for (int c; (c = std::fgetc(f)) != EOF;) prompts += static_cast<char>(c);
    std::fclose(f);
    return s;
  }
};

TEST(StateOrder, TheFourDirectionOrderIsTheDirectionStudysOwn) {
  EXPECT_EQ(MakeTrialOrder(10, 4, 1), MakeTrialOrder(10, 1));
  EXPECT_EQ(MakeTrialOrder(3, 4, 77), MakeTrialOrder(3, 77));
}

// Pinned (and checked against an independent Python mt19937_64 + SplitMix64): a change of the
// shuffle or the seed derivation would silently change every study.
TEST(StateOrder, FirstTrialsOfSeedOneArePinnedAndBalanced) {
  const std::vector<int> order = StateOrder(StateOptions(false));
  ASSERT_EQ(order.size(), 30u);
  const std::vector<int> first(order.begin(), order.begin() + 10);
  EXPECT_EQ(first, (std::vector<int>{6, 3, 6, 5, 2, 0, 4, 1, 6, 3}));
  std::array<int, kStatePatternCount> counts{};
  for (int i : order) ++counts[static_cast<size_t>(i)];
  for (int n : counts) EXPECT_EQ(n, 3);

  // What the study really sends, not just the helper.
  StateRig rig;
  ASSERT_TRUE(rig.Run(StateOptions(false), StateWords(order)).ok());
  ASSERT_EQ(rig.result.order.size(), 30u);
  EXPECT_EQ(std::vector<int>(rig.result.order.begin(), rig.result.order.begin() + 10),
            (std::vector<int>{6, 3, 6, 5, 2, 0, 4, 1, 6, 3}));
  const std::span<const Edge> edges = rig.tactors.edges();
  ASSERT_GE(edges.size(), 2u);
  EXPECT_EQ(edges[0].line, kLeft);  // resumed (left, up) is played first
}

TEST(StateAnswers, NamesAndTableNumbersNameThePatterns) {
  EXPECT_EQ(ParseStateAnswer("ready"), kReady);
  EXPECT_EQ(ParseStateAnswer("Camera_Lost"), kCameraLost);
  EXPECT_EQ(ParseStateAnswer("1"), kReady);
  EXPECT_EQ(ParseStateAnswer("10"), kFault);
  EXPECT_EQ(ParseStateAnswer("0"), std::nullopt);
  EXPECT_EQ(ParseStateAnswer("11"), std::nullopt);
  EXPECT_EQ(ParseStateAnswer("up"), std::nullopt);
}

TEST(StateStudy, PerfectRunHasNoErrorsAndEachPatternPlaysStatePatternsSteps) {
  const StateStudyOptions o = StateOptions(true);
  StateRig rig;
  ASSERT_TRUE(rig.Run(o, StateWords(StateOrder(o))).ok());
  EXPECT_TRUE(rig.result.complete);
  EXPECT_EQ(rig.result.trials, 30);
  EXPECT_EQ(rig.result.errors, 0);
  EXPECT_EQ(rig.result.error_rate, 0.0);
  StateMatrix diagonal{};
  for (int i = 0; i < kStatePatternCount; ++i)
    diagonal[static_cast<size_t>(i)][static_cast<size_t>(i)] = 3;
  EXPECT_EQ(rig.result.confusion, diagonal);

  // Training (every pattern once, in table order), then the order: the edges are exactly
  // StatePattern's steps, each pattern after gap_ms of quiet once the previous one ended.
  std::vector<int> played(kStatePatternCount);
  for (int i = 0; i < kStatePatternCount; ++i) played[static_cast<size_t>(i)] = i;
  for (int i : StateOrder(o)) played.push_back(i);
  const std::span<const Edge> edges = rig.tactors.edges();
  size_t e = 0;
  int64_t pattern_end = 0;
  for (size_t p = 0; p < played.size(); ++p) {
    const firmware::Pattern pattern =
        firmware::StatePattern(firmware::kStateCues[static_cast<size_t>(played[p])], o.state);
    int64_t step_start = pattern_end + int64_t{o.gap_ms} * 1000;
    for (int k = 0; k < pattern.count; ++k, e += 2) {
      SCOPED_TRACE("pattern " + std::to_string(p) + " (" + StateWord(played[p]) + "), step " +
                   std::to_string(k));
      ASSERT_LT(e + 1, edges.size());
      const firmware::Step& step = pattern.steps[static_cast<size_t>(k)];
      EXPECT_EQ(edges[e].line, step.line);
      EXPECT_TRUE(edges[e].on);
      EXPECT_EQ(edges[e].t_us, step_start);
      EXPECT_EQ(edges[e + 1].line, step.line);
      EXPECT_FALSE(edges[e + 1].on);
      EXPECT_EQ(edges[e + 1].t_us - edges[e].t_us, int64_t{step.on_us});
      step_start = edges[e + 1].t_us + step.gap_us;
    }
    pattern_end = step_start;
  }
  EXPECT_EQ(e, edges.size());
  EXPECT_EQ(rig.tactors.lines_on(), 0);
  EXPECT_NE(rig.prompts.find("training: ready\n"), std::string::npos) << rig.prompts;
  EXPECT_NE(rig.prompts.find("  2 camera_lost (down, down, down)\n"), std::string::npos)
      << rig.prompts;
}

// The edge log's pattern column: each pattern played is logged as it starts, named by its cue,
// also when the study is stopped early.
TEST(StateStudy, EachPatternPlayedIsLoggedAtItsStartWithItsName) {
  StateStudyOptions o = StateOptions(true);
  std::vector<firmware::PatternStart> starts(64);
  o.starts = starts;
  StateRig rig;
  ASSERT_TRUE(rig.Run(o, StateWords(StateOrder(o))).ok());
  std::vector<int> played(kStatePatternCount);
  for (int i = 0; i < kStatePatternCount; ++i) played[static_cast<size_t>(i)] = i;
  for (int i : StateOrder(o)) played.push_back(i);
  ASSERT_EQ(rig.result.starts_logged, played.size());
  const std::span<const Edge> edges = rig.tactors.edges();
  size_t e = 0;
  for (size_t p = 0; p < played.size(); ++p) {
    const firmware::Cue cue = firmware::kStateCues[static_cast<size_t>(played[p])];
    EXPECT_EQ(starts[p].cue, static_cast<uint8_t>(cue)) << p;
    ASSERT_LT(e, edges.size());
    EXPECT_EQ(starts[p].t_us, edges[e].t_us) << p;  // every state pattern starts with a pulse
    e += 2 * static_cast<size_t>(firmware::StatePattern(cue, o.state).count);
  }
  // Stopped after the training and two answers: what played is still logged.
  StateRig early;
  std::vector<firmware::PatternStart> some(64);
  o.starts = some;
  const std::vector<int> order = StateOrder(o);
  EXPECT_FALSE(early.Run(o, StateWords({order[0], order[1]})).ok());
  EXPECT_EQ(early.result.starts_logged, static_cast<size_t>(kStatePatternCount + 3));
}

TEST(StateStudy, KnownWrongAnswersGiveTheExpectedConfusionCells) {
  const StateStudyOptions o = StateOptions(false);
  const std::vector<int> order = StateOrder(o);
  // Every camera_lost answered camera_back; the first ready answered "10" (fault, by number);
  // every fault answered by its number, rightly.
  std::string script;
  bool first_ready = true;
  for (int truth : order) {
    if (truth == kCameraLost) {
      script += "camera_back\n";
    } else if (truth == kReady && first_ready) {
      script += "10\n";
      first_ready = false;
    } else if (truth == kFault) {
      script += "10\n";
    } else {
      script += StateWord(truth) + "\n";
    }
  }
  StateRig rig;
  ASSERT_TRUE(rig.Run(o, script).ok());
  const StateMatrix& m = rig.result.confusion;
  EXPECT_EQ(m[kCameraLost][kCameraBack], 3);
  EXPECT_EQ(m[kCameraLost][kCameraLost], 0);
  EXPECT_EQ(m[kReady][kFault], 1);
  EXPECT_EQ(m[kReady][kReady], 2);
  EXPECT_EQ(m[kFault][kFault], 3);
  EXPECT_EQ(m[kCameraBack][kCameraBack], 3);
  EXPECT_EQ(rig.result.errors, 4);
  EXPECT_DOUBLE_EQ(rig.result.error_rate, 4.0 / 30);
  EXPECT_EQ(rig.result.order, order);
  EXPECT_EQ(rig.result.answers.size(), 30u);

  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  PrintStateConfusion(f, rig.result);
  std::rewind(f);
  std::string text;
  for (int c; (c = std::fgetc(f)) != EOF;) text += static_cast<char>(c);
  std::fclose(f);
  EXPECT_NE(text.find("state patterns: 4 of 30 wrong, error rate 13.3 %"), std::string::npos)
      << text;
  EXPECT_NE(text.find("   2 camera_lost      0   0   3   0"), std::string::npos) << text;
}

TEST(StateStudy, AnUnknownAnswerIsAskedAgainAndNotCounted) {
  const StateStudyOptions o = StateOptions(false);
  const std::vector<int> order = StateOrder(o);
  const std::string script = "redy\n" + StateWords(order);  // a typo before the first answer
  StateRig rig;
  ASSERT_TRUE(rig.Run(o, script).ok());
  EXPECT_EQ(rig.result.trials, 30);
  EXPECT_EQ(rig.result.errors, 0);
  EXPECT_EQ(rig.result.answers, order);
  EXPECT_EQ(rig.result.unknown_answers, (std::vector<std::string>{"redy"}));
  const size_t asked = rig.prompts.find("unknown answer 'redy': give one of\n");
  ASSERT_NE(asked, std::string::npos) << rig.prompts;
  EXPECT_NE(rig.prompts.find("  10 fault (up, down, down)\n", asked), std::string::npos)
      << "the list is shown again\n"
      << rig.prompts;
  // The pattern is not played again for the second try: one play per trial.
  size_t steps = 0;
  for (int i : order)
    steps += firmware::StateLines(firmware::kStateCues[static_cast<size_t>(i)]).size();
  EXPECT_EQ(rig.tactors.edges().size(), 2 * steps);
}

TEST(StateStudy, QuitAndEndOfInputStopWithLinesOff) {
  const StateStudyOptions o = StateOptions(false);
  const std::vector<int> order = StateOrder(o);
  StateRig rig;
  const Status q = rig.Run(o, StateWords({order.begin(), order.begin() + 2}) + "q\n");
  ASSERT_FALSE(q.ok());
  EXPECT_NE(q.message().find("after 2 of 30 answers (28 missing): quit"), std::string::npos)
      << q.message();
  EXPECT_EQ(rig.tactors.lines_on(), 0);
  EXPECT_FALSE(rig.result.complete);

  StateRig ended;
  const Status s = ended.Run(o, StateWords({order.begin(), order.begin() + 5}));
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("after 5 of 30 answers (25 missing): input ended"), std::string::npos)
      << s.message();
  EXPECT_EQ(ended.tactors.lines_on(), 0);
}

TEST(StateStudy, StateParametersOutsideTheRulesAreRejectedBeforeAnyEdge) {
  StateStudyOptions o = StateOptions(true);
  o.state.pulse_ms = 300;  // over max_on_ms 250
  StateRig rig;
  const Status s = rig.Run(o, "ready");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("state.pulse_ms 300"), std::string::npos) << s.message();
  EXPECT_TRUE(rig.tactors.edges().empty());
}

TEST(StateStudy, ResultsHoldTheMatrixOrderAndEveryAnswer) {
  const StateStudyOptions o = StateOptions(false);
  StateRig rig;
  ASSERT_TRUE(rig.Run(o, "nope\n" + StateWords(StateOrder(o))).ok());
  const std::filesystem::path path = TempPath("state_results.json");
  ASSERT_TRUE(WriteStateResults(path.string(), rig.result).ok());
  const nlohmann::json j = nlohmann::json::parse(ReadAll(path));
  std::filesystem::remove(path);
  EXPECT_EQ(j["seed"], 1);
  EXPECT_EQ(j["order_seed"].get<uint64_t>(), BlockSeed(1, 0));
  EXPECT_EQ(j["state_pulse_ms"], 200);
  EXPECT_EQ(j["patterns"].size(), 10u);
  EXPECT_EQ(j["patterns"][1], "camera_lost");
  EXPECT_EQ(j["errors"], 0);
  EXPECT_EQ(j["confusion"].get<StateMatrix>(), rig.result.confusion);
  std::vector<std::string> names;
  for (int i : StateOrder(o)) names.push_back(StateWord(i));
  EXPECT_EQ(j["order"].get<std::vector<std::string>>(), names);
  EXPECT_EQ(j["answers"].get<std::vector<std::string>>(), names);
  EXPECT_EQ(j["unknown_answers"].get<std::vector<std::string>>(),
            (std::vector<std::string>{"nope"}));
}

TEST(ScriptedAnswers, LongAndShortWordsInAnyCase) {
  std::istringstream in("Up r\n DOWN\tl left  \n");
  ScriptedAnswers a(in);
  std::vector<int> got;
  while (std::optional<int> d = a.Next()) got.push_back(*d);
  EXPECT_EQ(got, (std::vector<int>{kUp, kRight, kDown, kLeft, kLeft}));
  EXPECT_EQ(a.StopReason(), "input ended");
}

// A pseudo-terminal stands in for the wearer's keyboard: write keys to the master side.
class Terminal : public ::testing::Test {
 protected:
  void SetUp() override {
    master_ = posix_openpt(O_RDWR | O_NOCTTY);
    if (master_ < 0 || grantpt(master_) != 0 || unlockpt(master_) != 0) {
      GTEST_SKIP() << "no pseudo-terminals here (/dev/ptmx)";
    }
    slave_ = open(ptsname(master_), O_RDWR | O_NOCTTY);
    ASSERT_GE(slave_, 0);
    ASSERT_EQ(tcgetattr(slave_, &before_), 0);
  }
  void TearDown() override {
    if (slave_ >= 0) close(slave_);
    if (master_ >= 0) close(master_);
  }
  // Writes keys and waits (up to 2 s) until the terminal side can read all of them: the pty
  // hands bytes over asynchronously, and DiscardTypedAhead() only sees what has arrived.
  void Type(const std::string& keys) {
    ASSERT_EQ(write(master_, keys.data(), keys.size()), static_cast<ssize_t>(keys.size()));
    for (int tries = 0; tries < 200; ++tries) {
      int pending = 0;
      ASSERT_EQ(ioctl(slave_, FIONREAD, &pending), 0);
      if (pending >= static_cast<int>(keys.size())) return;
      pollfd none{-1, 0, 0};
      poll(&none, 1, 10);
    }
    FAIL() << "the typed keys never reached the terminal";
  }
  void ExpectRestored() {
    termios now{};
    ASSERT_EQ(tcgetattr(slave_, &now), 0);
    EXPECT_EQ(now.c_lflag, before_.c_lflag);
    EXPECT_EQ(now.c_iflag, before_.c_iflag);
  }
  int master_ = -1;
  int slave_ = -1;
  termios before_{};
};

TEST_F(Terminal, RawWhileOpenAndRestoredAfter) {
  ASSERT_NE(before_.c_lflag & ICANON, 0u);
  {
    std::unique_ptr<TerminalAnswers> t;
    auto t_made = TerminalAnswers::Open(slave_);
    ASSERT_TRUE(t_made.ok()) << t_made.status().message();
    t = std::move(t_made).value();
    termios raw{};
    ASSERT_EQ(tcgetattr(slave_, &raw), 0);
    EXPECT_EQ(raw.c_lflag & (ICANON | ECHO | ISIG), 0u);
  }
  ExpectRestored();
}

TEST_F(Terminal, RestoredWhenAnExceptionUnwinds) {
  try {
    std::unique_ptr<TerminalAnswers> t;
    auto t_made = TerminalAnswers::Open(slave_);
    ASSERT_TRUE(t_made.ok()) << t_made.status().message();
    t = std::move(t_made).value();
    throw std::runtime_error("boom");
  } catch (const std::runtime_error&) {
  }
  ExpectRestored();
}

TEST_F(Terminal, ArrowKeysAreDirectionsOtherKeysIgnoredAndQQuits) {
  std::unique_ptr<TerminalAnswers> t;
  auto t_made = TerminalAnswers::Open(slave_);
  ASSERT_TRUE(t_made.ok()) << t_made.status().message();
  t = std::move(t_made).value();
  Type("\x1b[A\x1b[Cx\x1b[B\x1bOD\x1b\x1b[A q");
  EXPECT_EQ(t->Next(), kUp);
  EXPECT_EQ(t->Next(), kRight);
  EXPECT_EQ(t->Next(), kDown);
  EXPECT_EQ(t->Next(), kLeft);  // application cursor mode
  EXPECT_EQ(t->Next(), kUp);    // a lone Escape before it is ignored
  EXPECT_EQ(t->Next(), std::nullopt);
  EXPECT_EQ(t->StopReason(), "quit");
}

TEST_F(Terminal, KeysTypedBeforeTheSignalEndedDoNotCount) {
  std::unique_ptr<TerminalAnswers> t;
  auto t_made = TerminalAnswers::Open(slave_);
  ASSERT_TRUE(t_made.ok()) << t_made.status().message();
  t = std::move(t_made).value();
  Type("\x1b[A\x1b[A");
  t->DiscardTypedAhead();
  Type("\x1b[D");
  EXPECT_EQ(t->Next(), kLeft);
}

TEST_F(Terminal, SigtermEndsTheInputThenTheOldHandlerIsBack) {
  struct sigaction old {};
  ASSERT_EQ(sigaction(SIGTERM, nullptr, &old), 0);
  {
    std::unique_ptr<TerminalAnswers> t;
    auto t_made = TerminalAnswers::Open(slave_);
    ASSERT_TRUE(t_made.ok()) << t_made.status().message();
    t = std::move(t_made).value();
    ASSERT_EQ(std::raise(SIGTERM), 0);  // caught: the process lives on
    EXPECT_EQ(t->Next(), std::nullopt);
    EXPECT_EQ(t->StopReason(), "interrupted by SIGTERM");
  }
  struct sigaction now {};
  ASSERT_EQ(sigaction(SIGTERM, nullptr, &now), 0);
  EXPECT_EQ(now.sa_handler, old.sa_handler);
  ExpectRestored();
}

TEST_F(Terminal, LineModeKeepsEchoAndGivesTypedLinesThenQQuits) {
  std::unique_ptr<TerminalAnswers> t;
  auto t_made = TerminalAnswers::OpenLines(slave_);
  ASSERT_TRUE(t_made.ok()) << t_made.status().message();
  t = std::move(t_made).value();
  termios now{};
  ASSERT_EQ(tcgetattr(slave_, &now), 0);
  EXPECT_NE(now.c_lflag & ICANON, 0u);
  Type("  camera_lost \n\n3\nq\n");
  EXPECT_EQ(t->NextWord(), "camera_lost");
  EXPECT_EQ(t->NextWord(), "3");  // the empty line is skipped
  EXPECT_EQ(t->NextWord(), std::nullopt);
  EXPECT_EQ(t->StopReason(), "quit");
}

TEST(TerminalOpen, APipeIsNotATerminal) {
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  std::unique_ptr<TerminalAnswers> t;
  auto t_made = TerminalAnswers::Open(fds[0]);
  const Status s = t_made.status();
  if (t_made.ok()) t = std::move(t_made).value();
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("not a terminal"), std::string::npos) << s.message();
  EXPECT_EQ(t, nullptr);
  close(fds[0]);
  close(fds[1]);
}

}  // namespace
}  // namespace fs::study
