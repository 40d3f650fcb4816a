#include "fs/vision/morphology.h"

#include <algorithm>
#include <array>
#include <utility>

#include "bits.h"
#include "fs/base/vector_clones.h"

namespace fs::vision {
namespace {

constexpr uint64_t kOnes = ~uint64_t{0};

template <bool kErode>
inline uint64_t Op(uint64_t a, uint64_t b) {
  if constexpr (kErode) {
    return a & b;
  } else {
    return a | b;
  }
}

}  // namespace

size_t Morphology::BytesNeeded(int width, int height) {
  const size_t words = BitImage::WordsPerRow(width);
  const size_t rows = static_cast<size_t>(height);
  return 2 * Arena::Need<uint64_t>(1 + (words + 1) * rows) +
         2 * Arena::Need<uint64_t>(words * rows) +
         3 * Arena::Need<uint64_t>(words * (rows + kMaxK));
}

InitError Morphology::Init(int width, int height, Arena& arena) {
  if (width <= 0 || height <= 0 || width > kMaxWidth || height > kMaxHeight) {
    return InitError::kBadSize;
  }
  width_ = width;
  height_ = height;
  words_ = BitImage::WordsPerRow(width);
  const size_t plane = static_cast<size_t>(words_) * height;
  plane_a_ = arena.Take<uint64_t>(1 + static_cast<size_t>(words_ + 1) * height);
  plane_b_ = arena.Take<uint64_t>(1 + static_cast<size_t>(words_ + 1) * height);
  between_ = arena.Take<uint64_t>(plane);
  opened_ = arena.Take<uint64_t>(plane);
  padded_ = arena.Take<uint64_t>(static_cast<size_t>(words_) * (height + kMaxK));
  prefix_ = arena.Take<uint64_t>(static_cast<size_t>(words_) * (height + kMaxK));
  suffix_ = arena.Take<uint64_t>(static_cast<size_t>(words_) * (height + kMaxK));
  return arena.failed() ? InitError::kArenaTooSmall : InitError::kNone;
}

// One doubling step over the whole padded plane: out(x) = in(x) op in(x + s), 0 < s < 64.
template <bool kErode>
inline void ShiftOp(const uint64_t* __restrict in, uint64_t* __restrict out, int count, int s,
                    uint64_t fill) {
  for (int i = 0; i + 1 < count; ++i) {
    out[i] = Op<kErode>(in[i], (in[i] >> s) | (in[i + 1] << (64 - s)));
  }
  out[count - 1] = fill;  // the right border past the last row stays outside the image
}

template <bool kErode>
FS_VECTOR_CLONES void Morphology::Rows(const BitImage& in, const BitImage& out, int k) {
  // The rows are laid end to end in one plane with a border word before each row (shared with
  // the previous row's right side). A window is at most 63 pixels, so no window reaches from one
  // row into the next, and every pass is one long loop over the plane that vectorises.
  const uint64_t fill = kErode ? kOnes : 0;
  const uint64_t last_mask = LastWordMask(width_);
  const int stride = words_ + 1;
  const int count = 1 + height_ * stride;
  uint64_t* a = plane_a_.data();
  uint64_t* b = plane_b_.data();
  a[0] = fill;
  for (int y = 0; y < height_; ++y) {
    uint64_t* dst = a + 1 + y * stride;
    const uint64_t* src = in.Row(y);
    for (int w = 0; w < words_; ++w) dst[w] = src[w];
    dst[words_ - 1] = (dst[words_ - 1] & last_mask) | (fill & ~last_mask);
    dst[words_] = fill;
  }
  // a(x) becomes the op of pixels [x, x + len): doubling, then one overlapping step to reach k.
  int len = 1;
  while (2 * len <= k) {
    ShiftOp<kErode>(a, b, count, len, fill);
    std::swap(a, b);
    len *= 2;
  }
  if (len < k) {
    ShiftOp<kErode>(a, b, count, k - len, fill);
    std::swap(a, b);
  }
  // Centre the window: out(x) = a(x - r); the word before each row is its left border.
  const int r = k / 2;
  for (int y = 0; y < height_; ++y) {
    const uint64_t* row = a + 1 + y * stride;
    uint64_t* dst = out.Row(y);
    if (r == 0) {
      for (int w = 0; w < words_; ++w) dst[w] = row[w];
    } else {
      for (int w = 0; w < words_; ++w) dst[w] = (row[w] << r) | (row[w - 1] >> (64 - r));
    }
    dst[words_ - 1] &= last_mask;
  }
}

template <bool kErode>
FS_VECTOR_CLONES void Morphology::Columns(const BitImage& in, const BitImage& out, int k) {
  // Van Herk / Gil-Werman down the columns of the image padded with r border rows above and
  // below: prefix runs restart every k rows, suffix runs end every k rows, and any k consecutive
  // rows are one suffix (from the window's first row) op one prefix (to its last row). Rows are
  // contiguous, so each run is one flat loop over words (row i's word w is i * words + w).
  const uint64_t fill = kErode ? kOnes : 0;
  const int n = words_;
  const int r = k / 2;
  const int padded = height_ + 2 * r;
  uint64_t* __restrict x = padded_.data();
  uint64_t* __restrict p = prefix_.data();
  uint64_t* __restrict s = suffix_.data();
  for (int i = 0; i < r * n; ++i) x[i] = fill;
  for (int y = 0; y < height_; ++y) {
    const uint64_t* src = in.Row(y);
    for (int w = 0; w < n; ++w) x[(y + r) * n + w] = src[w];
  }
  for (int i = (height_ + r) * n; i < padded * n; ++i) x[i] = fill;

  for (int b0 = 0; b0 < padded; b0 += k) {
    const int b1 = std::min(b0 + k, padded);
    for (int i = b0 * n; i < (b0 + 1) * n; ++i) p[i] = x[i];
    for (int i = (b0 + 1) * n; i < b1 * n; ++i) p[i] = Op<kErode>(p[i - n], x[i]);
    for (int i = (b1 - 1) * n; i < b1 * n; ++i) s[i] = x[i];
    for (int i = (b1 - 1) * n - 1; i >= b0 * n; --i) s[i] = Op<kErode>(s[i + n], x[i]);
  }
  uint64_t* __restrict dst = out.words;  // out rows are contiguous too
  const uint64_t* __restrict last = p + (k - 1) * n;
  for (int i = 0; i < height_ * n; ++i) dst[i] = Op<kErode>(s[i], last[i]);
}

template <bool kErode>
FS_VECTOR_CLONES void Morphology::Apply3(const BitImage& in, const BitImage& out) {
  // Rows: h(x) = op(in(x - 1), in(x), in(x + 1)); pixels outside the row are `fill` (the
  // padding bits of the last word too). Then columns: out(y) = op(h(y - 1), h(y), h(y + 1)).
  const uint64_t fill = kErode ? kOnes : 0;
  const uint64_t last_mask = LastWordMask(width_);
  const int n = words_;
  uint64_t* __restrict h = between_.data();
  const auto word_at = [&](const uint64_t* row, int w) {
    if (w >= n) return fill;
    return w == n - 1 ? (row[w] & last_mask) | (fill & ~last_mask) : row[w];
  };
  for (int y = 0; y < height_; ++y) {
    const uint64_t* src = in.Row(y);
    uint64_t* dst = h + static_cast<ptrdiff_t>(y) * n;
    uint64_t prev = fill;
    uint64_t cur = word_at(src, 0);
    for (int w = 0; w < n; ++w) {
      const uint64_t next = word_at(src, w + 1);
      const uint64_t left = (cur << 1) | (prev >> 63);
      const uint64_t right = (cur >> 1) | (next << 63);
      dst[w] = Op<kErode>(Op<kErode>(cur, left), right);
      prev = cur;
      cur = next;
    }
  }
  for (int y = 0; y < height_; ++y) {
    const uint64_t* mid = h + static_cast<ptrdiff_t>(y) * n;
    const uint64_t* up = y > 0 ? mid - n : nullptr;
    const uint64_t* down = y + 1 < height_ ? mid + n : nullptr;
    uint64_t* dst = out.Row(y);
    for (int w = 0; w < n; ++w) {
      const uint64_t a = up != nullptr ? up[w] : fill;
      const uint64_t b = down != nullptr ? down[w] : fill;
      dst[w] = Op<kErode>(Op<kErode>(a, mid[w]), b);
    }
    dst[n - 1] &= last_mask;
  }
}

template <bool kErode>
void Morphology::Apply(const BitImage& in, const BitImage& out, int k) {
  if (k == 3) {
    Apply3<kErode>(in, out);
    return;
  }
  const BitImage between{between_.data(), width_, height_, words_};
  Rows<kErode>(in, between, k);
  Columns<kErode>(between, out, k);
}

void Morphology::Erode(const BitImage& in, const BitImage& out, int k) { Apply<true>(in, out, k); }

void Morphology::Dilate(const BitImage& in, const BitImage& out, int k) {
  Apply<false>(in, out, k);
}

void Morphology::Open(const BitImage& in, const BitImage& out, int k) {
  const BitImage eroded{opened_.data(), width_, height_, words_};
  Apply<true>(in, eroded, k);
  Apply<false>(eroded, out, k);
}

}  // namespace fs::vision
