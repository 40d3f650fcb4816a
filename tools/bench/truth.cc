#include "fs/bench/truth.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace fs::bench {
namespace {

double Mean(const std::vector<double>& v) {
  double sum = 0;
  for (double e : v) sum += e;
  return sum / static_cast<double>(v.size());
}

}  // namespace

std::vector<double> TipErrors(const std::vector<FrameRecord>& records,
                              const std::vector<TruthRow>& truth, int warmup) {
  std::vector<double> errors(records.size(), -1.0);
  const size_t n = std::min(records.size(), truth.size());
  for (size_t i = static_cast<size_t>(std::max(warmup, 0)); i < n; ++i) {
    const TruthRow& t = truth[i];
    const FrameRecord& r = records[i];
    if (t.tip_x < 0 || t.tip_y < 0 || r.tool == vision::ToolState::kNone) continue;
    errors[i] = std::hypot(r.tip.x - t.tip_x, r.tip.y - t.tip_y);
  }
  return errors;
}

TipAccuracy CompareTips(const std::vector<FrameRecord>& records, const std::vector<TruthRow>& truth,
                        int warmup) {
  TipAccuracy acc;
  const std::vector<double> per_frame = TipErrors(records, truth, warmup);
  std::vector<double> errors;
  const size_t n = std::min(records.size(), truth.size());
  for (size_t i = static_cast<size_t>(std::max(warmup, 0)); i < n; ++i) {
    if (truth[i].tip_x < 0 || truth[i].tip_y < 0) continue;
    ++acc.frames;
    if (records[i].tool == vision::ToolState::kNone) continue;
    ++acc.detected;
    errors.push_back(per_frame[i]);
    if (per_frame[i] > TipAccuracy::kWrongTipPx) ++acc.wrong;
  }
  if (errors.empty()) return acc;
  acc.mean_px = Mean(errors);
  double var = 0;
  for (double e : errors) var += (e - acc.mean_px) * (e - acc.mean_px);
  acc.std_px = std::sqrt(var / static_cast<double>(errors.size()));
  std::sort(errors.begin(), errors.end());
  // Order statistics as the median takes them (the element at rank size * q), so p10 <= q1 <=
  // median <= q3 <= p90 always holds.
  const auto at = [&errors](size_t num, size_t den) {
    return errors[std::min(errors.size() - 1, errors.size() * num / den)];
  };
  acc.median_px = at(1, 2);
  acc.p10_px = at(1, 10);
  acc.q1_px = at(1, 4);
  acc.q3_px = at(3, 4);
  acc.p90_px = at(9, 10);
  return acc;
}

TargetAccuracy CompareTargets(const std::vector<FrameRecord>& records,
                              const std::vector<TruthRow>& truth) {
  TargetAccuracy acc;
  std::vector<double> errors;
  const size_t n = std::min(records.size(), truth.size());
  for (size_t i = 0; i < n; ++i) {
    const TruthRow& t = truth[i];
    const FrameRecord& r = records[i];
    const bool shown = t.target_area > 0 && t.target_x >= 0 && t.target_y >= 0;
    if (!shown) {
      acc.false_seen += r.target;
      continue;
    }
    ++acc.frames;
    if (!r.target) continue;
    ++acc.detected;
    errors.push_back(std::hypot(r.target_x - t.target_x, r.target_y - t.target_y));
  }
  if (errors.empty()) return acc;
  acc.mean_px = Mean(errors);
  std::sort(errors.begin(), errors.end());
  acc.median_px = errors[errors.size() / 2];
  return acc;
}

