// The setup page: a small HTTP server for the person who fits the ring (issue 19). Its own
// low-priority threads (civetweb's workers, nice 10) read what the loop published (FrameMailbox)
// and post commands to the loop's page queue (Loop::page_commands()); the loop never waits on
// them. Drawing, JPEG encoding (libturbojpeg), JSON and sockets all happen here.
//
//   GET  /            the page (HTML + plain JS, embedded; no file is ever served from disk)
//   GET  /frame.jpg   the newest published frame, with the tip, target and cue drawn on it
//   GET  /stream      the same as MJPEG (multipart/x-mixed-replace), newest frame only,
//                     at most stream_fps a second; at most kMaxStreams viewers at once
//   GET  /state.json  mode, paused, loop state, counters, the last frame and cue
//   POST /action      action=pulse&tactor=up|right|down|left, action=pause|resume,
//                     action=mode&mode=tool|reach, action=state&state=ready|camera_lost|...
//                     (a state pattern, ring_state.h), action=learn&x=X&y=Y (the target's
//                     colour at view pixel X,Y: the learnt range and the px elsewhere of that
//                     colour, in the JSON answer), action=colour_use (the last learnt range to
//                     the running loop), action=colour_save (into the wearer profile's
//                     [target], and to the loop), action=mounting&rotation=0|90|180|270&
//                     mirror=true|false (into the profile's [guidance]; read at the next
//                     start), action=aim (the aim calibration, aim.h, on the publications of
//                     the next aim_ms: the offsets in the JSON answer), action=aim_save (the
//                     last one into the profile's [guidance] aim_dx, aim_dy; read at the next
//                     start); the token in X-FingerSight-Token or a token= field
//
// Learning runs on the web thread (vision::LearnColour on the newest published view: the
// mailbox keeps its chroma too), with a scratch buffer made at Start. Saving uses the writer
// `calibrate --colour` and `study` use (wearer_profile.h) on options.profile; with none, 409.
//
// Rules: the token (random, MakeToken) for every action, and for the view when view_token;
// 403 without it. Bodies over kMaxBodyBytes: 413. More than action_burst actions at once, or
// more than actions_per_s sustained: 429. Anything else malformed: 400; unknown paths 404. Each
// refusal is one line in the log and nothing else.
#pragma once

#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>

#include "fs/base/status.h"
#include "fs/firmware/aim.h"
#include "fs/firmware/button_thread.h"
#include "fs/firmware/frame_mailbox.h"

namespace fs::firmware {

struct WebOptions {
  std::string address = "127.0.0.1";
  int port = 0;       // 0: any free port (port() says which)
  std::string token;  // required by every action (never empty)
  bool view_token = false;
  int stream_fps = 5;
  int action_burst = 10;            // actions allowed at once ...
  int actions_per_s = 5;            // ... refilled at this rate
  std::function<int64_t()> now_us;  // the rate limit's clock (empty: CLOCK_MONOTONIC)
  std::FILE* log = stderr;          // one line per refused request; nullptr: none
  std::string profile;              // wearer.profile: where colour_save and mounting write
  int target_min_area = 60;         // target.min_area / max_area: bound a learnt region
  int target_max_area = 12000;      // (px at 640x480; 0: the learner's default)
  int aim_ms = 3000;                // how long action=aim watches (the action's worker waits)
  AimParams aim;                    // its deadband, clamp, frames needed and spread bound
};

inline constexpr size_t kMaxBodyBytes = 1024;
inline constexpr int kMaxStreams = 2;

struct WebCounters {
  uint64_t requests = 0;
  uint64_t refused = 0;  // 4xx answers
  uint64_t actions = 0;  // commands the loop's queue took
  uint64_t frames_encoded = 0;
  uint64_t stop_wakeups = 0;  // connections Stop() made to wake civetweb's master thread
};

class WebServer {
 public:
  // Start-up: listens on options.address:options.port and starts the worker threads. Errors
  // (kUnavailable) name the address and the key to change. `mailbox` and `commands` must
  // outlive the server; `commands` is posted to from the web threads one at a time.
  static Result<std::unique_ptr<WebServer>> Start(const WebOptions& options, FrameMailbox& mailbox,
                                                  PageSink& commands);
  ~WebServer();
  WebServer(const WebServer&) = delete;
  WebServer& operator=(const WebServer&) = delete;

  // Ends open streams, joins every worker. Safe to call twice. civetweb's master thread sleeps
  // in poll() for up to 2 s between looks at its stop flag; Stop() wakes it with connections to
  // its own port, so a stop takes about one stream sleep (100 ms), not 2 s.
  void Stop();
  int port() const { return port_; }
  WebCounters counters() const;

  struct Impl;

 private:
  explicit WebServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
  int port_ = 0;
};

// 32 hex digits from getrandom(2). Start-up.
Result<std::string> MakeToken();
// Writes `token` and a newline to `path`, created or replaced with mode 0600 (readable by the
// service user only). Errors name the path and the fix.
Status WriteTokenFile(const std::string& path, const std::string& token);
// Where the token goes when web.token_file is empty: $STATE_DIRECTORY/web-token, else web-token
// beside `profile`, else $XDG_RUNTIME_DIR/fingersight-web-token; empty when none is there.
std::string DefaultTokenFile(const std::string& profile);

// "ADDR:PORT" or "PORT" (run --web): the address kept when only a port is given. Errors name
// the flag's value and the form it takes.
Status ParseWebAddress(const std::string& text, std::string& address, int& port);

// The view's drawing, on an RGB copy of the published luma: the pixels that pass the target's
// colour test in use tinted red (the mask the target is found in; with `u` and `v`, the
// published chroma, else none), the tip as a cross, the target as a circle, the last frame's
// cue as an arrow from the centre, and the tactor diagram (bottom right: the four tactors in
// ring order, the line of a cue or pulse still playing filled). Pure; for the server and tests.
void DrawOverlay(const LoopSnapshot& snapshot, const uint8_t* luma, const uint8_t* u,
                 const uint8_t* v, uint8_t* rgb);
// Where DrawOverlay puts tactor `line`'s disc, and its radius (view pixels): for tests.
struct TactorDisc {
  int x = 0, y = 0, r = 0;
};
TactorDisc TactorDiscOf(const LoopSnapshot& snapshot, int line);
// The RGB image (snapshot.width x height) as a JPEG, into `out`. False when libturbojpeg
// fails.
bool EncodeJpeg(const uint8_t* rgb, int width, int height, std::string& out);

}  // namespace fs::firmware
