// Image views and small geometry types shared by every vision kernel.
// Views never own memory; whoever hands one in keeps the pixels alive for the call.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "fs/base/frame_size.h"

namespace fs::vision {

// The largest frame the runtime is sized for (base/frame_size.h); buffers are carved for the
// configured size.
inline constexpr int kMaxWidth = kMaxFrameWidth;
inline constexpr int kMaxHeight = kMaxFrameHeight;

// 8-bit single-channel image (luma, or a mask with 0/1 bytes).
struct ImageView {
  const uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  int stride = 0;  // bytes between row starts, >= width

  const uint8_t* Row(int y) const { return data + static_cast<ptrdiff_t>(y) * stride; }
};

struct MutableImageView {
  uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  int stride = 0;

  uint8_t* Row(int y) const { return data + static_cast<ptrdiff_t>(y) * stride; }
  operator ImageView() const { return {data, width, height, stride}; }
};

// A YUV 4:2:0 frame as cameras deliver it: full-resolution luma and half-resolution chroma.
// chroma_step is 1 for planar I420 (separate U and V planes) and 2 for NV12 (u = uv, v = uv + 1).
struct YuvView {
  ImageView y;
  const uint8_t* u = nullptr;
  const uint8_t* v = nullptr;
  int chroma_stride = 0;
  int chroma_step = 1;

  int ChromaWidth() const { return (y.width + 1) / 2; }
  int ChromaHeight() const { return (y.height + 1) / 2; }
};

// A binary image packed 64 pixels to a word: bit i of word j in a row is pixel x = 64 * j + i.
// Bits past the right edge of a row are always zero.
struct BitImage {
  uint64_t* words = nullptr;
  int width = 0;
  int height = 0;
  int words_per_row = 0;

  static constexpr int WordsPerRow(int width) { return (width + 63) / 64; }
  uint64_t* Row(int y) const { return words + static_cast<ptrdiff_t>(y) * words_per_row; }
  bool Get(int x, int y) const { return (Row(y)[x >> 6] >> (x & 63)) & 1u; }
};

struct Point {
  int x = -1;
  int y = -1;
  friend bool operator==(const Point&, const Point&) = default;
};

struct Box {
  int x = 0;
  int y = 0;
  int width = 0;
  int height = 0;
  friend bool operator==(const Box&, const Box&) = default;
};

// A bump allocator over memory the owner reserved once at start-up. Kernels carve their buffers
// from it in Init(); nothing is ever freed back, so the hot path cannot allocate by accident.
class Arena {
 public:
  explicit Arena(std::span<std::byte> memory) : memory_(memory) {}

  // Returns an empty span when the arena is too small (the caller reports an init error).
  template <class T>
  std::span<T> Take(size_t count) {
    constexpr size_t kAlign = 64;  // a cache line: rows start aligned for vector loads
    const size_t start = (used_ + kAlign - 1) / kAlign * kAlign;
    const size_t bytes = count * sizeof(T);
    if (start + bytes > memory_.size()) {
      failed_ = true;
      return {};
    }
    used_ = start + bytes;
    return {reinterpret_cast<T*>(memory_.data() + start), count};
  }

  // Bytes Take() would need for `count` T's, including alignment slack.
  template <class T>
  static constexpr size_t Need(size_t count) {
    return count * sizeof(T) + 64;
  }

  bool failed() const { return failed_; }
  size_t used() const { return used_; }

 private:
  std::span<std::byte> memory_;
  size_t used_ = 0;
  bool failed_ = false;
};

}  // namespace fs::vision
