// The command line of fs_scenegen and the clip writer.
#include <charconv>
#include <cstdio>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/videoio.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "fs/scenegen/scenegen.h"

namespace fs::scenegen {
namespace {

constexpr const char* kUsage =
    "usage: fs_scenegen --seed S --out X.avi [--truth X.csv] [--frames N]\n"
    "                   [--tool spoon|fork|steel|dark] [--entry corner|centre]\n"
    "                   [--motion mixed|fast|slow] [--target] [--distractors N] [--fingers]\n"
    "                   [--event none|miss|bump|roll_left|roll_right] [--range near|far]\n"
    "                   [--class photo_spoon|photo_fork|photo_steel|photo_dark|photo_slow|\n"
    "                            contact_miss|contact_bump|contact_roll_left|contact_roll_right]\n"
    "                   [--photos DIR] [--steps X.steps.csv]\n"
    "                   [--camera-exposure auto|lock] [--camera-wb lock|auto]\n"
    "                   [--camera-focus mid|near|world|auto]\n"
    "Evaluation clips (640x480, 30 fps, MJPG AVI) with ground truth, for scoring only.\n"
    "--class sets tool, motion, --target, --fingers and 1-2 distractors (photo_*) or the event\n"
    "and no distractors (contact_*); flags given too win. --event implies --target and 240\n"
    "frames; --range (the tip 62-78 or 100-140 mm from the lens) defaults to one from the seed.\n"
    "--truth defaults to the clip's name with .csv. --camera-*: the camera's settings (defaults\n"
    "first, the clips from before the options); --steps writes the frames where an exposure or\n"
    "white-balance step begins (frame,kind,frames,r,g,b: each channel's gain factor).\n";

bool ParseInt(const std::string& text, long long lo, long long hi, long long& out) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, out);
  return ec == std::errc() && ptr == end && out >= lo && out <= hi;
}

bool ParseSeed(const std::string& text, uint64_t& out) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, out);
  return ec == std::errc() && ptr == end && !text.empty();
}

Status Bad(const std::string& arg, const std::string& what) {
  return Status::InvalidArgument(arg + ": " + what);
}

bool ParseEvent(const std::string& text, ContactEvent& out) {
  for (ContactEvent e : {ContactEvent::kNone, ContactEvent::kMiss, ContactEvent::kBump,
                         ContactEvent::kRollLeft, ContactEvent::kRollRight}) {
    if (text == EventName(e)) {
      out = e;
      return true;
    }
  }
  return false;
}

// The camera settings' flags: a value from a short list each.
bool ParseCamera(const std::string& a, const std::string& v, Options& o, Status& bad) {
  if (a == "--camera-exposure") {
    if (v == "auto" || v == "lock") {
      o.exposure = v == "auto" ? ExposureMode::kAuto : ExposureMode::kLock;
    } else {
      bad = Bad(a, "unknown setting '" + v + "' (use auto or lock)");
    }
  } else if (a == "--camera-wb") {
    if (v == "auto" || v == "lock") {
      o.white_balance = v == "auto" ? WhiteBalanceMode::kAuto : WhiteBalanceMode::kLock;
    } else {
      bad = Bad(a, "unknown setting '" + v + "' (use lock or auto)");
    }
  } else if (a == "--camera-focus") {
    if (v == "mid") o.focus = FocusMode::kMid;
    else if (v == "near") o.focus = FocusMode::kNear;
    else if (v == "world") o.focus = FocusMode::kWorld;
    else if (v == "auto") o.focus = FocusMode::kAuto;
    else bad = Bad(a, "unknown focus '" + v + "' (use mid, near, world or auto)");
  } else {
    return false;
  }
  return true;
}

const char* KindName(CameraStep::Kind kind) {
  return kind == CameraStep::Kind::kExposure ? "exposure" : "white_balance";
}

Status WriteSteps(const std::string& path, const std::vector<CameraStep>& steps) {
  std::ofstream csv(path);
  if (!csv) {
    return Status::PermissionDenied("cannot write " + path +
                                    " (check that its folder exists and is writable)");
  }
  csv << kStepsCsvHeader << '\n';
  char line[128];
  for (const CameraStep& s : steps) {
    std::snprintf(line, sizeof line, "%d,%s,%d,%.4f,%.4f,%.4f\n", s.frame, KindName(s.kind),
                  s.frames, s.r, s.g, s.b);
    csv << line;
  }
  csv.flush();
  if (!csv) return Status::DataLoss("writing " + path + " failed (disk full?)");
  return Status::Ok();
}

}  // namespace

