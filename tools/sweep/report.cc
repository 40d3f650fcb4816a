// What the sweep leaves behind: the CSV, the Markdown tables and the Fig. 4-style plot.
#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "fs/firmware/output_files.h"
#include "fs/sweep/sweep.h"
#include "png.h"

namespace fs::sweep {
namespace {

// Seed 001 §3.2 / Fig. 4 (design §8).
constexpr double kPaperNearMeanPx = 23.4;  // h = 13, k = 11, tool tip 7 cm from the camera
constexpr double kPaperFarMeanPx = 68.4;   // 10.5 cm
constexpr int kPaperSamples = 50;
// "Best" in the tables: the lowest mean among settings that find the tip this often.
constexpr double kBestMinDetectRate = 0.9;

std::string Format(const char* format, double a, double b = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, format, a, b);
  return buf;
}

// The lowest mean S among the clip's settings that detect in >= kBestMinDetectRate of the
// frames compared; nullptr when none does.
const SweepCell* Best(const SweepResult& r, size_t clip) {
  const SweepCell* best = nullptr;
  for (size_t hi = 0; hi < r.h.size(); ++hi) {
    for (size_t ki = 0; ki < r.k.size(); ++ki) {
      const SweepCell& c = r.At(clip, hi, ki);
      const bench::TipAccuracy& a = c.accuracy;
      if (a.frames == 0 || a.detected < kBestMinDetectRate * a.frames) continue;
      if (best == nullptr || a.mean_px < best->accuracy.mean_px) best = &c;
    }
  }
  return best;
}

// --- plot -----------------------------------------------------------------------------------

constexpr int kWidth = 1000;
constexpr int kHeight = 600;
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
const cv::Scalar kWhite(255, 255, 255);
const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kGrid(225, 225, 225);
const cv::Scalar kDark(60, 60, 60);
// Matplotlib's tab10, BGR.
constexpr std::array<std::array<uint8_t, 3>, 10> kPalette{{{180, 119, 31},
                                                           {14, 127, 255},
                                                           {44, 160, 44},
                                                           {40, 39, 214},
                                                           {189, 103, 148},
                                                           {75, 86, 140},
                                                           {194, 119, 227},
                                                           {127, 127, 127},
                                                           {34, 189, 188},
                                                           {207, 190, 23}}};

cv::Scalar ClipColour(size_t clip) {
  const auto& c = kPalette[clip % kPalette.size()];
  return {static_cast<double>(c[0]), static_cast<double>(c[1]), static_cast<double>(c[2])};
}

void Text(cv::Mat& img, const std::string& text, cv::Point at, double scale,
          const cv::Scalar& colour = kBlack, int thickness = 1) {
  cv::putText(img, text, at, kFont, scale, colour, thickness, cv::LINE_AA);
}

cv::Size TextSize(const std::string& text, double scale, int thickness = 1) {
  int baseline = 0;
  return cv::getTextSize(text, kFont, scale, thickness, &baseline);
}

void CentredText(cv::Mat& img, const std::string& text, int centre_x, int baseline_y, double scale,
                 const cv::Scalar& colour = kBlack, int thickness = 1) {
  const cv::Size s = TextSize(text, scale, thickness);
  Text(img, text, {centre_x - s.width / 2, baseline_y}, scale, colour, thickness);
}

// Text reading bottom to top, centred on x, its end at `bottom_y`: drawn as a mask, turned a
// quarter, then blended in so the anti-aliasing survives.
void VerticalText(cv::Mat& img, const std::string& text, int centre_x, int bottom_y, double scale,
                  const cv::Scalar& colour = kBlack) {
  int baseline = 0;
  const cv::Size s = cv::getTextSize(text, kFont, scale, 1, &baseline);
  cv::Mat mask = cv::Mat::zeros(s.height + baseline + 2, s.width + 2, CV_8U);
  cv::putText(mask, text, {1, s.height + 1}, kFont, scale, cv::Scalar(255), 1, cv::LINE_AA);
  cv::Mat turned;
  cv::rotate(mask, turned, cv::ROTATE_90_COUNTERCLOCKWISE);
  const int x0 = centre_x - turned.cols / 2;
  const int y0 = bottom_y - turned.rows;
  for (int y = 0; y < turned.rows; ++y) {
    for (int x = 0; x < turned.cols; ++x) {
      const int ix = x0 + x;
      const int iy = y0 + y;
      if (ix < 0 || iy < 0 || ix >= img.cols || iy >= img.rows) continue;
      const double a = turned.at<uint8_t>(y, x) / 255.0;
      if (a == 0) continue;
      cv::Vec3b& p = img.at<cv::Vec3b>(iy, ix);
      for (int ch = 0; ch < 3; ++ch) {
        p[ch] = cv::saturate_cast<uint8_t>(p[ch] * (1 - a) + colour[ch] * a);
      }
    }
  }
}

// A round axis maximum above `top` and its tick step (1, 2 or 5 times a power of ten).
void NiceAxis(double top, double& axis_max, double& step) {
  if (!(top > 0)) top = 1;
  const double raw = top / 5;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  step = power;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * power;
    if (step >= raw) break;
  }
  axis_max = std::ceil(top / step) * step;
}

