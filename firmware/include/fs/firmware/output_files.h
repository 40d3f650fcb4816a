// The files the bench and `run` write, in one place so both write the same columns and report
// open and write failures the same way. Called after a run, never from the loop.
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "fs/base/status.h"
#include "fs/drivers/tactors.h"
#include "fs/firmware/pipeline.h"
#include "fs/firmware/scheduler.h"

namespace fs::firmware {

// The path that means stdout: every writer below takes it (`--csv -`, `--summary -`).
inline constexpr std::string_view kStdoutPath = "-";

// `t_us,tactor,state,pattern`, one row per edge in the order given (design §10): `pattern` names
// the pattern that drove it (the last of `starts` at or before it; "none" before the first), so
// a state pattern reads "ready" and a guidance pulse "up".
Status WriteEdgeLog(const std::string& path, std::span<const drivers::Edge> edges,
                    std::span<const PatternStart> starts);

// frame,tool,tip_x,tip_y,held,target,target_x,target_y,target_area,contact,motion,cue,state,reason
// (state: the state pattern the ring played on that frame, or none; reason: the tool tracker's
// vision::Describe(ToolReason), why the frame was or was not believed).
// `err_px`, when not empty (one per record), adds a last column err_px (-1: not computed).
Status WriteFrameCsv(const std::string& path, std::span<const FrameRecord> records,
                     std::span<const double> err_px = {});

// Any text.
Status WriteText(const std::string& path, const std::string& text);

}  // namespace fs::firmware
