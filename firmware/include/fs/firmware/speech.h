// The voice channel's words (drivers/voice.h speaks them): a phrase per state pattern, and what
// the ring sees put the way the tactors would put it ("target up and left, near"). Pure text: no
// I/O, no clock, no allocation, so the loop thread can build a phrase and hand it to Voice::Say.
//
// "Up" means what the up tactor means: the image error (target - reference) is turned into the
// ring's frame by the camera's mounting (ImageToRing, guidance.rotation / guidance.mirror), as
// the policy does. The reference is the tool tip in tool mode, the aim point in reach mode.
// Nearness uses the policy's proximity bands (guidance.near_area, guidance.mid_area, given at
// 640 px wide and scaled by the area, ReferenceScale squared).
#pragma once

#include <cstddef>
#include <span>

#include "fs/firmware/pipeline.h"
#include "fs/firmware/policy.h"

namespace fs::firmware {

// "ready", "camera lost", "camera back", "tool found", "tool lost", "paused", "resumed",
// "tool mode", "reach mode", "tactor fault"; nullptr for a cue that is not a state (IsStateCue).
// Any thread.
const char* StatePhrase(Cue state);

// A room that holds every phrase DescribeScene writes.
inline constexpr size_t kScenePhraseBytes = 64;

// What `record` (the last frame's) shows, in `mode`, for a width x height frame:
//   "target up and left, near"   the direction from the reference, then near / mid / far
//   "on target, near"            within guidance.on_target_px (scaled) of the reference
//   "no target in view"          no target on the frame
//   "no tool in view"            tool mode, a target but no tool tip
// Two axes are named when the smaller is at least tan(22.5 deg) of the larger (eight sectors),
// else the larger one alone. Writes a NUL-terminated phrase into `out` (cut to fit) and returns
// its length. Any thread; allocates nothing.
size_t DescribeScene(const FrameRecord& record, Mode mode, const GuidanceParams& guidance,
                     int width, int height, std::span<char> out);

}  // namespace fs::firmware
