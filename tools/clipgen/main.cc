// fs_clipgen: writes synthetic FingerSight test clips (AVI + truth CSV). See README.md.
//
// Exit status: 0 done, 1 a file could not be written, 2 bad arguments.
#include <charconv>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "fs/base/ring.h"
#include "fs/base/status.h"
#include "fs/clipgen/clipgen.h"

namespace {

namespace cg = fs::clipgen;

constexpr int kExitFailed = 1;
constexpr int kExitUsage = 2;

constexpr std::string_view kUsage =
    "usage:\n"
    "  fs_clipgen --suite DIR [--seeds tuning|scoring]  every suite clip as DIR/<name>.avi + .csv\n"
    "  fs_clipgen --name NAME --out PATH.avi [--truth PATH.csv] [options]\n"
    "  fs_clipgen --type TYPE --seed S --out PATH.avi [--truth PATH.csv] [options]\n"
    "  fs_clipgen --list                           suite names and what each clip shows\n"
    "types: checker photo plain slowing static contact_miss contact_bump contact_roll_left\n"
    "       contact_roll_right demo\n"
    "options (override the suite entry with --name):\n"
    "  --seed S  --frames N  --fps F  --size WxH  --tool spoon|thin_spoon|fork\n"
    "  --distance near|far  --light normal|dim|bright  --hand right|left  --target\n"
    "  --photo-dir DIR (pictures for photo clips)\n"
    "--truth defaults to the --out path with a .csv extension.\n";

template <class T>
std::string Show(T value) {
  if constexpr (std::is_floating_point_v<T>) {
    char text[32];
    std::snprintf(text, sizeof(text), "%g", value);
    return text;
  } else {
    return std::to_string(value);
  }
}

struct Args {
  std::optional<std::string> suite_dir, name, out, truth, photo_dir;
  cg::SeedSet seeds = cg::SeedSet::kTuning;
  std::optional<cg::ClipType> type;
  std::optional<uint32_t> seed;
  std::optional<int> frames, width, height;
  std::optional<double> fps;
  std::optional<cg::ToolKind> tool;
  std::optional<cg::Distance> distance;
  std::optional<cg::Light> light;
  std::optional<fs::Hand> hand;
  bool target = false;
  bool list = false;
  bool help = false;

  bool HasClipOptions() const {
    return seed || frames || width || fps || tool || distance || light || hand || target ||
           photo_dir;
  }
};

// Parses argv; the first bad argument is a kInvalidArgument naming it and the fix.
class Parser {
 public:
  explicit Parser(std::vector<std::string_view> argv) : argv_(std::move(argv)) {}

  fs::Result<Args> Parse() {
    std::optional<Args> args = ParseAll();
    if (!args) return fs::Status::InvalidArgument(error_);
    return std::move(*args);
  }

 private:
  std::optional<Args> ParseAll() {
    Args a;
    for (i_ = 0; i_ < argv_.size() && error_.empty(); ++i_) ParseOne(a);
    if (!error_.empty()) return std::nullopt;
    if (a.help) return a;
    const int modes =
        (a.suite_dir ? 1 : 0) + (a.name ? 1 : 0) + (a.type ? 1 : 0) + (a.list ? 1 : 0);
    if (modes != 1) {
      return Fail("choose exactly one of --suite DIR, --name NAME, --type TYPE or --list");
    }
    if ((a.suite_dir || a.list) && (a.HasClipOptions() || a.out || a.truth)) {
      return Fail(
          "--suite and --list take no clip options (suite clips are fixed; use --name "
          "NAME --out PATH to change one)");
    }
    if ((a.name || a.type) && !a.out)
      return Fail("--out PATH.avi is required with --name and --type");
    if (a.type && !a.seed) {
      return Fail("--type needs --seed S (any number 0..4294967295) so the clip is reproducible");
    }
    if (a.name && !cg::FindInSuite(*a.name).ok()) {
      return Fail("--name '" + *a.name + "' is not a suite clip (fs_clipgen --list shows them)");
    }
    return a;
  }

  std::nullopt_t Fail(std::string message) {
    if (error_.empty()) error_ = std::move(message);
    return std::nullopt;
  }

  // The value of the current flag: after '=' or the next argument.
  std::optional<std::string_view> Value() {
    if (inline_value_) return inline_value_;
    if (i_ + 1 >= argv_.size())
      return Fail(std::string(flag_) + " needs a value (see fs_clipgen --help)");
    return argv_[++i_];
  }

