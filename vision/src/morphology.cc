#include "fs/vision/morphology.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <utility>

#include "bits.h"
#include "fs/base/vector_clones.h"

namespace fs::vision {
namespace {

constexpr uint64_t kOnes = ~uint64_t{0};

template <bool kErode, class T>
inline T Op(T a, T b) {
  if constexpr (kErode) {
    return a & b;
  } else {
    return a | b;
  }
}

// The row pass, streaming left to right with one pair of words in flight per step. Step s turns
// the op of pixels [x - len + 1, x] into that of [x - 2 len + 1, x] with one shift by s = len
// (doubling: kDoublings steps of 1, 2, 4, ... as shift immediates), then one step of `rem` reaches
// k, and the result is read r pixels to the right to centre it, which needs the next pair: the
// output lags the input by one pair. Pixels left of the row and right of it are `fill`, which
// never constrains the op (the border rule in the header).
template <bool kErode, int kDoublings>
struct RowStream {
  Pair before[kDoublings + 1];  // each step's input of the previous pair
  Pair last;                    // the last step's output of the previous pair
  int rem;
  int r;

  RowStream(uint64_t fill, int rem_px, int r_px) : rem(rem_px), r(r_px) {
    for (Pair& b : before) b = Splat(fill);
    last = Splat(fill);
  }

  // Feeds the pair at index j; returns the centred result of pair j - 1 ({last[1], a[0]} is the
  // word after each lane of `last`).
  inline Pair Step(Pair a) {
    [&]<int... kD>(std::integer_sequence<int, kD...>) { ((a = Shifted<(1 << kD)>(a, kD)), ...); }
    (std::make_integer_sequence<int, kDoublings>{});
    const Pair prev = before[kDoublings];
    before[kDoublings] = a;
    a = Op<kErode>(a, (a << rem) | (WordBefore(prev, a) >> (64 - rem)));
    const Pair out = (last >> r) | (WordBefore(last, a) << (64 - r));
    last = a;
    return out;
  }