std::vector<std::string> ClassNames() {
  return {"photo_spoon",  "photo_fork",   "photo_steel",       "photo_dark",        "photo_slow",
          "contact_miss", "contact_bump", "contact_roll_left", "contact_roll_right"};
}

Status ParseArgs(const std::vector<std::string>& args, Options& out, bool& help) {
  help = false;
  Options o;
  // The class preset first, so that explicit flags override it wherever they are.
  for (size_t i = 1; i + 1 < args.size(); ++i) {
    if (args[i] != "--class") continue;
    const std::string& name = args[i + 1];
    o.clip_class = name;
    o.target = true;
    o.fingers = true;
    o.entry = Entry::kCorner;
    o.motion = MotionMix::kMixed;
    if (name == "photo_spoon") {
      o.tool = ToolKind::kSpoon;
    } else if (name == "photo_fork") {
      o.tool = ToolKind::kFork;
    } else if (name == "photo_steel") {
      o.tool = ToolKind::kSteel;
    } else if (name == "photo_dark") {
      o.tool = ToolKind::kDark;
    } else if (name == "photo_slow") {
      o.tool = ToolKind::kSpoon;
      o.motion = MotionMix::kSlow;
    } else if (name.rfind("contact_", 0) == 0 && ParseEvent(name.substr(8), o.event) &&
               o.event != ContactEvent::kNone) {
      o.tool = ToolKind::kSpoon;
    } else {
      return Bad("--class",
                 "unknown class '" + name +
                     "' (use photo_spoon, photo_fork, photo_steel, photo_dark, photo_slow, "
                     "contact_miss, contact_bump, contact_roll_left or contact_roll_right)");
    }
  }
  bool have_seed = false, have_distractors = false, have_frames = false, have_range = false;
  for (size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      help = true;
      return Status::Ok();
    }
    if (a == "--target") { o.target = true; continue; }
    if (a == "--fingers") { o.fingers = true; continue; }
    static const char* const kValued[] = {"--seed",  "--out",    "--truth",  "--frames",
                                          "--tool",  "--entry",  "--motion", "--distractors",
                                          "--class", "--photos", "--event",  "--range",
                                          "--steps", "--camera-exposure", "--camera-wb",
                                          "--camera-focus"};
    bool valued = false;
    for (const char* k : kValued) valued = valued || a == k;
    if (!valued) return Bad(a, "unknown argument (see fs_scenegen --help)");
    if (i + 1 >= args.size()) return Bad(a, "needs a value (e.g. " + a + (a == "--out" ? " clip.avi" : " ...") + ")");
    const std::string& v = args[++i];
    long long n = 0;
    Status bad;
    if (ParseCamera(a, v, o, bad)) {
      if (!bad.ok()) return bad;
    } else if (a == "--steps") {
      o.steps = v;
    } else if (a == "--seed") {
      if (!ParseSeed(v, o.seed)) return Bad(a, "'" + v + "' is not a whole number >= 0 (e.g. --seed 5001)");
      have_seed = true;
    } else if (a == "--out") {
      o.out = v;
    } else if (a == "--truth") {
      o.truth = v;
    } else if (a == "--frames") {
      if (!ParseInt(v, 1, 100000, n)) return Bad(a, "'" + v + "' is not a frame count 1..100000 (e.g. --frames 300)");
      o.frames = static_cast<int>(n);
      have_frames = true;
    } else if (a == "--distractors") {
      if (!ParseInt(v, 0, 8, n)) return Bad(a, "'" + v + "' is not a count 0..8 (e.g. --distractors 2)");
      o.distractors = static_cast<int>(n);
      have_distractors = true;
    } else if (a == "--tool") {
      if (v == "spoon") o.tool = ToolKind::kSpoon;
      else if (v == "fork") o.tool = ToolKind::kFork;
      else if (v == "steel") o.tool = ToolKind::kSteel;
      else if (v == "dark") o.tool = ToolKind::kDark;
      else return Bad(a, "unknown tool '" + v + "' (use spoon, fork, steel or dark)");
    } else if (a == "--entry") {
      if (v == "corner") o.entry = Entry::kCorner;
      else if (v == "centre" || v == "center") o.entry = Entry::kCentre;
      else return Bad(a, "unknown entry '" + v + "' (use corner or centre)");
    } else if (a == "--motion") {
      if (v == "mixed") o.motion = MotionMix::kMixed;
      else if (v == "fast") o.motion = MotionMix::kFast;
      else if (v == "slow") o.motion = MotionMix::kSlow;
      else return Bad(a, "unknown motion '" + v + "' (use mixed, fast or slow)");
    } else if (a == "--photos") {
      o.photos_dir = v;
    } else if (a == "--event") {
      if (!ParseEvent(v, o.event)) {
        return Bad(a, "unknown event '" + v + "' (use none, miss, bump, roll_left or roll_right)");
      }
    } else if (a == "--range") {
      if (v != "near" && v != "far") return Bad(a, "unknown range '" + v + "' (use near or far)");
      o.range = v == "near" ? ContactRange::kNear : ContactRange::kFar;
      have_range = true;
    }
    // --class was applied above.
  }
  if (!have_seed) return Bad("--seed", "is missing (give one, e.g. --seed 5001)");
  if (o.out.empty()) return Bad("--out", "is missing (give the clip to write, e.g. --out clip.avi)");
  if (std::filesystem::path(o.out).extension() != ".avi") {
    return Bad("--out", "'" + o.out + "' does not end in .avi (the clip is MJPG in AVI: name it X.avi)");
  }
  const bool contact = o.event != ContactEvent::kNone;
  if (have_range && !contact) {
    return Bad("--range",
               "only applies to a contact event (add --event miss|bump|roll_left|roll_right)");
  }
  if (contact) o.target = true;
  if (contact && !have_frames) o.frames = 240;
  if (!o.clip_class.empty() && !have_distractors) {
    o.distractors = contact ? 0 : 1 + static_cast<int>(o.seed % 2);
  }
  if (o.truth.empty()) o.truth = std::filesystem::path(o.out).replace_extension(".csv").string();
  out = o;
  return Status::Ok();
}

