// Connected components of a packed binary image, 8-connectivity, by runs (design §2 steps 4-5).
//
// A row's foreground is a handful of runs after the opening, so labelling works on runs, not
// pixels: runs are found 64 pixels at a time, joined to overlapping runs of the row above with
// union-find, and areas and boxes summed per root. Components are numbered in raster order of
// their first pixel, as cv::connectedComponents numbers them; ties in area go to the earlier one.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "fs/base/ring.h"
#include "fs/vision/image.h"
#include "fs/vision/status.h"

namespace fs::vision {

struct Blob {
  int area = 0;  // pixels; 0 when the image has no foreground
  Box box;
  int root = -1;  // run index that names the component (for Tip and Render)
};

// The wearer's hand, fs::Hand (base/ring.h): its corner is where the tool comes from.

class Components {
 public:
  static size_t BytesNeeded(int width, int height);
  [[nodiscard]] InitError Init(int width, int height, Arena& arena);

  // Labels `image` and returns its largest component.
  Blob Largest(const BitImage& image);

  // The pixel of `blob` farthest from the tool's origin: Euclidean from the bottom-right corner
  // for a right hand, bottom-left for a left hand; for Entry::kBottom, the highest pixel (the
  // one nearest the centre column among them), since a tool entering from the bottom centre
  // points up and its base may be as wide as the view. The first such pixel in raster order
  // wins a tie. Returns {-1, -1} for an empty blob. Valid until the next
  // Largest().
  Point FarthestFromCorner(const Blob& blob, ToolOrigin origin) const;

  // Writes 1 on the blob's pixels and 0 elsewhere into `out` (drawing and tests).
  void Render(const Blob& blob, const MutableImageView& out) const;

  // The largest component of the last Largest() that is anchored at the hand: it touches the
  // hand-side half of the bottom row, or the hand-side column in the lower half of the frame (a
  // hand-held tool enters the view from the hand's corner); for Entry::kBottom, the middle half
  // of the bottom row. area 0 when none is.
  Blob LargestAnchored(ToolOrigin origin) const;

  // Tip of a tool whose thin neck the opening cut (design §2 step 5, extended): starting from
  // `tool`, components of at least min_area whose box lies within gap_px of the current tip,
  // whose centre lies ahead of the tip along the line from the hand corner, and that reach
  // farther from the corner are joined (up to kMaxJoined); the tip is the farthest pixel of the
  // union. gap_px = 0 gives FarthestFromCorner(tool).
  // `joined` (optional) receives the components of the union.
  static constexpr int kMaxJoined = 4;
  struct Joined {
    int roots[kMaxJoined] = {};
    int count = 0;
  };
  Point FarthestAcrossGaps(const Blob& tool, ToolOrigin origin, int gap_px, int min_area,
                           Joined* joined = nullptr) const;

  // Evidence that a blob is a thing with an outline, not a plain region that merely did not
  // change: of its run ends away from the left and right edges of the image, how many sit on an
  // edge of `luma` (|outside - inside| >= min_step, two pixels out against one pixel in). A
  // held tool's outline is its silhouette; a plain patch of the world that joined the blob ends
  // inside the patch, where the image is flat. A run end on a pixel of `outline` (when given:
  // the tracker's persistent edges, an outline that stayed put for frames) counts as on edge.
  struct EdgeSupport {
    int ends = 0;
    int on_edge = 0;
    double fraction() const { return ends > 0 ? static_cast<double>(on_edge) / ends : 0.0; }
  };
  EdgeSupport EdgeSupportOf(const Blob& blob, ImageView luma, int min_step,
                            const BitImage* outline = nullptr) const;
  // The same over the runs of the `joined` components within `radius` (a square) of `at`: is
  // the tip itself on an outline? A tool's end is its silhouette; a plain region that carried
  // the tip away ends in flat image.
  EdgeSupport EdgeSupportNear(const Joined& joined, Point at, int radius, ImageView luma,
                              int min_step, const BitImage* outline = nullptr) const;
  // Of the same run ends, how many `on_edge(x, y)` says are on an outline (the tracker asks
  // whether an end was an edge on each of the last few frames).
  template <class OnEdge>
  EdgeSupport EndsNear(const Joined& joined, Point at, int radius, OnEdge&& on_edge) const {
    EdgeSupport e;
    ForEachRunNear(joined, at, radius, [&](const Run& run) {
      ForEachEnd(run, [&](int x, int, int) {
        ++e.ends;
        e.on_edge += on_edge(x, int{run.y});
      });
    });
    return e;
  }

