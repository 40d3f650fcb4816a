// fs::scenegen — an evaluation-clip generator with ground truth, written independently of
// tools/clipgen (see README.md): real photographs on a table seen through a moving finger camera,
// a hand-held tool drawn in camera coordinates, an optional red target and red distractors, and
// the camera's own effects (auto exposure, noise, blur, vignetting, rolling shutter, JPEG).
// Everything is a function of Options (the seed included): the same options give the same
// frames and truth on one machine. Host only (OpenCV imgcodecs, videoio). Allocates.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "fs/base/status.h"
#include "fs/bench/truth_file.h"

namespace fs::scenegen {

enum class ToolKind { kSpoon, kFork, kSteel, kDark };
enum class Entry { kCorner, kCentre };  // bottom-right corner (right hand) or bottom centre
enum class MotionMix { kMixed, kFast, kSlow };
// What the tool does to the target at contact (README "Contact events"); kNone: no contact story.
enum class ContactEvent { kNone, kMiss, kBump, kRollLeft, kRollRight };
// How far the tool tip is from the lens in a contact clip: near 62-78 mm, far 100-140 mm.
enum class ContactRange { kFromSeed, kNear, kFar };
// The camera's control settings (README "Camera settings"). The defaults are the model from
// before these options: auto exposure, white balance held, a focus between the tool and world.
enum class ExposureMode { kAuto, kLock };       // auto: gain steps; lock: settled, then held
enum class WhiteBalanceMode { kLock, kAuto };   // auto: R/G and B/G follow the scene's colour
enum class FocusMode { kMid, kNear, kWorld, kAuto };  // auto: hunts between tool and world

inline constexpr int kWidth = 640;
// Background motion in one frame beyond which a planned path is refused (a fast wave is ~40).
inline constexpr double kMaxMotionPx = 120;
inline constexpr int kHeight = 480;
inline constexpr double kFps = 30.0;

struct Options {
  uint64_t seed = 1;
  int frames = 300;
  ToolKind tool = ToolKind::kSpoon;
  Entry entry = Entry::kCorner;
  MotionMix motion = MotionMix::kMixed;
  bool target = false;
  int distractors = 0;
  bool fingers = false;
  ContactEvent event = ContactEvent::kNone;  // anything else implies the target
  ContactRange range = ContactRange::kFromSeed;
  ExposureMode exposure = ExposureMode::kAuto;
  WhiteBalanceMode white_balance = WhiteBalanceMode::kLock;
  FocusMode focus = FocusMode::kMid;
  std::string out;    // the AVI
  std::string truth;  // the truth CSV; empty: beside `out` with the extension .csv
  std::string steps;  // the camera steps CSV (CameraStep); empty: not written
  std::string photos_dir = "/usr/share/doc/opencv-doc/examples/data";
  std::string clip_class;  // the --class preset, if any (for the log line)
};

// The evaluation classes (--class NAME): each has the target and fingers; the photo_* ones 1-2
// distractors, the contact_* ones none and a contact event.
std::vector<std::string> ClassNames();

// The truth label of an event ("miss", "bump", "roll_left", "roll_right"; "none").
const char* EventName(ContactEvent event);

// Parses the command line (argv[0] is skipped). Errors are one line naming the argument and the
// fix, code kInvalidArgument. `help` is set for --help (Options then untouched otherwise).
Status ParseArgs(const std::vector<std::string>& args, Options& out, bool& help);

// The entry point of the hand: (639, 479) for the corner, (319.5, 479) for bottom centre.
cv::Point2d EntryPoint(Entry entry);

// One rendered frame with its exact masks (before any blur) and truth.
struct Frame {
  cv::Mat bgr;          // CV_8UC3, 640x480, as written to the clip
  cv::Mat tool_mask;    // CV_8U 0/255: visible tool pixels (fingers hide what they cover)
  cv::Mat finger_mask;  // CV_8U 0/255
  cv::Mat target_mask;  // CV_8U 0/255: visible target pixels (not the distractors)
  bench::TruthRow truth;
};

// What a contact clip planned (all empty or zero without an event), for tests and the log line.
// World positions are table pixels; the table has kWorldPxPerMm of them per millimetre.
struct ContactInfo {
  ContactEvent event = ContactEvent::kNone;
  double range_mm = 0;      // the tool tip's distance from the lens
  double radius_mm = 0;     // the target's
  double speed_px = 0;      // the background's image speed at the tip at contact, px/frame
  bool hand_stops = false;  // the hand stops after contact (else it goes on)
  int event_frame = -1;     // the first frame labelled with the event
  int end_frame = -1;       // the first frame of the after phase
  std::vector<cv::Point2d> target_world;  // the target's centre on the table, per frame
  std::vector<cv::Point2d> tip_world;     // the table point seen under the tool tip, per frame
  // The tool's pointing direction over the table (unit): forward, seen as up in the image (the
  // tool is parallel to the optical axis; its image comes in from the corner as it is held
  // below and right of the lens).
  std::vector<cv::Point2d> axis_world;
};
inline constexpr double kWorldPxPerMm = 3.2;

// A step of the camera's own control loops: the first frame whose gain differs, how many frames
// the change takes, and the factor each channel's gain is multiplied by over it (exposure: the
// same for all three).
struct CameraStep {
  enum class Kind { kExposure, kWhiteBalance };
  Kind kind = Kind::kExposure;
  int frame = 0;
  int frames = 0;
  double r = 1, g = 1, b = 1;
};
inline constexpr const char* kStepsCsvHeader = "frame,kind,frames,r,g,b";

class Scene {
 public:
  // Loads the photos, builds the table, plans the motion. kNotFound when no photo is found.
  static Result<std::unique_ptr<Scene>> Make(const Options& options);
  ~Scene();
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  int frames() const;
  // Frame i (0 <= i < frames()); a pure function of the options and i.
  void Render(int i, Frame& out) const;
  // The truth's motion_px of frame i without rendering it (the planned camera path).
  double MotionPx(int i) const;
  // The contact plan (ContactInfo's comment); phase and event labels of frame i as the truth has.
  const ContactInfo& contact() const;
  const char* PhaseAt(int i) const;
  const char* EventAt(int i) const;
  // The exposure and white-balance steps the clip has, by frame (none when locked).
  const std::vector<CameraStep>& steps() const;
  // The camera in frame i: the exposure gain, the white balance's channel gains (B, G, R), the
  // Gaussian blur of the tool and of the world (px; the world's before motion blur) and the
  // image's scale about its centre from focusing (1 but with the world or auto focus).
  struct CameraState {
    double gain = 1;
    cv::Vec3f white_balance{1, 1, 1};
    double tool_blur = 0, world_blur = 0, magnification = 1;
  };
  CameraState CameraAt(int i) const;
  // Where table point `world` is seen in frame i (the pose, without the rolling-shutter skew).
  cv::Point2d WorldToImage(int i, cv::Point2d world) const;

  struct Impl;

 private:
  explicit Scene(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Renders the whole clip to options.out (MJPG AVI, 30 fps) and the truth CSV; `contact` (may be
// null) gets the contact plan.
Status WriteClip(const Options& options, ContactInfo* contact = nullptr);

// The program: parses, writes, reports on `out`/`err`. Exit 0 ok, 1 cannot write or read, 2 bad
// arguments.
int Main(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace fs::scenegen
