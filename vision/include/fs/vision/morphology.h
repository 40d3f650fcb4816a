// Binary erosion, dilation and opening with a k x k square on packed bit images (design §2 step 3).
//
// Border rule (the same as OpenCV's default for erode/dilate): pixels outside the image never
// constrain the result. Erosion treats them as foreground (1), dilation as background (0), so an
// opening here equals cv::morphologyEx(MORPH_OPEN, getStructuringElement(MORPH_RECT, {k, k})).
//
// Cost: the square is separable. Along a row, 64 pixels sit in one word and the k-wide window is
// built by doubling (floor(log2 k) + 1 word shifts, at most 6 for k <= 63, on 128 pixels at a
// time), in the same sweep as the van Herk / Gil-Werman prefix runs down the columns; one more
// sweep up the columns does the suffix runs and combines them, 3 word operations per 64 pixels
// for any k. Measured flat in k by the benchmarks (fs_vision_bench, BM_Open).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "fs/vision/image.h"
#include "fs/vision/status.h"

namespace fs::vision {

class Morphology {
 public:
  static constexpr int kMaxK = 63;

  static size_t BytesNeeded(int width, int height);
  [[nodiscard]] InitError Init(int width, int height, Arena& arena);

  // k odd, 1 <= k <= kMaxK; `out` must not alias `in` (Open needs a scratch of its own).
  void Erode(const BitImage& in, const BitImage& out, int k);
  void Dilate(const BitImage& in, const BitImage& out, int k);
  void Open(const BitImage& in, const BitImage& out, int k);

  // out |= Open(planes[0] & ... & planes[count - 1], 3) in one streaming pass (the tracker's thin
  // parts, count 1..8): the planes are images of this size with `out`'s row stride. The same
  // bits as an AND into a scratch image, Open(scratch, thin, 3) and out |= thin.
  void OrOpen3OfAnd(const uint64_t* const* planes, int count, const BitImage& out);

  static bool ValidK(int k) { return k >= 1 && k <= kMaxK && (k & 1) == 1; }

 private:
  template <bool kErode>
  void Apply(const BitImage& in, const BitImage& out, int k);
  // k >= 5: the row pass and the prefix runs down into rows_ and prefix_, then the suffix runs
  // up each column and the combination into `out`.
  // kWords: the words of a row when known at compile time (0: words_), so that the row loops
  // unroll for the reference width.
  template <bool kErode, int kWords>
  void ApplyRowsAndColumns(const BitImage& in, const BitImage& out, int k);
  template <bool kErode, int kDoublings, int kWords>
  void RowsAndPrefix(const BitImage& in, int k);
  template <bool kErode, int kWords>
  void SuffixAndCombine(const BitImage& out, int k);
  // k = 3 in one pass each way with neighbour shifts, a pair of words a step, the row pass into
  // rows_ (the tracker's thin-part opening).
  template <bool kErode>
  void Apply3(const BitImage& in, const BitImage& out);
  // kWords as above.
  template <int kCount, int kWords>
  void OrOpen3OfAndOf(const uint64_t* const* planes, const BitImage& out);
  template <int kWords>
  void OrOpen3OfAndFor(const uint64_t* const* planes, int count, const BitImage& out);

  int width_ = 0;
  int height_ = 0;
  int words_ = 0;
  int pair_words_ = 0;            // words_ rounded up to even: the planes' row stride
  std::span<uint64_t> opened_;    // erosion result inside Open()
  std::span<uint64_t> rows_;      // row pass of the image padded with r border rows each side
                                  // (k = 3: of the image, unpadded)
  std::span<uint64_t> prefix_;    // van Herk prefix runs over the same rows
  std::span<uint64_t> fill_row_;  // what a prefix run restarts from; k = 3: the rows off the image
};

}  // namespace fs::vision
