// The setup page's drawing and JPEG encoding (web.h). Drawn by hand on the page's own RGB
// buffer: the board build has no OpenCV imgcodecs or highgui, and the page needs only a tint, a
// cross, circles and an arrow. No text: the board has no font, and the page prints the state
// (the contact verdict, counters, cues) beside the view in the browser's own.
#include <turbojpeg.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "fs/firmware/ring_geometry.h"
#include "fs/firmware/web.h"

namespace fs::firmware {

namespace {

struct Rgb {
  uint8_t r, g, b;
};
constexpr Rgb kTipColour{0, 255, 0};
constexpr Rgb kTargetColour{255, 40, 40};
constexpr Rgb kCueColour{255, 220, 0};
constexpr Rgb kTactorOn{255, 140, 0};
constexpr Rgb kTactorOff{160, 160, 160};
constexpr Rgb kMaskTint{255, 0, 0};
constexpr int kTintShare = 45;  // % of the tint over the picture: the food stays visible
// A cue older than this is not drawn: guidance repeats well within it (guidance.repeat_ms).
constexpr int64_t kCueShownUs = 1'000'000;

class Canvas {
 public:
  Canvas(uint8_t* rgb, int w, int h) : rgb_(rgb), w_(w), h_(h) {}
  void Dot(int x, int y, Rgb c) {
    if (x < 0 || y < 0 || x >= w_ || y >= h_) return;
    uint8_t* p =
        rgb_ + (static_cast<size_t>(y) * static_cast<size_t>(w_) + static_cast<size_t>(x)) * 3;
    p[0] = c.r;
    p[1] = c.g;
    p[2] = c.b;
  }
  // Two pixels wide, so it shows on a phone.
  void Line(int x0, int y0, int x1, int y1, Rgb c) {
    const int n = std::max({std::abs(x1 - x0), std::abs(y1 - y0), 1});
    for (int i = 0; i <= n; ++i) {
      const int x = x0 + (x1 - x0) * i / n;
      const int y = y0 + (y1 - y0) * i / n;
      Dot(x, y, c);
      Dot(x + 1, y, c);
      Dot(x, y + 1, c);
    }
  }
  void Disc(int cx, int cy, int r, Rgb c) {
    for (int y = -r; y <= r; ++y) {
      for (int x = -r; x <= r; ++x) {
        if (x * x + y * y <= r * r) Dot(cx + x, cy + y, c);
      }
    }
  }
  void Darken(int x0, int y0, int x1, int y1) {
    for (int y = std::max(y0, 0); y < std::min(y1, h_); ++y) {
      for (int x = std::max(x0, 0); x < std::min(x1, w_); ++x) {
        uint8_t* p =
            rgb_ + (static_cast<size_t>(y) * static_cast<size_t>(w_) + static_cast<size_t>(x)) * 3;
        for (int c = 0; c < 3; ++c) p[c] = static_cast<uint8_t>(p[c] * 2 / 5);
      }
    }
  }
  void Circle(int cx, int cy, int r, Rgb c) {
    const int n = std::max(16, 8 * r);
    for (int i = 0; i < n; ++i) {
      const double a = 2 * M_PI * i / n;
      const int x = cx + static_cast<int>(std::lround(r * std::cos(a)));
      const int y = cy + static_cast<int>(std::lround(r * std::sin(a)));
      Dot(x, y, c);
      Dot(x + 1, y, c);
    }
  }

