// What the sweep leaves behind: the CSV, the Markdown tables and the Fig. 4-style plot.
#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "fs/firmware/output_files.h"
#include "fs/firmware/summary.h"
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
//
// One drawing, two files: the drawing calls go to a Canvas, which either paints the PNG's pixels
// (OpenCV) or writes the same shapes as SVG elements (scalable, selectable text, small). Text is
// laid out with OpenCV's Hershey metrics for both, so the two match.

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

// Half way to white: the box's fill, so the median line and the mean dot stay visible on it.
cv::Scalar Light(const cv::Scalar& c) {
  return {(c[0] + 255) / 2, (c[1] + 255) / 2, (c[2] + 255) / 2};
}

cv::Size TextSize(const std::string& text, double scale, int thickness = 1) {
  int baseline = 0;
  return cv::getTextSize(text, kFont, scale, thickness, &baseline);
}

class Canvas {
 public:
  virtual ~Canvas() = default;
  virtual void Line(cv::Point a, cv::Point b, const cv::Scalar& colour, int thickness) = 0;
  // Filled when `thickness` is cv::FILLED, else outlined.
  virtual void Rect(cv::Point a, cv::Point b, const cv::Scalar& colour, int thickness) = 0;
  virtual void Dot(cv::Point centre, int radius, const cv::Scalar& colour) = 0;
  // `at`: the left end of the baseline.
  virtual void Text(const std::string& text, cv::Point at, double scale, const cv::Scalar& colour,
                    int thickness) = 0;
  // Reading bottom to top, centred on x, its end at `bottom_y`.
  virtual void VerticalText(const std::string& text, int centre_x, int bottom_y, double scale,
                            const cv::Scalar& colour) = 0;

  void CentredText(const std::string& text, int centre_x, int baseline_y, double scale,
                   const cv::Scalar& colour = kBlack, int thickness = 1) {
    const cv::Size s = TextSize(text, scale, thickness);
    Text(text, {centre_x - s.width / 2, baseline_y}, scale, colour, thickness);
  }
};

class PngCanvas final : public Canvas {
 public:
  PngCanvas() : img_(kHeight, kWidth, CV_8UC3, kWhite) {}
  const cv::Mat& image() const { return img_; }

  void Line(cv::Point a, cv::Point b, const cv::Scalar& colour, int thickness) override {
    cv::line(img_, a, b, colour, thickness);
  }
  void Rect(cv::Point a, cv::Point b, const cv::Scalar& colour, int thickness) override {
    cv::rectangle(img_, a, b, colour, thickness);
  }
  void Dot(cv::Point centre, int radius, const cv::Scalar& colour) override {
    cv::circle(img_, centre, radius, colour, cv::FILLED, cv::LINE_AA);
  }
  void Text(const std::string& text, cv::Point at, double scale, const cv::Scalar& colour,
            int thickness) override {
    cv::putText(img_, text, at, kFont, scale, colour, thickness, cv::LINE_AA);
  }
  // Drawn as a mask, turned a quarter, then blended in so the anti-aliasing survives.
  void VerticalText(const std::string& text, int centre_x, int bottom_y, double scale,
                    const cv::Scalar& colour) override {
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
        if (ix < 0 || iy < 0 || ix >= img_.cols || iy >= img_.rows) continue;
        const double a = turned.at<uint8_t>(y, x) / 255.0;
        if (a == 0) continue;
        cv::Vec3b& p = img_.at<cv::Vec3b>(iy, ix);
        for (int ch = 0; ch < 3; ++ch) {
          p[ch] = cv::saturate_cast<uint8_t>(p[ch] * (1 - a) + colour[ch] * a);
        }
      }
    }
  }

 private:
  cv::Mat img_;
};

