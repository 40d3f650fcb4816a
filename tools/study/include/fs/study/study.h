// `fingersight study`: the tactor identification study of seed 001 §2.1 (design §6). A training
// sequence with the answer shown, then for each pulse duration per_direction signals per
// direction in a seeded random order; the wearer answers each with an arrow key, no time limit.
// Per duration: a confusion matrix and the error rate. The wearer's profile keeps the duration
// with the lowest error rate, as guidance.pulse_ms, so it loads as a runtime config file.
//
// Pulses go through the runtime's own Scheduler on a StudyClock (absolute-deadline sleeps on
// the board, a fake clock in tests), so the wearer feels exactly what guidance would send.
// Everything runs on the caller's thread; nothing here is on the hot path.
#pragma once

#include <array>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "fs/base/status.h"
#include "fs/drivers/tactors.h"
#include "fs/firmware/config.h"
#include "fs/firmware/ring_state.h"
#include "fs/study/answers.h"

namespace fs::study {

struct StudyOptions {
  std::vector<int> durations_ms{60, 90, 120};  // one block each, in this order
  int per_direction = 10;                      // signals per direction in each block
  uint64_t seed = 1;
  int gap_ms = 1500;  // pause before each signal
  bool training = true;
  int max_on_ms = 250;      // the runtime's tactors.max_on_ms; every duration must fit under it
  std::string profile_out;  // wearer profile (TOML); empty: not written
  std::string results_out;  // results (JSON); empty: not written
  // Recorded in the results with the version (null: not recorded); must outlive the run.
  const firmware::Config* config = nullptr;
};

// Each direction 0..3 exactly per_direction times, shuffled by a Fisher-Yates of our own on
// std::mt19937_64 (std::shuffle and the std distributions differ between standard libraries), so
// a seed gives the same order on every machine.
std::vector<int> MakeTrialOrder(int per_direction, uint64_t seed);

// The seed of duration block `block` (0-based): a SplitMix64 mix of the study seed and the
// block, so every block has its own order and the first block is not simply the study seed.
uint64_t BlockSeed(uint64_t study_seed, int block);

struct DurationResult {
  int duration_ms = 0;
  uint64_t seed = 0;                              // BlockSeed(study seed, block)
  std::array<std::array<int, 4>, 4> confusion{};  // [truth][answer]
  int trials = 0;                                 // answered signals
  int errors = 0;
  double error_rate = 0;
  std::vector<int> order;    // the directions sent, in order
  std::vector<int> answers;  // the answer to each (as many as trials)
};

struct StudyResult {
  uint64_t seed = 0;
  int per_direction = 0;
  std::vector<DurationResult> durations;
  int best_duration_ms = 0;  // 0 until every block is complete
};

// The duration with the lowest error rate. Ties go to the duration closest to 90 ms (the
// paper's best, design §3), then to the shorter one (less vibration, same accuracy). 0 if empty.
int BestDuration(const std::vector<DurationResult>& durations);

// Checks the options against the runtime's own rules (guidance.pulse_ms range, max_on_ms).
// Returns an error naming the option and the fix.
Status CheckOptions(const StudyOptions& options);

// A clock the study sleeps on. Sleeps are absolute and return at once when t_us has passed.
class StudyClock {
 public:
  virtual ~StudyClock() = default;
  virtual int64_t NowUs() = 0;
  virtual void SleepUntilUs(int64_t t_us) = 0;
};

// CLOCK_MONOTONIC with absolute sleeps (fs::firmware::MonotonicUs / SleepUntilUs).
class RealStudyClock final : public StudyClock {
 public:
  int64_t NowUs() override;
  void SleepUntilUs(int64_t t_us) override;
};

// Tests: time moves only when the study sleeps, to exactly the deadline.
class FakeStudyClock final : public StudyClock {
 public:
  int64_t NowUs() override { return now_us_; }
  void SleepUntilUs(int64_t t_us) override {
    if (t_us > now_us_) now_us_ = t_us;
  }