std::string TickLabel(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, v == std::floor(v) ? "%.0f" : "%.1f", v);
  return buf;
}

// The plot's frame in pixels and its y scale: 0 at `bottom`, `axis_max` at `top`.
struct PlotArea {
  int left = 80;
  int right = kWidth - 20;
  int top = 70;
  int bottom = kHeight - 150;
  double axis_max = 0;
  double step = 0;

  int Y(double v) const {
    return bottom - static_cast<int>(std::lround(v / axis_max * (bottom - top)));
  }
};

// The frame and a round y axis above the tallest error bar.
PlotArea PlotAreaFor(const SweepResult& r) {
  PlotArea plot;
  double highest = 0;
  for (const SweepCell& c : r.cells) {
    if (c.accuracy.detected > 0) {
      highest = std::max(highest, c.accuracy.mean_px + c.accuracy.std_px);
    }
  }
  // Room for the N labels above the tallest bar.
  NiceAxis(highest * 1.08, plot.axis_max, plot.step);
  return plot;
}

// The titles, the grid with its tick labels, both axes and the y axis title.
void DrawTitlesAndAxes(cv::Mat& img, const PlotArea& p) {
  CentredText(img, "Tip error S per setting: mean +/- std, N (frames with a tip) above each bar",
              kWidth / 2, 30, 0.62, kBlack, 1);
  CentredText(img, "seed 001 Fig. 4 layout; h = stationary threshold, k = opening size", kWidth / 2,
              52, 0.45, kDark);

  // Grid and y axis.
  for (double v = 0; v <= p.axis_max + p.step / 2; v += p.step) {
    const int y = p.Y(v);
    cv::line(img, {p.left, y}, {p.right, y}, kGrid, 1);
    const std::string label = TickLabel(v);
    const cv::Size s = TextSize(label, 0.42);
    Text(img, label, {p.left - 8 - s.width, y + s.height / 2}, 0.42, kDark);
  }
  cv::line(img, {p.left, p.top}, {p.left, p.bottom}, kBlack, 1);
  cv::line(img, {p.left, p.bottom}, {p.right, p.bottom}, kBlack, 1);
  VerticalText(img, "mean tip error S (px)", 22, (p.top + p.bottom) / 2 + 80, 0.5);
}