  template <class T>
  std::optional<T> Number(std::string_view flag, std::string_view text, T lo, T hi,
                          std::string_view example) {
    T value{};
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec == std::errc() && end == text.data() + text.size() && value >= lo && value <= hi) {
      return value;
    }
    return Fail(std::string(flag) + " needs a number from " + Show(lo) + " to " + Show(hi) +
                " (got '" + std::string(text) + "', e.g. " + std::string(example) + ")");
  }
  template <class T>
  std::optional<T> Number(T lo, T hi, std::string_view example) {
    const std::optional<std::string_view> text = Value();
    if (!text) return std::nullopt;
    return Number<T>(flag_, *text, lo, hi, std::string(flag_) + " " + std::string(example));
  }

  template <class E>
  std::optional<E> Choice(std::optional<E> (*parse)(std::string_view), std::string_view choices) {
    const std::optional<std::string_view> text = Value();
    if (!text) return std::nullopt;
    if (const std::optional<E> value = parse(*text)) return value;
    return Fail(std::string(flag_) + " needs " + std::string(choices) + " (got '" +
                std::string(*text) + "')");
  }

  std::optional<std::string> Text() {
    const std::optional<std::string_view> text = Value();
    if (!text) return std::nullopt;
    return std::string(*text);
  }

  void Size(Args& a) {
    const std::optional<std::string_view> text = Value();
    if (!text) return;
    const size_t x = text->find('x');
    const std::string example = "--size 640x480";
    if (x == std::string_view::npos) {
      Fail("--size needs WIDTHxHEIGHT (got '" + std::string(*text) + "', e.g. " + example + ")");
      return;
    }
    a.width = Number<int>("--size width", text->substr(0, x), 64, 4096, example);
    a.height = Number<int>("--size height", text->substr(x + 1), 64, 4096, example);
    if (a.width && a.height && (*a.width % 2 || *a.height % 2)) {
      Fail("--size needs an even width and height (got '" + std::string(*text) + "', e.g. " +
           example + ")");
    }
  }

  void Flag(bool& field) {
    if (inline_value_) {
      Fail(std::string(flag_) + " takes no value");
      return;
    }
    field = true;
  }

  void ParseOne(Args& a) {
    flag_ = argv_[i_];
    inline_value_.reset();
    if (const size_t eq = flag_.find('=');
        flag_.starts_with("--") && eq != std::string_view::npos) {
      inline_value_ = flag_.substr(eq + 1);
      flag_ = flag_.substr(0, eq);
    }
    if (flag_ == "--suite") {
      a.suite_dir = Text();
    } else if (flag_ == "--seeds") {
      const auto parse = [](std::string_view v) -> std::optional<cg::SeedSet> {
        if (v == "tuning") return cg::SeedSet::kTuning;
        if (v == "scoring") return cg::SeedSet::kScoring;
        return std::nullopt;
      };
      if (const std::optional<cg::SeedSet> set = Choice<cg::SeedSet>(+parse, "tuning or scoring")) {
        a.seeds = *set;
      }
    } else if (flag_ == "--name") {
      a.name = Text();
    } else if (flag_ == "--out") {
      a.out = Text();
    } else if (flag_ == "--truth") {
      a.truth = Text();
    } else if (flag_ == "--photo-dir") {
      a.photo_dir = Text();
    } else if (flag_ == "--type") {
      a.type = Choice(&cg::ParseClipType,
                      "checker, photo, plain, slowing, static, contact_miss, contact_bump, "
                      "contact_roll_left, contact_roll_right or demo");
    } else if (flag_ == "--seed") {
      a.seed = Number<uint32_t>(0, 4294967295u, "7");
    } else if (flag_ == "--frames") {
      a.frames = Number<int>(1, 100000, "300");
    } else if (flag_ == "--fps") {
      a.fps = Number<double>(1, 240, "30");
    } else if (flag_ == "--size") {
      Size(a);
    } else if (flag_ == "--tool") {
      a.tool = Choice(&cg::ParseToolKind, "spoon, thin_spoon or fork");
    } else if (flag_ == "--distance") {
      a.distance = Choice(&cg::ParseDistance, "near or far");
    } else if (flag_ == "--light") {
      a.light = Choice(&cg::ParseLight, "normal, dim or bright");
    } else if (flag_ == "--hand") {
      a.hand = Choice(&cg::ParseHand, "right or left");
    } else if (flag_ == "--target") {
      Flag(a.target);
    } else if (flag_ == "--list") {
      Flag(a.list);
    } else if (flag_ == "--help" || flag_ == "-h") {
      Flag(a.help);
    } else {
      Fail("unknown argument '" + std::string(argv_[i_]) + "' (see fs_clipgen --help)");
    }
  }

