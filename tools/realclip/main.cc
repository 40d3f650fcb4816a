// fs_realclip: labelled real frames, looped, as a clip (MJPG AVI) with the bench's truth CSV.
// See README.md.
//
// Exit status: 0 done, 1 a frame or the labels could not be read (or are malformed), or an
// output could not be written, 2 bad arguments.
#include <charconv>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "fs/base/status.h"
#include "fs/realclip/realclip.h"

namespace {

namespace rc = fs::realclip;

constexpr int kExitFailed = 1;
constexpr int kExitUsage = 2;

constexpr std::string_view kUsage =
    "usage:\n"
    "  fs_realclip --frames DIR [--labels DIR/tips.csv] [--loops 6] [--fps 30] --out CLIP.avi\n"
    "              [--truth CLIP.csv]\n"
    "Plays the frames of DIR (*.jpg, *.jpeg, *.png) in file-name order, --loops times (frame i\n"
    "shows file i % n), into an MJPG AVI, and writes the bench's truth CSV (fingersight bench\n"
    "--truth) with the tip from the labels (file,tip_x,tip_y,in_view).\n"
    "--labels defaults to DIR/tips.csv, --truth to the --out path with a .csv extension.\n";

struct Args {
  std::optional<std::string> frames, labels, out, truth;
  int loops = 6;
  double fps = 30;
  bool help = false;
};

// Parses argv; the first bad argument is a kInvalidArgument naming it and the fix.
class Parser {
 public:
  explicit Parser(std::vector<std::string_view> argv) : argv_(std::move(argv)) {}

  fs::Result<Args> Parse() {
    Args a;
    for (i_ = 0; i_ < argv_.size() && error_.empty(); ++i_) ParseOne(a);
    if (error_.empty() && !a.help) {
      if (!a.frames) {
        Fail("--frames DIR is required (the folder of frames, e.g. tests/data/ada-wristcam)");
      } else if (!a.out) {
        Fail("--out PATH.avi is required (where the clip goes)");
      }
    }
    if (!error_.empty()) return fs::Status::InvalidArgument(error_);
    return a;
  }

 private:
  void Fail(std::string message) {
    if (error_.empty()) error_ = std::move(message);
  }

  // The value of the current flag: after '=' or the next argument.
  std::optional<std::string_view> Value() {
    if (inline_value_) return inline_value_;
    if (i_ + 1 >= argv_.size()) {
      Fail(std::string(flag_) + " needs a value (see fs_realclip --help)");
      return std::nullopt;
    }
    return argv_[++i_];
  }

  std::optional<std::string> Text() {
    const std::optional<std::string_view> text = Value();
    if (!text) return std::nullopt;
    if (text->empty()) {
      Fail(std::string(flag_) + " needs a non-empty value");
      return std::nullopt;
    }
    return std::string(*text);
  }

  template <class T>
  void Number(T& field, T lo, T hi, std::string_view range, std::string_view example) {
    const std::optional<std::string_view> text = Value();
    if (!text) return;
    T value{};
    const auto [end, ec] = std::from_chars(text->data(), text->data() + text->size(), value);
    if (ec == std::errc() && end == text->data() + text->size() && value >= lo && value <= hi) {
      field = value;
      return;
    }
    Fail(std::string(flag_) + " needs a number from " + std::string(range) + " (got '" +
         std::string(*text) + "', e.g. " + std::string(flag_) + " " + std::string(example) + ")");
  }

  void ParseOne(Args& a) {
    flag_ = argv_[i_];
    inline_value_.reset();
    if (const size_t eq = flag_.find('=');
        flag_.starts_with("--") && eq != std::string_view::npos) {
      inline_value_ = flag_.substr(eq + 1);
      flag_ = flag_.substr(0, eq);
    }
    if (flag_ == "--frames") {
      a.frames = Text();
    } else if (flag_ == "--labels") {
      a.labels = Text();
    } else if (flag_ == "--out") {
      a.out = Text();
    } else if (flag_ == "--truth") {
      a.truth = Text();
    } else if (flag_ == "--loops") {
      Number<int>(a.loops, 1, 10000, "1 to 10000", "6");
    } else if (flag_ == "--fps") {
      Number<double>(a.fps, 1, 240, "1 to 240", "30");
    } else if (flag_ == "--help" || flag_ == "-h") {
      if (inline_value_) {
        Fail(std::string(flag_) + " takes no value");
      } else {
        a.help = true;
      }
    } else {
      Fail("unknown argument '" + std::string(argv_[i_]) + "' (see fs_realclip --help)");
    }
  }

  std::vector<std::string_view> argv_;
  size_t i_ = 0;
  std::string_view flag_;
  std::optional<std::string_view> inline_value_;
  std::string error_;
};

int Run(const Args& a) {
  if (a.help) {
    std::fputs(kUsage.data(), stdout);
    return 0;
  }
  rc::RealClipSpec spec;
  spec.frames_dir = *a.frames;
  spec.labels_path =
      a.labels ? *a.labels : (std::filesystem::path(*a.frames) / "tips.csv").string();
  spec.loops = a.loops;
  spec.fps = a.fps;
  if (const fs::Status bad = rc::ValidateSpec(spec); !bad.ok()) {
    std::fprintf(stderr, "fs_realclip: %s\n", bad.message().c_str());
    return kExitUsage;
  }
  const std::string truth =
      a.truth ? *a.truth : std::filesystem::path(*a.out).replace_extension(".csv").string();
  const fs::Result<rc::WriteReport> written = rc::WriteRealClip(spec, *a.out, truth);
  if (!written.ok()) {
    std::fprintf(stderr, "fs_realclip: %s\n", written.status().message().c_str());
    return kExitFailed;
  }
  const rc::WriteReport& r = written.value();
  std::printf("wrote %s and %s (%d frames: %d files x %d loops, %dx%d, tool in view in %d files)\n",
              a.out->c_str(), truth.c_str(), r.frames, r.files, spec.loops, r.width, r.height,
              r.tool_in_view);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Parser parser(std::vector<std::string_view>(argv + 1, argv + argc));
  const fs::Result<Args> args = parser.Parse();
  if (!args.ok()) {
    std::fprintf(stderr, "fs_realclip: %s\n", args.status().message().c_str());
    return kExitUsage;
  }
  // The library reports its own errors; this only keeps, say, std::bad_alloc from aborting.
  try {
    return Run(args.value());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fs_realclip: %s\n", e.what());
    return kExitFailed;
  }
}