// Groups: one per (h, k), h-major, a wider gap where h changes; one bar per clip with its
// error bar and N above it (N=0: no bar, only the label). Then the x axis title.
void DrawBars(cv::Mat& img, const PlotArea& p, const SweepResult& r) {
  const size_t clips = r.clips.size();
  const size_t settings = r.h.size() * r.k.size();
  const double group_gap = 14;
  const double h_gap = 14;
  const double span = (p.right - p.left) - group_gap * static_cast<double>(settings) -
                      h_gap * static_cast<double>(r.h.size() - 1);
  const double group_width = settings > 0 ? span / static_cast<double>(settings) : 0;
  const double bar_width = clips > 0 ? group_width / static_cast<double>(clips) : 0;
  for (size_t hi = 0; hi < r.h.size(); ++hi) {
    for (size_t ki = 0; ki < r.k.size(); ++ki) {
      const size_t g = hi * r.k.size() + ki;
      const double gx = p.left + group_gap / 2 +
                        static_cast<double>(g) * (group_width + group_gap) +
                        static_cast<double>(hi) * h_gap;
      const int centre = static_cast<int>(std::lround(gx + group_width / 2));
      CentredText(img, "h=" + std::to_string(r.h[hi]), centre, p.bottom + 20, 0.45);
      CentredText(img, "k=" + std::to_string(r.k[ki]), centre, p.bottom + 38, 0.45);
      for (size_t c = 0; c < clips; ++c) {
        const bench::TipAccuracy& a = r.At(c, hi, ki).accuracy;
        const int x0 = static_cast<int>(std::lround(gx + static_cast<double>(c) * bar_width));
        const int x1 = static_cast<int>(std::lround(gx + static_cast<double>(c + 1) * bar_width));
        const int mid = (x0 + x1) / 2;
        if (a.detected == 0) {
          VerticalText(img, "N=0", mid, p.bottom - 4, 0.36, ClipColour(c));
          continue;
        }
        const int y_mean = p.Y(a.mean_px);
        cv::rectangle(img, {x0 + 1, y_mean}, {x1 - 1, p.bottom - 1}, ClipColour(c), cv::FILLED);
        const int y_hi = p.Y(a.mean_px + a.std_px);
        const int y_lo = p.Y(std::max(0.0, a.mean_px - a.std_px));
        const int cap = std::max(2, (x1 - x0) / 4);
        cv::line(img, {mid, y_hi}, {mid, y_lo}, kBlack, 1);
        cv::line(img, {mid - cap, y_hi}, {mid + cap, y_hi}, kBlack, 1);
        cv::line(img, {mid - cap, y_lo}, {mid + cap, y_lo}, kBlack, 1);
        VerticalText(img, std::to_string(a.detected), mid, std::min(y_hi, y_mean) - 4, 0.36, kDark);
      }
    }
  }
  CentredText(img, "setting (h, k)", (p.left + p.right) / 2, p.bottom + 62, 0.5);
}

// Legend: a swatch and the clip's name, wrapped in rows under the axis title.
void DrawLegend(cv::Mat& img, const PlotArea& p, const SweepResult& r) {
  int x = p.left;
  int y = p.bottom + 92;
  for (size_t c = 0; c < r.clips.size(); ++c) {
    const cv::Size s = TextSize(r.clips[c], 0.45);
    const int item = 18 + 6 + s.width + 24;
    if (x + item > p.right && x > p.left) {
      x = p.left;
      y += 24;
    }
    cv::rectangle(img, {x, y - 12}, {x + 18, y + 2}, ClipColour(c), cv::FILLED);
    Text(img, r.clips[c], {x + 24, y}, 0.45);
    x += item;
  }
}

}  // namespace

Status WriteSweepCsv(const std::string& path, const SweepResult& r) {
  std::string text = "clip,h,k,frames,detections,mean_px,std_px,median_px,cues_judged,wrong_cues\n";
  char line[256];
  for (const SweepCell& c : r.cells) {
    const bench::TipAccuracy& a = c.accuracy;
    std::snprintf(line, sizeof line, "%s,%d,%d,%d,%d,%.2f,%.2f,%.2f,%d,%d\n",
                  r.clips[static_cast<size_t>(c.clip)].c_str(), c.h, c.k, a.frames, a.detected,
                  a.mean_px, a.std_px, a.median_px, c.cues.judged, c.cues.wrong);
    text += line;
  }
  return firmware::WriteText(path, text);
}