class SvgCanvas final : public Canvas {
 public:
  SvgCanvas() {
    text_ = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(kWidth) +
            "\" height=\"" + std::to_string(kHeight) + "\" viewBox=\"0 0 " +
            std::to_string(kWidth) + " " + std::to_string(kHeight) +
            "\" font-family=\"Helvetica, Arial, sans-serif\">\n<rect width=\"100%\" "
            "height=\"100%\" fill=\"#ffffff\"/>\n";
  }
  std::string Finish() const { return text_ + "</svg>\n"; }

  void Line(cv::Point a, cv::Point b, const cv::Scalar& colour, int thickness) override {
    text_ += "<line x1=\"" + std::to_string(a.x) + "\" y1=\"" + std::to_string(a.y) + "\" x2=\"" +
             std::to_string(b.x) + "\" y2=\"" + std::to_string(b.y) + "\" stroke=\"" + Hex(colour) +
             "\" stroke-width=\"" + std::to_string(thickness) + "\"/>\n";
  }
  void Rect(cv::Point a, cv::Point b, const cv::Scalar& colour, int thickness) override {
    const int x = std::min(a.x, b.x);
    const int y = std::min(a.y, b.y);
    text_ += "<rect x=\"" + std::to_string(x) + "\" y=\"" + std::to_string(y) + "\" width=\"" +
             std::to_string(std::abs(b.x - a.x)) + "\" height=\"" +
             std::to_string(std::abs(b.y - a.y)) + "\" ";
    text_ += thickness == cv::FILLED
                 ? "fill=\"" + Hex(colour) + "\"/>\n"
                 : "fill=\"none\" stroke=\"" + Hex(colour) + "\" stroke-width=\"" +
                       std::to_string(thickness) + "\"/>\n";
  }
  void Dot(cv::Point centre, int radius, const cv::Scalar& colour) override {
    text_ += "<circle cx=\"" + std::to_string(centre.x) + "\" cy=\"" + std::to_string(centre.y) +
             "\" r=\"" + std::to_string(radius) + "\" fill=\"" + Hex(colour) + "\"/>\n";
  }
  void Text(const std::string& text, cv::Point at, double scale, const cv::Scalar& colour,
            int thickness) override {
    // The Hershey width for the SVG font's size: the text then spans what the layout measured.
    const int width = TextSize(text, scale, thickness).width;
    text_ += "<text x=\"" + std::to_string(at.x) + "\" y=\"" + std::to_string(at.y) +
             "\" font-size=\"" + FontSize(scale) + "\" textLength=\"" + std::to_string(width) +
             "\" lengthAdjust=\"spacingAndGlyphs\" fill=\"" + Hex(colour) + "\"" +
             (thickness > 1 ? " font-weight=\"bold\"" : "") + ">" + Escape(text) + "</text>\n";
  }
  void VerticalText(const std::string& text, int centre_x, int bottom_y, double scale,
                    const cv::Scalar& colour) override {
    const cv::Size s = TextSize(text, scale);
    const int x = centre_x + s.height / 2;
    text_ += "<text transform=\"translate(" + std::to_string(x) + "," + std::to_string(bottom_y) +
             ") rotate(-90)\" font-size=\"" + FontSize(scale) + "\" textLength=\"" +
             std::to_string(s.width) + "\" lengthAdjust=\"spacingAndGlyphs\" fill=\"" +
             Hex(colour) + "\">" + Escape(text) + "</text>\n";
  }

 private:
  static std::string Hex(const cv::Scalar& bgr) {
    char buf[8];
    std::snprintf(buf, sizeof buf, "#%02x%02x%02x", static_cast<int>(bgr[2]),
                  static_cast<int>(bgr[1]), static_cast<int>(bgr[0]));
    return buf;
  }
  // Hershey simplex capitals are about 22 px tall at scale 1; a sans-serif's are 0.72 em.
  static std::string FontSize(double scale) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%.1f", scale * 22 / 0.72);
    return buf;
  }
  static std::string Escape(const std::string& text) {
    std::string out;
    for (char c : text) {
      if (c == '<') {
        out += "&lt;";
      } else if (c == '>') {
        out += "&gt;";
      } else if (c == '&') {
        out += "&amp;";
      } else {
        out += c;
      }
    }
    return out;
  }
  std::string text_;
};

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
  int top = 78;
  int bottom = kHeight - 150;
  double axis_max = 0;
  double step = 0;

  int Y(double v) const {
    return bottom - static_cast<int>(std::lround(v / axis_max * (bottom - top)));
  }
};

