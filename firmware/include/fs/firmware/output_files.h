// The files the bench and `run` write, in one place so both write the same columns and report
// open and write failures the same way. Called after a run, never from the loop.
#pragma once

#include <span>
#include <string>

#include "fs/base/status.h"
#include "fs/drivers/tactors.h"
#include "fs/firmware/pipeline.h"

namespace fs::firmware {

// `t_us,tactor,state`, one row per edge in the order given (design §10).
Status WriteEdgeLog(const std::string& path, std::span<const drivers::Edge> edges);

// frame,tool,tip_x,tip_y,held,target,target_x,target_y,target_area,contact,motion,cue
// `err_px`, when not empty (one per record), adds a last column err_px (-1: not computed).
Status WriteFrameCsv(const std::string& path, std::span<const FrameRecord> records,
                     std::span<const double> err_px = {});

// Any text.
Status WriteText(const std::string& path, const std::string& text);

}  // namespace fs::firmware