 private:
  int64_t now_us_ = 0;
};

// Runs the study: training (when enabled: each direction once at the longest duration, its name
// printed first), then every duration block. Prompts go to prompt_out (nullptr: none). All
// tactors are off when it returns, whatever the path (done, input ended, quit, exception).
// Errors: bad options; answers ended early ("... after 13 of 120 answers (107 missing)"), with
// `out` holding the blocks so far (the last one partial) and best_duration_ms = 0.
Status RunStudy(const StudyOptions& options, drivers::TactorOutput& tactors, AnswerSource& answers,
                StudyClock& clock, std::FILE* prompt_out, StudyResult& out);

// Per duration: errors, error rate and the confusion matrix; then the best duration.
void PrintConfusion(std::FILE* out, const StudyResult& result);

// The wearer profile: a runtime config file with [guidance] pulse_ms = best, and comments
// saying where it came from (seed, per-duration error rates; no date, so a rerun is identical).
Status WriteProfile(const std::string& path, const StudyResult& result);

// The results as JSON: seed, best duration, per duration the confusion matrix, errors, error
// rate, the order sent and the answers given.
// `config`, when given, is recorded with the program's version (what the study ran with).
Status WriteResults(const std::string& path, const StudyResult& result,
                    const firmware::Config* config = nullptr);

// What `fingersight study` runs: arrow keys when stdin is a terminal, otherwise answers as words
// from stdin; the real clock; then the confusion matrices to `out` and the profile and results
// files the options name. Nothing is written when the study did not finish.
Status RunStudyCommand(const StudyOptions& options, drivers::TactorOutput& tactors, std::FILE* out);

// ---- The state study (`fingersight study --states`, issue 15) ----
//
// The same study over the ring's state patterns (ring_state.h: ready .. fault, kStateCues order):
// training plays each pattern once with its name printed first, then per_pattern trials of
// each in a seeded random order (MakeTrialOrder's shuffle on BlockSeed(seed, 0)); the wearer
// answers with the pattern's name or its 1-based number in the printed table, no time limit. An
// unknown answer is asked again and not counted. The patterns are StatePattern() with the
// wearer's resolved state.* parameters, played through the Scheduler exactly like the pulses of
// the direction study. No wearer profile comes out of it: it chooses no pulse duration.

inline constexpr int kStatePatternCount = static_cast<int>(firmware::kStateCues.size());

struct StateStudyOptions {
  int per_pattern = 3;  // trials per pattern
  uint64_t seed = 1;
  int gap_ms = 1500;  // pause before each pattern
  bool training = true;
  int max_on_ms = 250;  // the runtime's tactors.max_on_ms
  // The wearer's state.* as the runtime plays them: firmware::Resolved(config.state,
  // guidance.pulse_ms, tactors.max_on_ms), so pulse_ms > 0.
  firmware::StateParams state = firmware::Resolved({}, 90, 250);
  std::string results_out;  // results (JSON); empty: not written
  // Recorded in the results with the version (null: not recorded); must outlive the run.
  const firmware::Config* config = nullptr;
  // Each pattern as it starts, for the edge log's pattern column (empty: not logged).
  std::span<firmware::PatternStart> starts;
};

// Each of `items` values 0..items-1 exactly per_item times, by MakeTrialOrder's shuffle (for
// items = 4 it is MakeTrialOrder itself).
std::vector<int> MakeTrialOrder(int per_item, int items, uint64_t seed);

// The pattern a word names: its CueName ("camera_lost", any case) or its 1-based number in the
// table (kStateCues order). nullopt for anything else.
std::optional<int> ParseStateAnswer(const std::string& word);

struct StateStudyResult {
  uint64_t seed = 0;        // the study seed
  uint64_t order_seed = 0;  // BlockSeed(seed, 0), the seed of the order
  int per_pattern = 0;
  int pulse_ms = 0;  // the state parameters the patterns were played with
  int gap_ms = 0;
  // [sent][answered], both in kStateCues order.
  std::array<std::array<int, kStatePatternCount>, kStatePatternCount> confusion{};
  int trials = 0;  // answered patterns
  int errors = 0;
  double error_rate = 0;
  std::vector<int> order;                    // the patterns sent (kStateCues indexes), in order
  std::vector<int> answers;                  // the answer to each (as many as trials)
  std::vector<std::string> unknown_answers;  // words asked again, not counted
  bool complete = false;                     // every trial answered
  size_t starts_logged = 0;                  // entries of options.starts written
};

// Checks per_pattern, gap_ms and the state parameters (pulse within 1..max_on_ms).
Status CheckStateOptions(const StateStudyOptions& options);

// Runs the state study: the table of patterns, training (when enabled), then the trials. Prompts
// go to prompt_out (nullptr: none). All tactors are off when it returns, whatever the path.
// Errors: bad options; answers ended early ("... after 13 of 30 answers (17 missing)"), with
// `out` holding the trials so far and complete = false.
Status RunStateStudy(const StateStudyOptions& options, drivers::TactorOutput& tactors,
                     AnswerSource& answers, StudyClock& clock, std::FILE* prompt_out,
                     StateStudyResult& out);

// Errors, error rate and the confusion matrix over the patterns.
void PrintStateConfusion(std::FILE* out, const StateStudyResult& result);

// The results as JSON: seed, state parameters, the matrix, errors, error rate, the order sent,
// the answers given and the unknown answers asked again.
Status WriteStateResults(const std::string& path, const StateStudyResult& result,
                         const firmware::Config* config = nullptr);

// What `fingersight study --states` runs: typed lines (a name or a number, then Enter) when
// stdin is a terminal, otherwise words from stdin; the real clock; then the matrix to `out` and
// the results file. Nothing is written when the study did not finish.
// `starts_logged` (when given) is how many of options.starts were written, also on an error.
Status RunStateStudyCommand(const StateStudyOptions& options, drivers::TactorOutput& tactors,
                            std::FILE* out, size_t* starts_logged = nullptr);

}  // namespace fs::study