// The frame and a round y axis above the tallest whisker or error bar.
PlotArea PlotAreaFor(const SweepResult& r) {
  PlotArea plot;
  double highest = 0;
  for (const SweepCell& c : r.cells) {
    if (c.accuracy.detected > 0) {
      highest = std::max({highest, c.accuracy.mean_px + c.accuracy.std_px, c.accuracy.p90_px});
    }
  }
  // Room for the N labels above the tallest mark.
  NiceAxis(highest * 1.08, plot.axis_max, plot.step);
  return plot;
}

// The titles, the grid with its tick labels, both axes and the y axis title.
void DrawTitlesAndAxes(Canvas& c, const PlotArea& p) {
  c.CentredText("Tip error S per setting and clip: the spread (box) beside mean +/- std (dot)",
                kWidth / 2, 28, 0.62, kBlack, 1);
  c.CentredText(
      "box: quartiles, bar in it: median, whiskers: 10th-90th percentile; N (frames with a tip) "
      "above",
      kWidth / 2, 48, 0.42, kDark);
  c.CentredText("seed 001 Fig. 4 layout; h = stationary threshold, k = opening size", kWidth / 2,
                66, 0.42, kDark);

  for (double v = 0; v <= p.axis_max + p.step / 2; v += p.step) {
    const int y = p.Y(v);
    c.Line({p.left, y}, {p.right, y}, kGrid, 1);
    const std::string label = TickLabel(v);
    const cv::Size s = TextSize(label, 0.42);
    c.Text(label, {p.left - 8 - s.width, y + s.height / 2}, 0.42, kDark, 1);
  }
  c.Line({p.left, p.top}, {p.left, p.bottom}, kBlack, 1);
  c.Line({p.left, p.bottom}, {p.right, p.bottom}, kBlack, 1);
  c.VerticalText("tip error S (px)", 22, (p.top + p.bottom) / 2 + 60, 0.5, kBlack);
}

// One clip at one setting in its slot [x0, x1): the box plot on the left, the mean with its
// +-std bar on the right, N above both (N = 0: only the label).
void DrawCell(Canvas& c, const PlotArea& p, const bench::TipAccuracy& a, int x0, int x1,
              const cv::Scalar& colour) {
  const int mid = (x0 + x1) / 2;
  if (a.detected == 0) {
    c.VerticalText("N=0", mid, p.bottom - 4, 0.36, colour);
    return;
  }
  const int split = x0 + (x1 - x0) * 3 / 5;
  const int box_mid = (x0 + 1 + split) / 2;
  const int cap = std::max(2, (split - x0) / 4);
  // Whiskers, then the box over them, then the median across the box.
  const int y_p10 = p.Y(a.p10_px);
  const int y_p90 = p.Y(a.p90_px);
  c.Line({box_mid, y_p90}, {box_mid, y_p10}, colour, 1);
  c.Line({box_mid - cap, y_p90}, {box_mid + cap, y_p90}, colour, 1);
  c.Line({box_mid - cap, y_p10}, {box_mid + cap, y_p10}, colour, 1);
  const int y_q1 = p.Y(a.q1_px);
  const int y_q3 = std::min(p.Y(a.q3_px), y_q1 - 1);  // a flat box still shows
  c.Rect({x0 + 1, y_q3}, {split, y_q1}, Light(colour), cv::FILLED);
  c.Rect({x0 + 1, y_q3}, {split, y_q1}, colour, 1);
  c.Line({x0 + 1, p.Y(a.median_px)}, {split, p.Y(a.median_px)}, kBlack, 2);
  // The mean and its +-std bar, in the clip's colour.
  const int dot_x = (split + x1) / 2;
  const int y_hi = p.Y(a.mean_px + a.std_px);
  const int y_lo = p.Y(std::max(0.0, a.mean_px - a.std_px));
  const int dot_cap = std::max(2, (x1 - split) / 4);
  c.Line({dot_x, y_hi}, {dot_x, y_lo}, colour, 1);
  c.Line({dot_x - dot_cap, y_hi}, {dot_x + dot_cap, y_hi}, colour, 1);
  c.Line({dot_x - dot_cap, y_lo}, {dot_x + dot_cap, y_lo}, colour, 1);
  c.Dot({dot_x, p.Y(a.mean_px)}, std::max(2, std::min(4, (x1 - split) / 3)), colour);
  c.VerticalText(std::to_string(a.detected), mid, std::min(y_p90, y_hi) - 4, 0.36, kDark);
}

