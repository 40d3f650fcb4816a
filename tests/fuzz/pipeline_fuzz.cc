// libFuzzer target: the per-frame pipeline (vision, quadrant sums, policy) on arbitrary frame
// sizes, strides, chroma layouts and pixel bytes, over several consecutive frames so the mean
// window, the tip history, the held tip and the contact classifier carry state between frames.
//
// Input: a 15-byte header, then pixel bytes.
//   0-1  width, little-endian, low 11 bits (0..2047; Init takes 1..1280)
//   2-3  height, low 10 bits (0..1023; Init takes 1..720)
//   4    luma row padding: stride = width + this
//   5    chroma row padding
//   6    flags: 1 NV12 (else I420), 2 left hand, 4 tool.anchored = false, 8 reach mode,
//        16 mirrored, 32 Reset() halfway, bits 6-7 the camera rotation (x 90 degrees)
//   7    tool.h (0..255)
//   8    tool.k = 1 + 2 * (byte % 32) (odd, 1..63)
//   9    tool.n = 1 + byte % 128
//   10   frames = 1 + byte % 32, at most as many as fit 2^21 pixels (1280x720: 2, 320x240: 27)
//   11   frame interval, ms
//   12   tool.block = 8 + byte * 312 / 255 (8..320)
//   13   tool.merge_gap_px = byte * 200 / 255 (0..200)
//   14   tool.history = 1 + byte % 15
// Each frame's visible pixels (luma rows, then U and V rows, or the interleaved UV rows) take the
// pixel bytes in order, wrapping around when they run out; a frame starts where the previous one
// ended, so an input with every pixel of every frame spells them exactly and a short one gives
// shifted copies. Every plane is its own allocation of exactly (rows - 1) * stride + row bytes,
// so a read past a plane's last pixel is an AddressSanitizer report.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <span>

#include "fs/firmware/config.h"
#include "fs/firmware/pipeline.h"

namespace {

using fs::vision::InitError;

constexpr size_t kHeaderBytes = 15;
constexpr int kPixelBudget = 1 << 21;  // pixels over all frames: 1280x720 gets 2 frames

// Hands out the pixel bytes in order, wrapping around.
class PixelBytes {
 public:
  explicit PixelBytes(std::span<const uint8_t> bytes) : bytes_(bytes) {}
  void Copy(uint8_t* out, size_t count) {
    while (count > 0) {
      const size_t n = std::min(count, bytes_.size() - at_);
      std::memcpy(out, bytes_.data() + at_, n);
      out += n;
      count -= n;
      at_ = at_ + n == bytes_.size() ? 0 : at_ + n;
    }
  }

 private:
  std::span<const uint8_t> bytes_;
  size_t at_ = 0;
};

// One plane of `rows` rows of `row_bytes` visible bytes, `stride` apart, nothing after the last.
std::unique_ptr<uint8_t[]> Plane(int rows, int row_bytes, int stride, PixelBytes& pixels) {
  std::unique_ptr<uint8_t[]> plane(
      new uint8_t[static_cast<size_t>(rows - 1) * static_cast<size_t>(stride) +
                  static_cast<size_t>(row_bytes)]);
  for (int y = 0; y < rows; ++y) {
    pixels.Copy(plane.get() + static_cast<size_t>(y) * static_cast<size_t>(stride),
                static_cast<size_t>(row_bytes));
  }
  return plane;
}

void Check(bool ok) {
  if (!ok) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size <= kHeaderBytes) return 0;
  const int width = (data[0] | data[1] << 8) & 0x7FF;
  const int height = (data[2] | data[3] << 8) & 0x3FF;
  const int luma_pad = data[4];
  const int chroma_pad = data[5];
  const uint8_t flags = data[6];
  const bool nv12 = flags & 1;
  const int requested_frames = 1 + data[10] % 32;
  const int64_t interval_us = int64_t{data[11]} * 1000;

  fs::firmware::Config config;
  fs::vision::ToolParams& tool = config.vision.tool;
  tool.h = data[7];
  tool.k = 1 + 2 * (data[8] % 32);
  tool.n = 1 + data[9] % 128;
  tool.hand = (flags & 2) ? fs::Hand::kLeft : fs::Hand::kRight;
  tool.anchored = !(flags & 4);
  tool.block = 8 + data[12] * 312 / 255;
  tool.merge_gap_px = data[13] * 200 / 255;
  tool.history = 1 + data[14] % fs::vision::ToolParams::kMaxHistory;
  config.guidance.mode = (flags & 8) ? fs::firmware::Mode::kReach : fs::firmware::Mode::kTool;
  config.guidance.mirror = flags & 16;
  config.guidance.rotation = 90 * (flags >> 6);

  // Sizes and parameters Init refuses end here, before the arena is reserved: Init checks them
  // before it carves anything, so an empty arena tells them apart from good ones.
  {
    fs::firmware::Pipeline probe;
    fs::vision::Arena empty(std::span<std::byte>{});
    if (probe.Init(width, height, config, empty) != InitError::kArenaTooSmall) return 0;
  }
  const size_t arena_bytes = fs::firmware::Pipeline::BytesNeeded(width, height, config);
  std::unique_ptr<std::byte[]> memory(new std::byte[arena_bytes]);
  fs::vision::Arena arena({memory.get(), arena_bytes});
  fs::firmware::Pipeline pipeline;
  // BytesNeeded() is enough for Init().
  Check(pipeline.Init(width, height, config, arena) == InitError::kNone);

  // A bounded amount of work per input keeps the fuzzer fast.
  const int frames = std::min(requested_frames, std::max(1, kPixelBudget / (width * height)));
  const int chroma_width = (width + 1) / 2;
  const int chroma_height = (height + 1) / 2;
  const int luma_stride = width + luma_pad;
  const int chroma_row = nv12 ? 2 * chroma_width : chroma_width;
  const int chroma_stride = chroma_row + chroma_pad;
  PixelBytes pixels(std::span<const uint8_t>(data + kHeaderBytes, size - kHeaderBytes));
  int64_t t_us = 0;
  for (int f = 0; f < frames; ++f) {
    if ((flags & 32) && f == frames / 2) pipeline.Reset();
    const auto luma = Plane(height, width, luma_stride, pixels);
    const auto u = Plane(chroma_height, chroma_row, chroma_stride, pixels);
    const auto v = nv12 ? nullptr : Plane(chroma_height, chroma_row, chroma_stride, pixels);
    fs::vision::YuvView frame;
    frame.y = {luma.get(), width, height, luma_stride};
    frame.u = u.get();
    frame.v = nv12 ? u.get() + 1 : v.get();
    frame.chroma_stride = chroma_stride;
    frame.chroma_step = nv12 ? 2 : 1;

    fs::firmware::FrameRecord record;
    const fs::firmware::Decision d = pipeline.Process(frame, f, t_us, record);
    t_us += interval_us;

    // What the pipeline reports lies in the frame and agrees with itself.
    Check(record.frame == f && d.cue == record.cue && d.motion == record.motion);
    Check((record.tool == fs::vision::ToolState::kTracking) ==
          (record.reason == fs::vision::ToolReason::kOk));
    if (record.tool != fs::vision::ToolState::kNone) {
      Check(record.tip.x >= 0 && record.tip.x < width && record.tip.y >= 0 &&
            record.tip.y < height);
    }
    if (record.target) {
      Check(record.target_x >= 0 && record.target_x < width && record.target_y >= 0 &&
            record.target_y < height);
      Check(record.target_area > 0 && record.target_area <= 4 * chroma_width * chroma_height);
    }
  }
  return 0;
}
