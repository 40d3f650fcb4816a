#include "fs/vision/morphology.h"

#include <array>

#include "bits.h"

namespace fs::vision {
namespace {

constexpr uint64_t kOnes = ~uint64_t{0};
constexpr int kMaxWords = BitImage::WordsPerRow(kMaxWidth);
// The rows outside the image: all ones for erosion, all zeros for dilation.
constexpr std::array<uint64_t, kMaxWords> kOnesRow = [] {
  std::array<uint64_t, kMaxWords> row{};
  row.fill(kOnes);
  return row;
}();
constexpr std::array<uint64_t, kMaxWords> kZerosRow{};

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
  return Arena::Need<uint64_t>(words + 2) + 3 * Arena::Need<uint64_t>(words * rows) +
         2 * Arena::Need<uint64_t>(words * (rows + kMaxK));
}

InitError Morphology::Init(int width, int height, Arena& arena) {
  if (width <= 0 || height <= 0 || width > kMaxWidth || height > kMaxHeight) {
    return InitError::kBadSize;
  }
  width_ = width;
  height_ = height;
  words_ = BitImage::WordsPerRow(width);
  const size_t plane = static_cast<size_t>(words_) * height;
  row_ = arena.Take<uint64_t>(words_ + 2);
  between_ = arena.Take<uint64_t>(plane);
  opened_ = arena.Take<uint64_t>(plane);
  prefix_ = arena.Take<uint64_t>(static_cast<size_t>(words_) * (height + kMaxK));
  suffix_ = arena.Take<uint64_t>(static_cast<size_t>(words_) * (height + kMaxK));
  return arena.failed() ? InitError::kArenaTooSmall : InitError::kNone;
}

template <bool kErode>
void Morphology::Rows(const BitImage& in, const BitImage& out, int k) {
  const uint64_t fill = kErode ? kOnes : 0;
  const uint64_t last_mask = LastWordMask(width_);
  const int r = k / 2;
  uint64_t* a = row_.data();  // a[0] and a[words_ + 1] are the borders outside the image
  for (int y = 0; y < height_; ++y) {
    const uint64_t* src = in.Row(y);
    a[0] = fill;
    for (int w = 0; w < words_; ++w) a[w + 1] = src[w];
    a[words_] = (a[words_] & last_mask) | (fill & ~last_mask);
    a[words_ + 1] = fill;
    // a(x) becomes the AND (or OR) of pixels [x, x + len). Doubling, then one overlapping step.
    // In place is safe: word j reads only words j and j + 1, and j + 1 is updated later.
    int len = 1;
    auto extend = [&](int s) {
      for (int w = 0; w <= words_; ++w) {
        a[w] = Op<kErode>(a[w], (a[w] >> s) | (a[w + 1] << (64 - s)));
      }
    };
    while (2 * len <= k) {
      extend(len);
      len *= 2;
    }
    if (len < k) extend(k - len);
    // Centre the window: out(x) = a(x - r).
    uint64_t* dst = out.Row(y);
    if (r == 0) {
      for (int w = 0; w < words_; ++w) dst[w] = a[w + 1];
    } else {
      for (int w = 0; w < words_; ++w) dst[w] = (a[w + 1] << r) | (a[w] >> (64 - r));
    }
    dst[words_ - 1] &= last_mask;
  }
}

template <bool kErode>
void Morphology::Columns(const BitImage& in, const BitImage& out, int k) {
  // Van Herk / Gil-Werman over the column of rows padded with r border rows above and below:
  // prefix runs restart every k rows, suffix runs end every k rows, and any k consecutive rows
  // are one suffix (from the window's first row) op one prefix (to its last row).
  const uint64_t* fill = kErode ? kOnesRow.data() : kZerosRow.data();
  const int r = k / 2;
  const int padded = height_ + 2 * r;
  auto padded_row = [&](int i) -> const uint64_t* {
    const int y = i - r;
    return (y < 0 || y >= height_) ? fill : in.Row(y);
  };
  for (int i = 0; i < padded; ++i) {
    const uint64_t* src = padded_row(i);
    uint64_t* p = prefix_.data() + static_cast<size_t>(i) * words_;
    if (i % k == 0) {
      for (int w = 0; w < words_; ++w) p[w] = src[w];
    } else {
      const uint64_t* prev = p - words_;
      for (int w = 0; w < words_; ++w) p[w] = Op<kErode>(prev[w], src[w]);
    }
  }
  for (int i = padded - 1; i >= 0; --i) {
    const uint64_t* src = padded_row(i);
    uint64_t* s = suffix_.data() + static_cast<size_t>(i) * words_;
    if (i % k == k - 1 || i == padded - 1) {
      for (int w = 0; w < words_; ++w) s[w] = src[w];
    } else {
      const uint64_t* next = s + words_;
      for (int w = 0; w < words_; ++w) s[w] = Op<kErode>(next[w], src[w]);
    }
  }
  for (int y = 0; y < height_; ++y) {
    const uint64_t* s = suffix_.data() + static_cast<size_t>(y) * words_;
    const uint64_t* p = prefix_.data() + static_cast<size_t>(y + k - 1) * words_;
    uint64_t* dst = out.Row(y);
    for (int w = 0; w < words_; ++w) dst[w] = Op<kErode>(s[w], p[w]);
  }
}

template <bool kErode>
void Morphology::Apply(const BitImage& in, const BitImage& out, int k) {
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