// Groups: one per (h, k), h-major, a wider gap where h changes; one slot per clip. Then the x
// axis title.
void DrawCells(Canvas& c, const PlotArea& p, const SweepResult& r) {
  const size_t clips = r.clips.size();
  const size_t settings = r.h.size() * r.k.size();
  const double group_gap = 14;
  const double h_gap = 14;
  const double span = (p.right - p.left) - group_gap * static_cast<double>(settings) -
                      h_gap * static_cast<double>(r.h.size() - 1);
  const double group_width = settings > 0 ? span / static_cast<double>(settings) : 0;
  const double slot_width = clips > 0 ? group_width / static_cast<double>(clips) : 0;
  for (size_t hi = 0; hi < r.h.size(); ++hi) {
    for (size_t ki = 0; ki < r.k.size(); ++ki) {
      const size_t g = hi * r.k.size() + ki;
      const double gx = p.left + group_gap / 2 +
                        static_cast<double>(g) * (group_width + group_gap) +
                        static_cast<double>(hi) * h_gap;
      const int centre = static_cast<int>(std::lround(gx + group_width / 2));
      c.CentredText("h=" + std::to_string(r.h[hi]), centre, p.bottom + 20, 0.45);
      c.CentredText("k=" + std::to_string(r.k[ki]), centre, p.bottom + 38, 0.45);
      for (size_t clip = 0; clip < clips; ++clip) {
        const int x0 = static_cast<int>(std::lround(gx + static_cast<double>(clip) * slot_width));
        const int x1 =
            static_cast<int>(std::lround(gx + static_cast<double>(clip + 1) * slot_width));
        DrawCell(c, p, r.At(clip, hi, ki).accuracy, x0, x1, ClipColour(clip));
      }
    }
  }
  c.CentredText("setting (h, k)", (p.left + p.right) / 2, p.bottom + 62, 0.5);
}

// Legend: a swatch and the clip's name, wrapped in rows under the axis title.
void DrawLegend(Canvas& c, const PlotArea& p, const SweepResult& r) {
  int x = p.left;
  int y = p.bottom + 92;
  for (size_t clip = 0; clip < r.clips.size(); ++clip) {
    const cv::Size s = TextSize(r.clips[clip], 0.45);
    const int item = 18 + 6 + s.width + 24;
    if (x + item > p.right && x > p.left) {
      x = p.left;
      y += 24;
    }
    c.Rect({x, y - 12}, {x + 18, y + 2}, Light(ClipColour(clip)), cv::FILLED);
    c.Rect({x, y - 12}, {x + 18, y + 2}, ClipColour(clip), 1);
    c.Text(r.clips[clip], {x + 24, y}, 0.45, kBlack, 1);
    x += item;
  }
}

void DrawPlot(Canvas& c, const SweepResult& r) {
  const PlotArea plot = PlotAreaFor(r);
  DrawTitlesAndAxes(c, plot);
  DrawCells(c, plot, r);
  DrawLegend(c, plot, r);
}

