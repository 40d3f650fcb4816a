// What the study leaves behind: the printed confusion matrices, the wearer profile (TOML that
// loads as a runtime config) and the results (JSON).
#include <nlohmann/json.hpp>
#include <string>

#include "fs/firmware/output_files.h"
#include "fs/firmware/policy.h"
#include "fs/firmware/summary.h"
#include "fs/firmware/wearer_profile.h"
#include "fs/study/study.h"

namespace fs::study {
namespace {

constexpr int kDirections = kTactorCount;

double Percent(const DurationResult& d) { return 100.0 * d.error_rate; }

std::vector<std::string> Names(const std::vector<int>& lines) {
  std::vector<std::string> names;
  names.reserve(lines.size());
  for (int line : lines) names.emplace_back(TactorName(line));
  return names;
}

// What wrote the results and with which settings, so a study can be told apart and repeated.
void RecordVersion(nlohmann::ordered_json& j, const firmware::Config* config) {
  j["version"] = firmware::Version();
  if (config != nullptr) j["config"] = firmware::EffectiveConfigJson(*config);
}

}  // namespace

void PrintConfusion(std::FILE* out, const StudyResult& result) {
  for (const DurationResult& d : result.durations) {
    std::fprintf(out, "%d ms: %d of %d wrong, error rate %.1f %%\n", d.duration_ms, d.errors,
                 d.trials, Percent(d));
    std::fprintf(out, "  sent \\ answered");
    for (int a = 0; a < kDirections; ++a) std::fprintf(out, " %6s", TactorName(a));
    std::fprintf(out, "\n");
    for (int t = 0; t < kDirections; ++t) {
      std::fprintf(out, "  %-16s", TactorName(t));
      for (int a = 0; a < kDirections; ++a) {
        std::fprintf(out, " %6d", d.confusion[static_cast<size_t>(t)][static_cast<size_t>(a)]);
      }
      std::fprintf(out, "\n");
    }
  }
  if (result.best_duration_ms > 0) {
    std::fprintf(
        out, "best: %d ms (lowest error rate; ties go to the closest to 90 ms, then the shorter)\n",
        result.best_duration_ms);
  } else {
    std::fprintf(out, "best: none (the study did not finish)\n");
  }
  std::fflush(out);
}

Status WriteProfile(const std::string& path, const StudyResult& result) {
  if (result.best_duration_ms <= 0) {
    return Status::FailedPrecondition("no wearer profile to write to " + path +
                                      ": the study did not finish (run it to the end)");
  }
  // Only guidance.pulse_ms is the study's: an aim offset from `fingersight calibrate` stays.
  constexpr std::string_view kMarker = "# fingersight study:";
  std::string text = std::string(kMarker) + " guidance.pulse_ms, seed " +
                     std::to_string(result.seed) + " (" + std::to_string(result.per_direction) +
                     " signals per direction); error rate per pulse duration:\n";
  char line[128];
  for (const DurationResult& d : result.durations) {
    std::snprintf(line, sizeof line, "%s   %d ms: %d of %d wrong (%.1f %%)\n",
                  std::string(kMarker).c_str(), d.duration_ms, d.errors, d.trials, Percent(d));
    text += line;
  }
  const std::pair<std::string_view, int64_t> values[] = {{"pulse_ms", result.best_duration_ms}};
  return firmware::UpdateWearerProfile(path, "guidance", values, kMarker, text);
}

Status WriteResults(const std::string& path, const StudyResult& result,
                    const firmware::Config* config) {
  nlohmann::ordered_json j;
  j["study"] = "tactor identification (seed 001 section 2.1)";
  RecordVersion(j, config);
  j["seed"] = result.seed;
  j["per_direction"] = result.per_direction;
  j["best_duration_ms"] = result.best_duration_ms;
  j["directions"] = Names({0, 1, 2, 3});
  j["confusion_layout"] = "confusion[sent][answered], both in directions order";
  nlohmann::ordered_json durations = nlohmann::ordered_json::array();
  for (const DurationResult& d : result.durations) {
    nlohmann::ordered_json e;
    e["duration_ms"] = d.duration_ms;
    e["seed"] = d.seed;
    e["trials"] = d.trials;
    e["errors"] = d.errors;
    e["error_rate"] = d.error_rate;
    // Row by row: converting the nested std::array in one go trips GCC 12's
    // -Wnull-dereference inside nlohmann's headers.
    nlohmann::ordered_json confusion = nlohmann::ordered_json::array();
    for (const std::array<int, kDirections>& row : d.confusion) {
      nlohmann::ordered_json cells = nlohmann::ordered_json::array();
      for (int n : row) cells.push_back(n);
      confusion.push_back(std::move(cells));
    }
    e["confusion"] = std::move(confusion);
    e["order"] = Names(d.order);
    e["answers"] = Names(d.answers);
    durations.push_back(std::move(e));
  }
  j["durations"] = std::move(durations);
  return firmware::WriteText(path, j.dump(2) + "\n");
}

namespace {

const char* StateName(int index) {
  return firmware::CueName(firmware::kStateCues[static_cast<size_t>(index)]);
}

std::vector<std::string> StateNames(const std::vector<int>& indexes) {
  std::vector<std::string> names;
  names.reserve(indexes.size());
  for (int i : indexes) names.emplace_back(StateName(i));
  return names;
}

}  // namespace

void PrintStateConfusion(std::FILE* out, const StateStudyResult& result) {
  std::fprintf(out, "state patterns: %d of %d wrong, error rate %.1f %%", result.errors,
               result.trials, 100.0 * result.error_rate);
  if (!result.unknown_answers.empty()) {
    std::fprintf(out, " (%zu unknown answers asked again, not counted)",
                 result.unknown_answers.size());
  }
  std::fprintf(out, "\n  sent \\ answered ");
  for (int a = 0; a < kStatePatternCount; ++a) std::fprintf(out, " %3d", a + 1);
  std::fprintf(out, "\n");
  for (int t = 0; t < kStatePatternCount; ++t) {
    std::fprintf(out, "  %2d %-14s", t + 1, StateName(t));
    for (int a = 0; a < kStatePatternCount; ++a) {
      std::fprintf(out, " %3d", result.confusion[static_cast<size_t>(t)][static_cast<size_t>(a)]);
    }
    std::fprintf(out, "\n");
  }
  std::fflush(out);
}

Status WriteStateResults(const std::string& path, const StateStudyResult& result,
                         const firmware::Config* config) {
  nlohmann::ordered_json j;
  j["study"] = "state pattern identification (issue 15)";
  RecordVersion(j, config);
  j["seed"] = result.seed;
  j["order_seed"] = result.order_seed;
  j["per_pattern"] = result.per_pattern;
  j["state_pulse_ms"] = result.pulse_ms;
  j["state_gap_ms"] = result.gap_ms;
  std::vector<int> all(kStatePatternCount);
  for (int i = 0; i < kStatePatternCount; ++i) all[static_cast<size_t>(i)] = i;
  j["patterns"] = StateNames(all);
  j["confusion_layout"] = "confusion[sent][answered], both in patterns order";
  j["trials"] = result.trials;
  j["errors"] = result.errors;
  j["error_rate"] = result.error_rate;
  nlohmann::ordered_json confusion = nlohmann::ordered_json::array();
  for (const auto& row : result.confusion) {
    nlohmann::ordered_json cells = nlohmann::ordered_json::array();
    for (int n : row) cells.push_back(n);
    confusion.push_back(std::move(cells));
  }
  j["confusion"] = std::move(confusion);
  j["order"] = StateNames(result.order);
  j["answers"] = StateNames(result.answers);
  j["unknown_answers"] = result.unknown_answers;
  return firmware::WriteText(path, j.dump(2) + "\n");
}

}  // namespace fs::study
