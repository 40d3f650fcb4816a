// Ground truth for bench clips (the clip generator's CSV): where the tip really was per frame,
// and how far the ring's answer was from it.
#pragma once

#include <string>
#include <vector>

#include "fs/drivers/status.h"
#include "fs/firmware/bench.h"

namespace fs::firmware {

struct TruthRow {
  int frame = 0;
  double tip_x = -1;
  double tip_y = -1;
  double target_x = -1;
  double target_y = -1;
  double target_area = 0;
  std::string phase;
  std::string event;
  double motion_px = -1;  // background motion since the previous frame, -1 when not given
};

// Reads a CSV whose header names at least frame, tip_x and tip_y (extra columns are fine).
// Errors are "FILE:LINE: what (fix)".
drivers::Status ReadTruth(const std::string& path, std::vector<TruthRow>& out);

// Compares records with truth frame by frame, skipping the first `warmup` frames.
TipAccuracy CompareTips(const std::vector<FrameRecord>& records, const std::vector<TruthRow>& truth,
                        int warmup);

}  // namespace fs::firmware