std::string Table(const SweepResult& r) {
  std::string md;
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
          md += Format(" %.1f ± %.1f", a.mean_px, a.std_px) +
                Format(", median %.1f [%.1f", a.median_px, a.q1_px) + Format("–%.1f] (", a.q3_px) +
                std::to_string(a.detected) + ") |";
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
  return md;
}

}  // namespace

Status WriteSweepCsv(const std::string& path, const SweepResult& r) {
  std::string text =
      "clip,h,k,frames,detections,mean_px,std_px,median_px,cues_judged,wrong_cues,p10_px,q1_px,"
      "q3_px,p90_px\n";
  char line[320];
  for (const SweepCell& c : r.cells) {
    const bench::TipAccuracy& a = c.accuracy;
    std::snprintf(line, sizeof line, "%s,%d,%d,%d,%d,%.2f,%.2f,%.2f,%d,%d,%.2f,%.2f,%.2f,%.2f\n",
                  r.clips[static_cast<size_t>(c.clip)].c_str(), c.h, c.k, a.frames, a.detected,
                  a.mean_px, a.std_px, a.median_px, c.cues.judged, c.cues.wrong, a.p10_px, a.q1_px,
                  a.q3_px, a.p90_px);
    text += line;
  }
  return firmware::WriteText(path, text);
}

std::string SweepMarkdown(const SweepResult& r) {
  std::string md = "# Tool-tip parameter sweep (seed 001 §2.2.1, Fig. 4)\n\n";
  md +=
      "Tip error S (pixels) between the tip the bench reports and the clip's ground truth, per "
      "stationary threshold h (rows) and opening size k (columns): mean ± standard deviation, "
      "the median and [first–third quartile] over the frames with a tip, and in brackets N, the "
      "number of those frames (the errors are often two-humped: a mean alone hides that). Frames "
      "compared: every frame with a true tip after the mean window has filled; a held tip "
      "counts as a detection. Made by `fingersight sweep` " +
      std::string(firmware::Version()) +
      "; the numbers are also in `sweep.csv`, the settings in `sweep.json`, the plot in "
      "`sweep.png` and `sweep.svg`.\n\n";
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
  return md + Table(r);
}

Status WriteSweepMarkdown(const std::string& path, const SweepResult& r) {
  return firmware::WriteText(path, SweepMarkdown(r));
}

Status WriteSweepJson(const std::string& path, const SweepResult& r,
                      const firmware::Config& config) {
  firmware::Json j;
  j["command"] = "sweep";
  j["version"] = firmware::Version();
  j["config"] = firmware::EffectiveConfigJson(config);  // before each run's h and k
  j["sets"] = r.sets;
  j["h"] = r.h;
  j["k"] = r.k;
  j["clips"] = r.clip_paths;
  firmware::Json cells = firmware::Json::array();
  const auto px = firmware::ToHundredthPx;
  for (const SweepCell& c : r.cells) {
    const bench::TipAccuracy& a = c.accuracy;
    cells.push_back({{"clip", r.clips[static_cast<size_t>(c.clip)]},
                     {"h", c.h},
                     {"k", c.k},
                     {"frames", a.frames},
                     {"detections", a.detected},
                     {"mean_px", px(a.mean_px)},
                     {"std_px", px(a.std_px)},
                     {"p10_px", px(a.p10_px)},
                     {"q1_px", px(a.q1_px)},
                     {"median_px", px(a.median_px)},
                     {"q3_px", px(a.q3_px)},
                     {"p90_px", px(a.p90_px)},
                     {"cues_judged", c.cues.judged},
                     {"wrong_cues", c.cues.wrong}});
  }
  j["cells"] = std::move(cells);
  return firmware::WriteText(path, j.dump(2) + "\n");
}

Status WriteSweepPlot(const std::string& path, const SweepResult& r) {
  PngCanvas png;
  DrawPlot(png, r);
  return WritePng(path, png.image());
}

Status WriteSweepSvg(const std::string& path, const SweepResult& r) {
  SvgCanvas svg;
  DrawPlot(svg, r);
  return firmware::WriteText(path, svg.Finish());
}

}  // namespace fs::sweep