 private:
  uint8_t* rgb_;
  int w_, h_;
};

// The panel's side: a quarter of the view's shorter side.
int PanelSide(const LoopSnapshot& s) { return std::max(24, std::min(s.width, s.height) / 4); }

bool InRange(uint8_t value, uint8_t lo, uint8_t hi) { return value >= lo && value <= hi; }

}  // namespace

TactorDisc TactorDiscOf(const LoopSnapshot& s, int line) {
  const int side = PanelSide(s);
  const int cx = s.width - side / 2 - 2, cy = s.height - side / 2 - 2;
  const Vec2 d = TactorVector(static_cast<Tactor>(line));  // ring order: up right down left
  const int reach = side * 3 / 10;
  return {cx + static_cast<int>(std::lround(d.x * reach)),
          cy + static_cast<int>(std::lround(d.y * reach)), std::max(3, side / 9)};
}

void DrawOverlay(const LoopSnapshot& s, const uint8_t* luma, const uint8_t* u, const uint8_t* v,
                 uint8_t* rgb) {
  const size_t pixels = static_cast<size_t>(s.width) * static_cast<size_t>(s.height);
  for (size_t i = 0; i < pixels; ++i) rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = luma[i];
  if (!s.has_frame) return;
  if (u != nullptr && v != nullptr && s.target_colour.valid()) {
    // The colour test the loop runs (target.y_min .. v_max), on the view's own 4:2:0 planes:
    // what would count as target, so the fitter sees whether tonight's plate passes.
    const vision::ColourRange& t = s.target_colour;
    const int cw = (s.width + 1) / 2;
    for (int y = 0; y < s.height; ++y) {
      for (int x = 0; x < s.width; ++x) {
        const size_t i =
            static_cast<size_t>(y) * static_cast<size_t>(s.width) + static_cast<size_t>(x);
        const size_t c =
            static_cast<size_t>(y / 2) * static_cast<size_t>(cw) + static_cast<size_t>(x / 2);
        if (!InRange(luma[i], t.y_min, t.y_max) || !InRange(u[c], t.u_min, t.u_max) ||
            !InRange(v[c], t.v_min, t.v_max)) {
          continue;
        }
        uint8_t* p = rgb + 3 * i;
        p[0] = static_cast<uint8_t>((p[0] * (100 - kTintShare) + kMaskTint.r * kTintShare) / 100);
        p[1] = static_cast<uint8_t>((p[1] * (100 - kTintShare) + kMaskTint.g * kTintShare) / 100);
        p[2] = static_cast<uint8_t>((p[2] * (100 - kTintShare) + kMaskTint.b * kTintShare) / 100);
      }
    }
  }
  Canvas canvas(rgb, s.width, s.height);
  {
    // The tactor diagram: which line is on (a cue or the fitter's pulse still playing).
    const int side = PanelSide(s);
    canvas.Darken(s.width - side - 4, s.height - side - 4, s.width, s.height);
    const int lit = LineOf(s.last_cue);
    const bool playing = lit >= 0 && s.last_cue_us >= 0 &&
                         s.t_us - s.last_cue_us < std::max<int64_t>(s.last_cue_duration_us, 1);
    for (int line = 0; line < kTactorCount; ++line) {
      const TactorDisc d = TactorDiscOf(s, line);
      if (playing && line == lit) {
        canvas.Disc(d.x, d.y, d.r, kTactorOn);
      } else {
        canvas.Circle(d.x, d.y, d.r, kTactorOff);
      }
    }
  }
  const int scale = std::max(s.scale, 1);
  const int arm = std::max(4, s.width / 40);
  if (s.record.tool != vision::ToolState::kNone && s.record.tip.x >= 0) {
    const int x = s.record.tip.x / scale;
    const int y = s.record.tip.y / scale;
    canvas.Line(x - arm, y, x + arm, y, kTipColour);
    canvas.Line(x, y - arm, x, y + arm, kTipColour);
  }
  if (s.record.target && s.record.target_x >= 0) {
    const int x = static_cast<int>(s.record.target_x) / scale;
    const int y = static_cast<int>(s.record.target_y) / scale;
    const double r = std::sqrt(std::max<double>(s.record.target_area, 1.0) / M_PI) / scale;
    canvas.Circle(x, y, std::clamp(static_cast<int>(r), arm, s.width / 2), kTargetColour);
  }
  if (s.last_cue_us >= 0 && s.t_us - s.last_cue_us <= kCueShownUs) {
    int dx = 0, dy = 0;
    switch (s.last_cue) {
      case Cue::kUp:
        dy = -1;
        break;
      case Cue::kRight:
        dx = 1;
        break;
      case Cue::kDown:
        dy = 1;
        break;
      case Cue::kLeft:
        dx = -1;
        break;
      default:
        break;
    }
    if (dx != 0 || dy != 0) {
      const int cx = s.width / 2, cy = s.height / 2, len = std::min(s.width, s.height) / 4;
      const int ex = cx + dx * len, ey = cy + dy * len;
      canvas.Line(cx, cy, ex, ey, kCueColour);
      // The head: two strokes back from the end, at right angles to each other.
      const int h = len / 3;
      canvas.Line(ex, ey, ex - dx * h - dy * h, ey - dy * h + dx * h, kCueColour);
      canvas.Line(ex, ey, ex - dx * h + dy * h, ey - dy * h - dx * h, kCueColour);
    }
  }
}

bool EncodeJpeg(const uint8_t* rgb, int width, int height, std::string& out) {
  tjhandle tj = tjInitCompress();
  if (tj == nullptr) return false;
  unsigned char* jpeg = nullptr;
  unsigned long size = 0;
  const int rc = tjCompress2(tj, rgb, width, 0, height, TJPF_RGB, &jpeg, &size, TJSAMP_420,
                             /*quality=*/75, TJFLAG_FASTDCT);
  if (rc == 0) out.assign(reinterpret_cast<const char*>(jpeg), size);
  tjFree(jpeg);
  tjDestroy(tj);
  return rc == 0;
}

}  // namespace fs::firmware