  template <int kS>
  inline Pair Shifted(Pair a, int d) {
    const Pair prev = before[d];
    before[d] = a;
    return Op<kErode>(a, ShiftIn<kS>(WordBefore(prev, a), a));
  }
};

}  // namespace

// The planes keep rows of whole pairs (an odd last word is padded) so every load and store of the
// two passes is a pair.
size_t Morphology::BytesNeeded(int width, int height) {
  const size_t pair_words = 2 * static_cast<size_t>((BitImage::WordsPerRow(width) + 1) / 2);
  const size_t words = BitImage::WordsPerRow(width);
  const size_t rows = static_cast<size_t>(height);
  return Arena::Need<uint64_t>(words * rows) +
         2 * Arena::Need<uint64_t>(pair_words * (rows + kMaxK)) + Arena::Need<uint64_t>(pair_words);
}

InitError Morphology::Init(int width, int height, Arena& arena) {
  if (width <= 0 || height <= 0 || width > kMaxWidth || height > kMaxHeight) {
    return InitError::kBadSize;
  }
  width_ = width;
  height_ = height;
  words_ = BitImage::WordsPerRow(width);
  pair_words_ = 2 * ((words_ + 1) / 2);
  const size_t plane = static_cast<size_t>(words_) * height;
  const size_t padded = static_cast<size_t>(pair_words_) * (height + kMaxK);
  opened_ = arena.Take<uint64_t>(plane);
  rows_ = arena.Take<uint64_t>(padded);
  prefix_ = arena.Take<uint64_t>(padded);
  fill_row_ = arena.Take<uint64_t>(static_cast<size_t>(pair_words_));
  return arena.failed() ? InitError::kArenaTooSmall : InitError::kNone;
}

template <bool kErode, int kDoublings, int kWords>
FS_VECTOR_CLONES void Morphology::RowsAndPrefix(const BitImage& in, int k) {
  // Rows of the image padded with r rows of `fill` above and below (padded row i is image row
  // i - r). Each row goes through the row pass into rows_, and the van Herk / Gil-Werman prefix
  // runs down the columns (restarting every k padded rows) go into prefix_ in the same sweep.
  const uint64_t fill = kErode ? kOnes : 0;
  const uint64_t last_mask = LastWordMask(width_);
  const int n = kWords > 0 ? kWords : words_;  // a constant for the reference width
  const int pairs = (n + 1) / 2;
  const int stride = 2 * pairs;  // pair_words_
  const int r = k / 2;
  const int rem = k - (1 << kDoublings);
  const int padded = height_ + 2 * r;
  uint64_t* fill_row = fill_row_.data();
  for (int w = 0; w < stride; ++w) fill_row[w] = fill;
  const Pair fill2 = Splat(fill);
  for (int i = 0, phase = 0; i < padded; ++i, phase = phase + 1 == k ? 0 : phase + 1) {
    uint64_t* row = rows_.data() + static_cast<ptrdiff_t>(i) * stride;
    uint64_t* prefix = prefix_.data() + static_cast<ptrdiff_t>(i) * stride;
    const uint64_t* above = phase == 0 ? fill_row : prefix - stride;
    const int y = i - r;
    if (y < 0 || y >= height_) {
      for (int j = 0; j < pairs; ++j) {
        StorePair(row + 2 * j, fill2);
        StorePair(prefix + 2 * j, LoadPair(above + 2 * j));  // op(above, fill) = above
      }
      continue;
    }
    const uint64_t* src = in.Row(y);
    // The last pair: its last pixel word's bits past the width, and a missing second word, are
    // fill.
    const uint64_t tail = (src[n - 1] & last_mask) | (fill & ~last_mask);
    const Pair last_pair = n % 2 == 0 ? Pair{src[n - 2], tail} : Pair{tail, fill};
    RowStream<kErode, kDoublings> stream(fill, rem, r);
    const auto emit = [&](int j, Pair v) {
      StorePair(row + 2 * j, v);
      StorePair(prefix + 2 * j, Op<kErode>(LoadPair(above + 2 * j), v));
    };
    if (pairs > 1) {
      (void)stream.Step(LoadPair(src));  // its result is the pair left of the row
      for (int j = 1; j + 1 < pairs; ++j) emit(j - 1, stream.Step(LoadPair(src + 2 * j)));
      emit(pairs - 2, stream.Step(last_pair));
    } else {
      (void)stream.Step(last_pair);
    }
    emit(pairs - 1, stream.Step(fill2));
  }
}

namespace {

// Up kPairs columns of pairs at once (their loads and stores pair up): the suffix runs (ending
// every k padded rows) in registers, and any k consecutive padded rows y .. y + k - 1 are one
// suffix (from y) op one prefix (to y + k - 1; `prefix` points k - 1 rows down). kHalf: one
// column of a single word, the odd last one.
template <bool kErode, int kPairs, bool kHalf>
inline void ColumnSweep(const uint64_t* rows, const uint64_t* prefix, int stride, uint64_t* dst,
                        int out_stride, int height, int padded, int k, uint64_t fill) {
  for (int b0 = (padded - 1) / k * k, b1 = padded; b0 >= 0; b1 = b0, b0 -= k) {
    Pair s[kPairs];
    for (Pair& v : s) v = Splat(fill);
    int i = b1 - 1;
    for (; i >= height && i >= b0; --i) {  // border rows: no output of their own
      for (int p = 0; p < kPairs; ++p) s[p] = Op<kErode>(s[p], LoadPair(rows + i * stride + 2 * p));
    }
    for (; i >= b0; --i) {
      for (int p = 0; p < kPairs; ++p) {
        s[p] = Op<kErode>(s[p], LoadPair(rows + i * stride + 2 * p));
        const Pair v = Op<kErode>(s[p], LoadPair(prefix + i * stride + 2 * p));
        if constexpr (kHalf) {
          dst[i * out_stride] = v[0];
        } else {
          StorePair(dst + i * out_stride + 2 * p, v);
        }
      }
    }
  }
}

}  // namespace

template <bool kErode, int kWords>
FS_VECTOR_CLONES void Morphology::SuffixAndCombine(const BitImage& out, int k) {
  const uint64_t fill = kErode ? kOnes : 0;
  const int n = kWords > 0 ? kWords : words_;
  const int stride = 2 * ((n + 1) / 2);  // pair_words_
  const int padded = height_ + 2 * (k / 2);
  const uint64_t* rows = rows_.data();
  const uint64_t* prefix = prefix_.data() + static_cast<ptrdiff_t>(k - 1) * stride;
  const int out_stride = out.words_per_row;
  int w = 0;
  for (; w + 4 <= n; w += 4) {
    ColumnSweep<kErode, 2, false>(rows + w, prefix + w, stride, out.words + w, out_stride, height_,
                                  padded, k, fill);
  }
  if (w + 2 <= n) {
    ColumnSweep<kErode, 1, false>(rows + w, prefix + w, stride, out.words + w, out_stride, height_,
                                  padded, k, fill);
    w += 2;
  }
  if (w < n) {
    ColumnSweep<kErode, 1, true>(rows + w, prefix + w, stride, out.words + w, out_stride, height_,
                                 padded, k, fill);
  }
  // The row pass let the bits past the width take part (fill, or spread into by a dilation).
  const uint64_t last_mask = LastWordMask(width_);
  if (last_mask != kOnes) {
    for (int y = 0; y < height_; ++y) out.Row(y)[n - 1] &= last_mask;
  }
}

template <bool kErode>
FS_VECTOR_CLONES void Morphology::Apply3(const BitImage& in, const BitImage& out) {
  // Rows: h(x) = op(in(x - 1), in(x), in(x + 1)) into rows_, whole pairs a row; pixels outside
  // the row (the padding bits of the last word too) are `fill`. Then columns: out(y) =
  // op(h(y - 1), h(y), h(y + 1)), `fill` above and below. Each row is first copied between
  // words of `fill`, so the words before and after each pair are plain unaligned loads and the
  // loop has no branch. (The tracker's thin parts take OrOpen3OfAnd below.)
  const uint64_t fill = kErode ? kOnes : 0;
  const uint64_t last_mask = LastWordMask(width_);
  const int n = words_;
  const int stride = pair_words_;
  uint64_t* h = rows_.data();
  uint64_t* fill_row = fill_row_.data();
  for (int w = 0; w < pair_words_; ++w) fill_row[w] = fill;
  // padded[1 + w] is word w of the row; padded[0] and the words from padded[1 + n] on are fill.
  uint64_t padded[BitImage::WordsPerRow(kMaxWidth) + 4];
  for (uint64_t& w : padded) w = fill;
  for (int y = 0; y < height_; ++y) {
    const uint64_t* src = in.Row(y);
    // A copy by pairs (a memcpy of a run-time size is a call, checked under _FORTIFY_SOURCE).
    int c = 0;
    for (; c + 2 <= n - 1; c += 2) StorePair(padded + 1 + c, LoadPair(src + c));
    if (c < n - 1) padded[1 + c] = src[c];
    padded[n] = (src[n - 1] & last_mask) | (fill & ~last_mask);
    uint64_t* dst = h + static_cast<ptrdiff_t>(y) * stride;
    for (int w = 0; w < stride; w += 2) {
      const Pair cur = LoadPair(padded + 1 + w);
      const Pair left = ShiftIn<1>(LoadPair(padded + w), cur);  // in(x - 1) at x
      const Pair right = (cur >> 1) | (LoadPair(padded + 2 + w) << 63);  // in(x + 1) at x
      StorePair(dst + w, Op<kErode>(Op<kErode>(cur, left), right));
    }
  }
  for (int y = 0; y < height_; ++y) {
    const uint64_t* mid = h + static_cast<ptrdiff_t>(y) * stride;
    const uint64_t* up = y > 0 ? mid - stride : fill_row;
    const uint64_t* down = y + 1 < height_ ? mid + stride : fill_row;
    uint64_t* dst = out.Row(y);
    int w = 0;
    for (; w + 2 <= n; w += 2) {
      StorePair(dst + w, Op<kErode>(Op<kErode>(LoadPair(up + w), LoadPair(mid + w)),
                                    LoadPair(down + w)));
    }
    if (w < n) dst[w] = Op<kErode>(Op<kErode>(up[w], mid[w]), down[w]);
    dst[n - 1] &= last_mask;
  }
}

namespace {

// One row of a 3 x 3 operation: dst(x) = op(row(x - 1), row(x), row(x + 1)) for the pairs of
// words of dst (`pairs` of them), where padded[1 + w] is word w of the row and the words around it
// are the fill.
template <bool kErode>
inline void RowOp3(const uint64_t* padded, uint64_t* dst, int pairs) {
  for (int w = 0; w < 2 * pairs; w += 2) {
    const Pair cur = LoadPair(padded + 1 + w);
    const Pair left = ShiftIn<1>(LoadPair(padded + w), cur);           // row(x - 1) at x
    const Pair right = (cur >> 1) | (LoadPair(padded + 2 + w) << 63);  // row(x + 1) at x
    StorePair(dst + w, Op<kErode>(Op<kErode>(cur, left), right));
  }
}

}  // namespace

template <int kCount, int kWords>
FS_VECTOR_CLONES void Morphology::OrOpen3OfAndOf(const uint64_t* const* planes,
                                                  const BitImage& out) {
  // Row by row, each stage two rows behind the one before it: the AND of the planes (a), the
  // erosion's row pass (3 rows kept, in rows_), its column pass (e, one row behind), the
  // dilation's row pass (3 rows kept, in prefix_), and its column pass ORed into `out` (two rows
  // behind). Border rules as Apply3: outside the image the erosion's fill is ones and the
  // dilation's zero, and the padding bits past the width are cleared after each column pass.
  constexpr int kMaxWords = BitImage::WordsPerRow(kMaxWidth);
  const uint64_t last_mask = LastWordMask(width_);
  const int n = kWords > 0 ? kWords : words_;
  const int pairs = (n + 1) / 2;
  const int stride = out.words_per_row;
  const int height = height_;
  // a and e between words of fill (ones before the erosion, zeros before the dilation).
  uint64_t a[kMaxWords + 4];
  uint64_t e[kMaxWords + 4];
  uint64_t ones[kMaxWords + 2];
  uint64_t zeros[kMaxWords + 2];
  for (uint64_t& w : a) w = kOnes;
  for (uint64_t& w : e) w = 0;
  for (uint64_t& w : ones) w = kOnes;
  for (uint64_t& w : zeros) w = 0;
  // The row passes' last three rows, in turn in three slots each; rows off the image are fill.
  uint64_t* const eroded_slot[3] = {rows_.data(), rows_.data() + pair_words_,
                                    rows_.data() + 2 * pair_words_};
  uint64_t* const dilated_slot[3] = {prefix_.data(), prefix_.data() + pair_words_,
                                     prefix_.data() + 2 * pair_words_};
  const uint64_t* eroded_up = ones;  // rows y - 2 and y - 1
  const uint64_t* eroded_mid = ones;
  const uint64_t* dilated_up = zeros;  // rows y - 3 and y - 2
  const uint64_t* dilated_mid = zeros;
  int eroded_next = 0;
  int dilated_next = 0;
  for (int y = 0; y < height + 2; ++y) {
    const uint64_t* eroded_down = ones;  // row y
    if (y < height) {
      const ptrdiff_t row = static_cast<ptrdiff_t>(y) * stride;
      int w = 0;
      for (; w + 2 <= n; w += 2) {
        Pair v = LoadPair(planes[0] + row + w);
        for (int r = 1; r < kCount; ++r) v &= LoadPair(planes[r] + row + w);
        StorePair(a + 1 + w, v);
      }
      if (w < n) {
        uint64_t v = planes[0][row + w];
        for (int r = 1; r < kCount; ++r) v &= planes[r][row + w];
        a[1 + w] = v;
      }
      a[n] |= ~last_mask;  // the padding bits are fill
      uint64_t* slot = eroded_slot[eroded_next];
      eroded_next = eroded_next == 2 ? 0 : eroded_next + 1;
      RowOp3<true>(a, slot, pairs);
      eroded_down = slot;
    }
    const uint64_t* dilated_down = zeros;  // row y - 1
    if (y >= 1 && y <= height) {  // e = the erosion of row y - 1
      int w = 0;
      for (; w + 2 <= n; w += 2) {
        StorePair(e + 1 + w, LoadPair(eroded_up + w) & LoadPair(eroded_mid + w) &
                                 LoadPair(eroded_down + w));
      }
      if (w < n) e[1 + w] = eroded_up[w] & eroded_mid[w] & eroded_down[w];
      e[n] &= last_mask;
      uint64_t* slot = dilated_slot[dilated_next];
      dilated_next = dilated_next == 2 ? 0 : dilated_next + 1;
      RowOp3<false>(e, slot, pairs);
      dilated_down = slot;
    }
    if (y >= 2) {  // the dilation of row y - 2, ORed in
      uint64_t* dst = out.words + static_cast<ptrdiff_t>(y - 2) * stride;
      int w = 0;
      for (; w + 2 <= n - 1; w += 2) {
        StorePair(dst + w, LoadPair(dst + w) | LoadPair(dilated_up + w) |
                               LoadPair(dilated_mid + w) | LoadPair(dilated_down + w));
      }
      for (; w < n - 1; ++w) dst[w] |= dilated_up[w] | dilated_mid[w] | dilated_down[w];
      dst[n - 1] |= (dilated_up[n - 1] | dilated_mid[n - 1] | dilated_down[n - 1]) & last_mask;
    }
    eroded_up = eroded_mid;
    eroded_mid = eroded_down;
    dilated_up = dilated_mid;
    dilated_mid = dilated_down;
  }
}

template <int kWords>
void Morphology::OrOpen3OfAndFor(const uint64_t* const* planes, int count, const BitImage& out) {
  switch (count) {  // the count a constant in the loop: the planes' loads unrolled
    case 1: OrOpen3OfAndOf<1, kWords>(planes, out); break;
    case 2: OrOpen3OfAndOf<2, kWords>(planes, out); break;
    case 3: OrOpen3OfAndOf<3, kWords>(planes, out); break;
    case 4: OrOpen3OfAndOf<4, kWords>(planes, out); break;
    case 5: OrOpen3OfAndOf<5, kWords>(planes, out); break;
    case 6: OrOpen3OfAndOf<6, kWords>(planes, out); break;
    case 7: OrOpen3OfAndOf<7, kWords>(planes, out); break;
    default: OrOpen3OfAndOf<8, kWords>(planes, out); break;
  }
}

void Morphology::OrOpen3OfAnd(const uint64_t* const* planes, int count, const BitImage& out) {
  // 640 pixels (the reference width) are 10 words: a copy whose loops unroll (on aarch64 the
  // thin parts went from 196 k to 122 k instructions a frame with it).
  if (words_ == 10) {
    OrOpen3OfAndFor<10>(planes, count, out);
  } else {
    OrOpen3OfAndFor<0>(planes, count, out);
  }
}

template <bool kErode, int kWords>
void Morphology::ApplyRowsAndColumns(const BitImage& in, const BitImage& out, int k) {
  // The doubling steps of the row pass are shift immediates: one copy per count of them.
  switch (std::bit_width(static_cast<unsigned>(k)) - 1) {
    case 2:
      RowsAndPrefix<kErode, 2, kWords>(in, k);
      break;
    case 3:
      RowsAndPrefix<kErode, 3, kWords>(in, k);
      break;
    case 4:
      RowsAndPrefix<kErode, 4, kWords>(in, k);
      break;
    default:
      RowsAndPrefix<kErode, 5, kWords>(in, k);
      break;
  }
  SuffixAndCombine<kErode, kWords>(out, k);
}

template <bool kErode>
void Morphology::Apply(const BitImage& in, const BitImage& out, int k) {
  if (k == 1) {
    const uint64_t last_mask = LastWordMask(width_);
    for (int y = 0; y < height_; ++y) {
      for (int w = 0; w < words_; ++w) out.Row(y)[w] = in.Row(y)[w];
      out.Row(y)[words_ - 1] &= last_mask;
    }
    return;
  }
  if (k == 3) {
    Apply3<kErode>(in, out);
    return;
  }
  // 640 pixels (the reference width, 10 words) get copies whose row loops unroll.
  if (words_ == 10) {
    ApplyRowsAndColumns<kErode, 10>(in, out, k);
  } else {
    ApplyRowsAndColumns<kErode, 0>(in, out, k);
  }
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