  std::vector<std::string_view> argv_;
  size_t i_ = 0;
  std::string_view flag_;
  std::optional<std::string_view> inline_value_;
  std::string error_;
};

cg::ClipSpec SpecFrom(const Args& a) {
  cg::ClipSpec spec;
  if (a.name) {
    spec = cg::FindInSuite(*a.name).value();  // Parse() checked the name
  } else {
    spec.type = *a.type;
    spec.name = std::filesystem::path(*a.out).stem().string();
  }
  if (a.seed) spec.seed = *a.seed;
  if (a.frames) spec.frames = *a.frames;
  if (a.fps) spec.fps = *a.fps;
  if (a.width) spec.width = *a.width;
  if (a.height) spec.height = *a.height;
  if (a.tool) spec.tool = *a.tool;
  if (a.distance) spec.distance = *a.distance;
  if (a.light) spec.light = *a.light;
  if (a.hand) spec.hand = *a.hand;
  if (a.target) spec.target = true;
  if (a.photo_dir) spec.photo_dir = *a.photo_dir;
  return spec;
}

// Returns the exit status.
int Write(const cg::ClipSpec& spec, const std::string& video, const std::string& truth) {
  const fs::Result<cg::WriteReport> written = cg::WriteClip(spec, video, truth);
  if (!written.ok()) {
    std::fprintf(stderr, "fs_clipgen: %s\n", written.status().message().c_str());
    return kExitFailed;
  }
  const cg::WriteReport& report = written.value();
  if (report.photo_fallback) {
    std::fprintf(stderr,
                 "fs_clipgen: note: no readable pictures in %s; %s uses the procedural desk\n",
                 spec.photo_dir.c_str(), spec.name.c_str());
  }
  std::printf("wrote %s and %s (%d frames)\n", video.c_str(), truth.c_str(), report.frames);
  return 0;
}

int Run(const Args& a) {
  if (a.help) {
    std::fputs(kUsage.data(), stdout);
    return 0;
  }
  if (a.list) {
    for (const cg::ClipSpec& s : cg::StandardSuite()) {
      std::printf("%-26s %3d frames  %s\n", s.name.c_str(), s.frames, s.description.c_str());
    }
    return 0;
  }
  if (a.suite_dir) {
    const std::filesystem::path dir(*a.suite_dir);
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) {
      std::fprintf(stderr, "fs_clipgen: cannot create %s: %s (check the parent is writable)\n",
                   dir.c_str(), ec.message().c_str());
      return kExitFailed;
    }
    for (const cg::ClipSpec& s : cg::StandardSuite(a.seeds)) {
      const int status =
          Write(s, (dir / (s.name + ".avi")).string(), (dir / (s.name + ".csv")).string());
      if (status != 0) return status;
    }
    return 0;
  }
  const cg::ClipSpec spec = SpecFrom(a);
  if (const fs::Status bad = cg::ValidateSpec(spec); !bad.ok()) {
    std::fprintf(stderr, "fs_clipgen: %s\n", bad.message().c_str());
    return kExitUsage;
  }
  const std::string truth =
      a.truth ? *a.truth : std::filesystem::path(*a.out).replace_extension(".csv").string();
  return Write(spec, *a.out, truth);
}

}  // namespace

int main(int argc, char** argv) {
  Parser parser(std::vector<std::string_view>(argv + 1, argv + argc));
  const fs::Result<Args> args = parser.Parse();
  if (!args.ok()) {
    std::fprintf(stderr, "fs_clipgen: %s\n", args.status().message().c_str());
    return kExitUsage;
  }
  // The library reports its own errors; this only keeps, say, std::bad_alloc from aborting.
  try {
    return Run(args.value());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fs_clipgen: %s\n", e.what());
    return kExitFailed;
  }
}
