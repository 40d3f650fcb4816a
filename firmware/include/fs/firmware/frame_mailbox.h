// The newest frame and state, from the loop thread to the setup page's thread (web.h), without
// the loop ever waiting: a triple buffer swapped through one atomic index.
//
//   loop thread (the one writer)                         web thread (the one reader)
//   fills its back slot, then swaps it with the middle ──▶ swaps the middle with its front slot
//                                                          when the middle is newer, reads front
//
// Each side owns one slot outright and the middle changes hands by one atomic exchange, so a
// reader never sees a slot being written (no torn read) and neither side ever waits or retries.
// A writer that publishes faster than the reader reads simply replaces the middle: newest wins,
// nothing queues. Every slot is allocated in the constructor (start-up); Publish allocates,
// locks and logs nothing.
//
// The luma plane is kept downscaled by a whole factor to at most kMaxWidth x kMaxHeight (every
// factor-th pixel of every factor-th row): enough to see the scene and the mounting on a phone,
// and a small copy on the loop thread. The chroma planes are kept the same way (every
// factor-th sample of every factor-th chroma row), so the view is itself a 4:2:0 frame of
// width x height: the page learns the target's colour on it (vision::LearnColour at a tapped
// point) without a second copy of the camera's frame. Cost on the loop thread at 640x480 (scale
// 2): 76.8 kB of luma and 2 x 19.2 kB of chroma per publication, every web.publish_every frames.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <span>

#include "fs/firmware/loop.h"
#include "fs/firmware/pipeline.h"
#include "fs/firmware/policy.h"
#include "fs/vision/image.h"

namespace fs::firmware {

// What the loop knew when it published: trivially copyable, so a slot copy is a memcpy.
struct LoopSnapshot {
  uint64_t sequence = 0;   // publications so far, this one included (0: nothing published yet)
  int64_t t_us = 0;        // loop time of the publication
  FrameRecord record;      // the last processed frame's (tip, target, cue, ...)
  bool has_frame = false;  // record and image are from a processed frame (false: none yet)
  LoopState state = LoopState::kStarting;
  Mode mode = Mode::kTool;
  bool paused = false;
  bool camera_lost = false;
  LoopCounters counters;
  Cue last_cue = Cue::kNone;  // the last cue that started (guidance, alert, sequence)
  int64_t last_cue_us = -1;
  int64_t last_cue_duration_us = 0;   // how long its pattern plays (the view's tactor diagram)
  vision::ColourRange target_colour;  // the colour test in use (the view's tint)
  int32_t source_width = 0;  // the camera's frame, which record's coordinates are in
  int32_t source_height = 0;
  int32_t width = 0;  // the published luma plane (source size / scale)
  int32_t height = 0;
  int32_t scale = 1;
};

class FrameMailbox {
 public:
  static constexpr int kMaxWidth = 320;
  static constexpr int kMaxHeight = 240;

  // Start-up: three slots of the downscaled size of a source_width x source_height frame.
  FrameMailbox(int source_width, int source_height);

  int width() const { return width_; }
  int height() const { return height_; }
  int scale() const { return scale_; }
  size_t image_bytes() const { return static_cast<size_t>(width_) * static_cast<size_t>(height_); }
  // One published chroma plane (U or V): (width + 1) / 2 x (height + 1) / 2.
  int chroma_width() const { return (width_ + 1) / 2; }
  int chroma_height() const { return (height_ + 1) / 2; }
  size_t chroma_bytes() const {
    return static_cast<size_t>(chroma_width()) * static_cast<size_t>(chroma_height());
  }

  // Writer (the loop thread) only. Copies `snapshot` and the frame's planes (source size),
  // downscaled, then makes them the newest. Sets the sequence and the image size fields. Never
  // blocks or allocates.
  void Publish(const LoopSnapshot& snapshot, const vision::YuvView& frame);
  // The same with the luma plane only (chroma published as grey, 128): tests.
  void Publish(const LoopSnapshot& snapshot, const uint8_t* y, int y_stride);
  // Writer only: new state, the last published image kept (a turn without a frame).
  void PublishState(const LoopSnapshot& snapshot);

  // Reader (one thread at a time: the web side serializes its own threads) only. Copies the
  // newest publication into `snapshot` and, when it is at least image_bytes(), `luma`; `u` and
  // `v` likewise when each is at least chroma_bytes() (rows chroma_width() apart). Returns
  // false (and touches nothing) while nothing has been published. Never blocks the writer.
  bool ReadNewest(LoopSnapshot& snapshot, std::span<uint8_t> luma, std::span<uint8_t> u = {},
                  std::span<uint8_t> v = {});

 private:
  struct Slot {
    LoopSnapshot snapshot;
    std::unique_ptr<uint8_t[]> luma;
    std::unique_ptr<uint8_t[]> u;
    std::unique_ptr<uint8_t[]> v;
  };
  void Finish(Slot& slot, const LoopSnapshot& snapshot);
  static constexpr uint8_t kIndexMask = 0x3;
  static constexpr uint8_t kFresh = 0x4;  // the middle holds a publication the reader has not had

  void Swap();

  int width_ = 0;
  int height_ = 0;
  int scale_ = 1;
  std::array<Slot, 3> slots_;
  uint8_t back_ = 0;     // the writer's
  uint8_t front_ = 2;    // the reader's
  uint8_t last_ = 0xff;  // the writer's last published slot (0xff: none), for PublishState
  uint64_t sequence_ = 0;
  alignas(64) std::atomic<uint8_t> middle_{1};
};

}  // namespace fs::firmware