Status WriteClip(const Options& options, ContactInfo* contact) {
  // The scene first: a refused plan (or no photos) leaves no empty clip behind.
  auto scene = Scene::Make(options);
  if (!scene.ok()) return scene.status();
  std::ofstream csv(options.truth);
  if (!csv) {
    return Status::PermissionDenied("cannot write " + options.truth +
                                    " (check that its folder exists and is writable)");
  }
  cv::VideoWriter writer(options.out, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), kFps,
                         cv::Size(kWidth, kHeight), true);
  if (!writer.isOpened()) {
    return Status::PermissionDenied("cannot write " + options.out +
                                    " (check that its folder exists and is writable)");
  }
  if (contact) *contact = (*scene)->contact();
  csv << bench::kTruthCsvHeader << '\n';
  Frame frame;
  for (int i = 0; i < (*scene)->frames(); ++i) {
    (*scene)->Render(i, frame);
    writer.write(frame.bgr);
    csv << bench::FormatTruthRow(frame.truth) << '\n';
  }
  writer.release();
  csv.flush();
  if (!csv) return Status::DataLoss("writing " + options.truth + " failed (disk full?)");
  if (!options.steps.empty()) return WriteSteps(options.steps, (*scene)->steps());
  return Status::Ok();
}

int Main(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  Options options;
  bool help = false;
  if (const Status s = ParseArgs(args, options, help); !s.ok()) {
    err << "fs_scenegen: " << s.message() << '\n';
    return 2;
  }
  if (help) {
    out << kUsage;
    return 0;
  }
  ContactInfo contact;
  if (const Status s = WriteClip(options, &contact); !s.ok()) {
    err << "fs_scenegen: " << s.message() << '\n';
    return 1;
  }
  out << "wrote " << options.out << " and " << options.truth << " (" << options.frames
      << " frames, seed " << options.seed
      << (options.clip_class.empty() ? "" : ", class " + options.clip_class) << ")\n";
  if (contact.event != ContactEvent::kNone) {
    out << "contact: " << EventName(contact.event) << ", tip " << std::lround(contact.range_mm)
        << " mm from the lens, target radius " << std::round(contact.radius_mm * 10) / 10 << " mm, "
        << std::round(contact.speed_px * 10) / 10 << " px/frame at contact, hand "
        << (contact.hand_stops ? "stops" : "goes on") << ", event frames " << contact.event_frame
        << "-" << contact.end_frame - 1 << "\n";
  }
  return 0;
}

}  // namespace fs::scenegen