  // A component of the last Largest() with its first moments: the target's pieces.
  struct Piece {
    int area = 0;
    Box box;
    int root = -1;
    int64_t sum_x = 0;  // sum of x over its pixels
    int64_t sum_y = 0;
  };
  // The components of at least min_area pixels, largest first (a tie keeps raster order), at
  // most out.size() of them, with their moments. Returns how many were written.
  int Pieces(int min_area, std::span<Piece> out) const;

  // How many pixels of component `root` are set in `mask`, where this image's pixel (x, y) is
  // the mask's (scale * x, scale * y): scale 2 reads a full-frame mask from the chroma grid.
  int OverlapOf(int root, const BitImage& mask, int scale) const;

  // f(x0, x1, y) for each run (inclusive ends) of component `root`, top to bottom.
  template <class F>
  void ForEachRun(int root, F&& f) const {
    for (int i = root; i >= 0 && i < run_count_; ++i) {  // a component's runs start at its root
      if (parent_[i] == root) f(int{runs_[i].x0}, int{runs_[i].x1}, int{runs_[i].y});
    }
  }

  // How far pixel (x, y) reaches from the origin; larger is farther. From a corner, the
  // squared distance in quarter pixels; from the bottom centre, the height above the bottom
  // row, ties to the pixel nearest the centre column.
  int64_t Reach(int x, int y, ToolOrigin origin) const;
  // Whether a step (dx, dy) from `tip` goes on along the tool, away from the hand: forward and
  // within the angle whose cos^2 is min_cos2 of the line from the origin through `tip`.
  bool Ahead(Point tip, double dx, double dy, ToolOrigin origin, double min_cos2) const;

  int run_count() const { return run_count_; }
  int component_count() const { return component_count_; }

 private:
  struct Run {
    int16_t x0;  // first pixel
    int16_t x1;  // last pixel (inclusive)
    int16_t y;
  };
  int Find(int i);
  void Union(int a, int b);
  // f(run) for the runs of the `joined` components within `radius` (a square) of `at`.
  template <class F>
  void ForEachRunNear(const Joined& joined, Point at, int radius, F&& f) const {
    if (joined.count == 0) return;
    int first = joined.roots[0];
    for (int r = 1; r < joined.count; ++r) first = std::min(first, joined.roots[r]);
    for (int i = first; i < run_count_; ++i) {
      const Run& run = runs_[i];
      if (std::abs(run.y - at.y) > radius || run.x1 < at.x - radius || run.x0 > at.x + radius) {
        continue;
      }
      bool member = false;
      for (int r = 0; r < joined.count; ++r) member |= joined.roots[r] == parent_[i];
      if (member) f(run);
    }
  }
  // f(end, outside, inside) for the run's two ends away from the image's left and right edges:
  // the end pixel, the pixel two beyond it and the one just inside (the step across the border).
  template <class F>
  void ForEachEnd(const Run& run, F&& f) const {
    if (run.x0 >= 2 && run.x0 + 1 < width_) f(int{run.x0}, run.x0 - 2, run.x0 + 1);
    if (run.x1 + 2 < width_ && run.x1 >= 1) f(int{run.x1}, run.x1 + 2, run.x1 - 1);
  }
  // Adds the run's two ends (those away from the image's left and right edges) to `e`.
  void CountEnds(const Run& run, ImageView luma, int min_step, const BitImage* outline,
                 EdgeSupport& e) const;
  // Farthest pixel from the origin over the components named by roots[0..count), by Reach().
  Point FarthestOf(const int* roots, int count, ToolOrigin origin, int64_t* reach) const;

  enum AnchorBits : uint8_t {
    kBottomLeftHalf = 1,
    kBottomRightHalf = 2,
    kLowerLeft = 4,      // the left column, lower half
    kLowerRight = 8,     // the right column, lower half
    kBottomMiddle = 16,  // the middle half of the bottom row
  };

  int width_ = 0;
  int height_ = 0;
  int run_count_ = 0;
  int component_count_ = 0;
  std::span<Run> runs_;
  std::span<int32_t> parent_;
  std::span<int32_t> area_;
  std::span<Box> box_;
  std::span<uint8_t> anchor_;     // AnchorBits per root
  std::span<int32_t> row_start_;  // height_ + 1 entries: runs of row y are [row_start_[y], [y+1])
};

}  // namespace fs::vision