MotionConfusion CompareMotions(const std::vector<FrameRecord>& records,
                               const std::vector<TruthRow>& truth, int window_frames) {
  MotionConfusion m;
  m.window_frames = window_frames;
  for (Motion v : MotionConfusion::kVerdicts) {
    if (v != Motion::kUnsure) m.rows.push_back({MotionName(v), {}});  // no event is "unsure"
  }
  auto row_of = [&m](const std::string& event) -> MotionConfusion::Row& {
    for (MotionConfusion::Row& r : m.rows) {
      if (r.event == event) return r;
    }
    m.rows.push_back({event, {}});
    return m.rows.back();
  };
  auto column_of = [](Motion motion) {
    for (size_t c = 0; c < MotionConfusion::kVerdicts.size(); ++c) {
      if (MotionConfusion::kVerdicts[c] == motion) return c;
    }
    return MotionConfusion::kNoneColumn;
  };
  std::vector<bool> claimed(records.size(), false);
  const auto labelled = [&truth](size_t i) {
    return !truth[i].event.empty() && truth[i].event != "none";
  };
  for (size_t i = 0; i < truth.size(); ++i) {
    if (!labelled(i) || (i > 0 && truth[i - 1].event == truth[i].event)) continue;
    // The first frame of a labelled run: one event.
    ++m.events;
    size_t column = MotionConfusion::kNoneColumn;
    const size_t last = std::min(records.size(), i + static_cast<size_t>(window_frames) + 1);
    for (size_t f = i; f < last; ++f) {
      if (records[f].motion == Motion::kNone || claimed[f]) continue;
      column = column_of(records[f].motion);
      claimed[f] = true;
      if (truth[i].event == MotionName(records[f].motion)) {
        ++m.correct;
      } else if (records[f].motion == Motion::kUnsure) {
        ++m.unsure;
      } else {
        ++m.wrong_sequences;
      }
      break;
    }
    ++row_of(truth[i].event).counts[column];
  }
  for (size_t f = 0; f < records.size(); ++f) {
    if (records[f].motion == Motion::kNone || claimed[f]) continue;
    ++m.unmatched;
    m.wrong_sequences += records[f].motion != Motion::kUnsure;  // a sequence with no event
  }
  return m;
}

CueJudge CueJudgeFor(const firmware::GuidanceParams& guidance, int width, int height) {
  CueJudge j;
  j.mounting = {guidance.rotation, guidance.mirror};
  j.hysteresis = guidance.hysteresis;
  j.reach = guidance.mode == firmware::Mode::kReach;
  const vision::Point aim = firmware::AimPoint(guidance, width, height);
  j.aim_x = aim.x;
  j.aim_y = aim.y;
  return j;
}

CueAccuracy CompareCues(const std::vector<FrameRecord>& records, const std::vector<TruthRow>& truth,
                        const CueJudge& judge) {
  CueAccuracy acc;
  const bool labels_targets =
      std::any_of(truth.begin(), truth.end(), [](const TruthRow& t) { return t.target_area > 0; });
  for (size_t i = 0; i < records.size(); ++i) {
    const int line = firmware::LineOf(records[i].cue);
    if (line < 0) continue;  // not a direction cue
    ++acc.cues;
    if (!labels_targets) continue;
    ++acc.judged;
    const TruthRow* t = i < truth.size() ? &truth[i] : nullptr;
    const bool tip = t != nullptr && t->tip_x >= 0 && t->tip_y >= 0;
    if (t == nullptr || t->target_area <= 0 || (!judge.reach && !tip)) {
      ++acc.wrong;
      ++acc.no_truth;
      continue;
    }
    const double ex = t->target_x - (judge.reach ? judge.aim_x : t->tip_x);
    const double ey = t->target_y - (judge.reach ? judge.aim_y : t->tip_y);
    const firmware::Vec2 d =
        firmware::RingToImage(firmware::TactorVector(static_cast<Tactor>(line)), judge.mounting);
    const double along = ex * d.x + ey * d.y;
    const double across = std::abs(ex * d.y - ey * d.x);
    if (along <= 0 || across > judge.hysteresis * along) ++acc.wrong;
  }
  return acc;
}

TruthComparison CompareWithTruth(const std::vector<FrameRecord>& records,
                                 const std::vector<TruthRow>& truth, int warmup,
                                 const CueJudge& judge) {
  TruthComparison c;
  c.tip = CompareTips(records, truth, warmup);
  c.target = CompareTargets(records, truth);
  c.motion = CompareMotions(records, truth);
  c.cues = CompareCues(records, truth, judge);
  c.err_px = TipErrors(records, truth, warmup);
  return c;
}

}  // namespace fs::bench