Status WriteSweepMarkdown(const std::string& path, const SweepResult& r) {
  std::string md = "# Tool-tip parameter sweep (seed 001 §2.2.1, Fig. 4)\n\n";
  md +=
      "Tip error S (pixels) between the tip the bench reports and the clip's ground truth, per "
      "stationary threshold h (rows) and opening size k (columns): mean ± standard deviation "
      "over the frames with a tip, and in brackets N, the number of those frames. Frames "
      "compared: every frame with a true tip after the mean window has filled; a held tip "
      "counts as a detection. Made by `fingersight sweep`; the numbers are also in "
      "`sweep.csv`, the plot in `sweep.png`.\n\n";
  char paper[512];
  std::snprintf(paper, sizeof paper,
                "The paper (seed 001 §3.2, Fig. 4), on two 10 s recordings at two holding "
                "postures (tool tip 7 cm and 10.5 cm from the camera), %d samples each: h = 13, "
                "k = 11 gave the lowest mean S, %.1f px and %.1f px, with %d/%d detections at "
                "both postures; h = 1 gave no detection (N = 0) at any k.\n\n",
                kPaperSamples, kPaperNearMeanPx, kPaperFarMeanPx, kPaperSamples, kPaperSamples);
  md += paper;
  if (!r.sets.empty()) {
    md += "Settings applied to every run:";
    for (const std::string& s : r.sets) md += " `" + s + "`";
    md += "\n\n";
  }
  for (size_t clip = 0; clip < r.clips.size(); ++clip) {
    const int frames = r.cells.empty() ? 0 : r.At(clip, 0, 0).accuracy.frames;
    md += "## " + r.clips[clip] + " (" + std::to_string(frames) + " frames compared)\n\n";
    md += "| h \\ k |";
    for (int k : r.k) md += " " + std::to_string(k) + " |";
    md += "\n|---|";
    for (size_t i = 0; i < r.k.size(); ++i) md += "---|";
    md += "\n";
    for (size_t hi = 0; hi < r.h.size(); ++hi) {
      md += "| " + std::to_string(r.h[hi]) + " |";
      for (size_t ki = 0; ki < r.k.size(); ++ki) {
        const bench::TipAccuracy& a = r.At(clip, hi, ki).accuracy;
        if (a.detected == 0) {
          md += " — (0) |";
        } else {
          md += Format(" %.1f ± %.1f", a.mean_px, a.std_px) + " (" + std::to_string(a.detected) +
                ") |";
        }
      }
      md += "\n";
    }
    const SweepCell* best = Best(r, clip);
    if (best != nullptr) {
      md += Format(
                "\nBest (lowest mean S among settings detecting in at least %.0f %% of the "
                "frames): ",
                100 * kBestMinDetectRate) +
            "h = " + std::to_string(best->h) + ", k = " + std::to_string(best->k) +
            Format(", %.1f ± %.1f px", best->accuracy.mean_px, best->accuracy.std_px) + " (" +
            std::to_string(best->accuracy.detected) + "/" + std::to_string(best->accuracy.frames) +
            ").\n\n";
    } else {
      md += Format("\nNo setting detects the tip in %.0f %% of the frames.\n\n",
                   100 * kBestMinDetectRate);
    }
  }
  return firmware::WriteText(path, md);
}

Status WriteSweepPlot(const std::string& path, const SweepResult& r) {
  cv::Mat img(kHeight, kWidth, CV_8UC3, kWhite);
  const PlotArea plot = PlotAreaFor(r);
  DrawTitlesAndAxes(img, plot);
  DrawBars(img, plot, r);
  DrawLegend(img, plot, r);
  return WritePng(path, img);
}

}  // namespace fs::sweep
