// The setup page's server (web.h).
//
// Library: civetweb (Debian 12: libcivetweb-dev 1.15; Debian 13: 1.16; both libcivetweb1), not
// cpp-httplib (libcpp-httplib-dev 0.11.4). Debian builds cpp-httplib as a shared library with
// OpenSSL, zlib and brotli compiled in and its class layout set by macros from its .pc file, so
// the ring would carry libssl, libbrotli and an ABI that changes with every upstream release
// (the soname is the version: libcpp-httplib0.11); its -dev package also pulls libssl-dev and
// libbrotli-dev into every build root. civetweb is a plain C library made for embedding: a C ABI
// (soname libcivetweb1), no dependencies beyond libc, Multi-Arch: same (so
// libcivetweb-dev:arm64 coinstalls for the cross build), a fixed worker pool (num_threads) whose
// threads we can lower in priority (init_thread), request-size and timeout options, and it
// serves files only when given a document_root, which we never give.
#include <arpa/inet.h>
#include <civetweb.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/random.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string_view>
#include <thread>
#include <vector>

#include "fs/firmware/clock.h"
#include "fs/firmware/wearer_profile.h"
#include "fs/firmware/web.h"
#include "fs/firmware/aim.h"
#include "fs/vision/colour_learn.h"
#include "web_page.h"

namespace fs::firmware {

namespace {

constexpr int kWorkerThreads = kMaxStreams + 2;    // streams never starve the page and actions
constexpr int kWebNice = 10;                       // below the loop (the unit runs it at -5)
constexpr int64_t kStreamKeepaliveUs = 1'000'000;  // a still scene is re-sent this often
constexpr const char* kBoundary = "fingersightframe";
// The profile's comment line for the mounting (the colour's is WriteTargetColour's).
constexpr std::string_view kMountingMarker = "# fingersight setup page (mounting):";
constexpr int64_t kStopWakeUs = 20'000;  // Stop(): a wake-up connection this often

// The message civetweb logged while mg_start ran on this thread (why it could not listen).
thread_local std::string g_start_error;

const char* ToolName(vision::ToolState s) {
  switch (s) {
    case vision::ToolState::kNone:
      return "none";
    case vision::ToolState::kTracking:
      return "tracking";
    case vision::ToolState::kHeld:
      return "held";
  }
  return "?";
}

bool SameToken(std::string_view a, std::string_view b) {
  // Constant time in the content: a wrong token's prefix is not timed out of the server.
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

}  // namespace

struct WebServer::Impl {
  Impl(const WebOptions& o, FrameMailbox& m, PageSink& c)
      : options(o), mailbox(m), commands(c), tokens(o.action_burst) {
    if (!options.now_us) options.now_us = [] { return MonotonicUs(); };
    luma.resize(mailbox.image_bytes());
    view_u.resize(mailbox.chroma_bytes());
    view_v.resize(mailbox.chroma_bytes());
    rgb.resize(mailbox.image_bytes() * 3);
    learn_luma.resize(mailbox.image_bytes());
    learn_u.resize(mailbox.chroma_bytes());
    learn_v.resize(mailbox.chroma_bytes());
    learn_scratch.resize(vision::ColourLearnBytesNeeded(mailbox.width(), mailbox.height()));
  }

  WebOptions options;
  FrameMailbox& mailbox;
  PageSink& commands;
  mg_context* ctx = nullptr;
  std::atomic<bool> stopping{false};
  std::atomic<int> streams{0};

  // The mailbox has one reader: these web threads take turns. The newest JPEG is kept, so every
  // viewer of one publication shares one encode.
  std::mutex read_mutex;
  LoopSnapshot snapshot;
  std::vector<uint8_t> luma, view_u, view_v;
  std::vector<uint8_t> rgb;
  std::string jpeg;
  uint64_t jpeg_sequence = 0;

  // The page queue has one producer, and the rate limit one bucket.
  std::mutex action_mutex;
  double tokens;
  int64_t refilled_us = -1;

  // The colour learner's view and scratch (start-up sized), and its last result; under
  // action_mutex like every action.
  std::vector<uint8_t> learn_luma, learn_u, learn_v;
  std::vector<std::byte> learn_scratch;
  vision::LearntColour learnt;
  bool have_learnt = false;
  vision::Point learnt_at;  // view pixels

  // The last aim measurement (action=aim), for action=aim_save; under action_mutex.
  AimMeasure aim;
  int aim_frames = 0;  // publications looked at
  bool have_aim = false;

  std::atomic<uint64_t> requests{0}, refused{0}, actions{0}, frames_encoded{0}, stop_wakeups{0};

  // Handlers.
  int Handle(mg_connection* conn);
  int Page(mg_connection* conn);
  int Frame(mg_connection* conn, const mg_request_info* ri);
  int Stream(mg_connection* conn, const mg_request_info* ri);
  int State(mg_connection* conn);
  int Action(mg_connection* conn, const mg_request_info* ri);
  // The colour and mounting actions (under action_mutex, the token checked).
  int Learn(mg_connection* conn, const mg_request_info* ri, std::string_view form);
  int ColourUse(mg_connection* conn, const mg_request_info* ri, bool save);
  int Mounting(mg_connection* conn, const mg_request_info* ri, std::string_view form);
  // The aim calibration on the running loop's publications (aim.h), and saving its result.
  int Aim(mg_connection* conn, const mg_request_info* ri);
  int AimSave(mg_connection* conn, const mg_request_info* ri);
  int Done(mg_connection* conn, const std::string& command, nlohmann::json extra = {});
  // A connection to our own listening port: civetweb's master thread wakes from poll() and sees
  // the stop flag.
  void WakeMaster(int port);

  // Every answer closes its connection (enable_keep_alive no): a worker is never held by an
  // idle phone.
  int Send(mg_connection* conn, int status, const char* type, std::string_view body);
  int Refuse(mg_connection* conn, const mg_request_info* ri, int status, std::string_view why);
  std::string TokenOf(mg_connection* conn, const mg_request_info* ri, std::string_view body);
  bool NewestJpeg(std::string& out, uint64_t& sequence);
  bool TakeActionToken();
};

namespace {

const char* StatusText(int status) {
  switch (status) {
    case 200:
      return "OK";
    case 400:
      return "Bad Request";
    case 403:
      return "Forbidden";
    case 404:
      return "Not Found";
    case 405:
      return "Method Not Allowed";
    case 413:
      return "Payload Too Large";
    case 409:
      return "Conflict";
    case 422:
      return "Unprocessable Content";
    case 429:
      return "Too Many Requests";
    case 500:
      return "Internal Server Error";
    case 503:
      return "Service Unavailable";
  }
  return "Error";
}

int HandleRequest(mg_connection* conn, void* cbdata) {
  return static_cast<WebServer::Impl*>(cbdata)->Handle(conn);
}

// civetweb's own refusals (a request line it cannot parse, headers over max_request_size): one
// line, then its short error page.
int LogHttpError(mg_connection* conn, int status, const char* errmsg) {
  const mg_context* ctx = mg_get_context(conn);
  auto* impl = ctx != nullptr ? static_cast<WebServer::Impl*>(mg_get_user_data(ctx)) : nullptr;
  const mg_request_info* ri = mg_get_request_info(conn);
  if (impl != nullptr) {
    ++impl->refused;
    if (impl->options.log != nullptr) {
      std::fprintf(impl->options.log, "fingersight: web: %d from %s: %s\n", status,
                   ri != nullptr ? ri->remote_addr : "?", errmsg != nullptr ? errmsg : "");
    }
  }
  return 1;  // civetweb sends its error page
}

int LogMessage(const mg_connection* conn, const char* message) {
  if (conn == nullptr) g_start_error = message;  // mg_start's, on the starting thread
  return 1;  // nothing on stderr from the library itself: our lines say it
}

void* LowerThreadPriority(const mg_context*, int /*thread_type*/) {
  // Linux: who = 0 is the calling thread. Raising nice needs no privilege.
  (void)setpriority(PRIO_PROCESS, 0, kWebNice);
  return nullptr;
}

}  // namespace

int WebServer::Impl::Send(mg_connection* conn, int status, const char* type,
                          std::string_view body) {
  mg_printf(conn,
            "HTTP/1.1 %d %s\r\nContent-Type: %s\r\nContent-Length: %zu\r\n"
            "Cache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\n"
            "X-Frame-Options: DENY\r\nConnection: close\r\n\r\n",
            status, StatusText(status), type, body.size());
  mg_write(conn, body.data(), body.size());
  return status;
}

int WebServer::Impl::Refuse(mg_connection* conn, const mg_request_info* ri, int status,
                            std::string_view why) {
  ++refused;
  if (options.log != nullptr) {
    std::fprintf(options.log, "fingersight: web: %d %s %s from %s: %.*s\n", status,
                 ri->request_method, ri->local_uri != nullptr ? ri->local_uri : "?",
                 ri->remote_addr, static_cast<int>(why.size()), why.data());
  }
  std::string body(why);
  body += '\n';
  return Send(conn, status, "text/plain; charset=utf-8", body);
}

std::string WebServer::Impl::TokenOf(mg_connection* conn, const mg_request_info* ri,
                                     std::string_view body) {
  if (const char* h = mg_get_header(conn, "X-FingerSight-Token")) return h;
  char value[128];
  if (!body.empty() && mg_get_var(body.data(), body.size(), "token", value, sizeof value) > 0) {
    return value;
  }
  if (ri->query_string != nullptr && mg_get_var(ri->query_string, std::strlen(ri->query_string),
                                                "token", value, sizeof value) > 0) {
    return value;
  }
  return {};
}

bool WebServer::Impl::NewestJpeg(std::string& out, uint64_t& sequence) {
  std::lock_guard<std::mutex> lock(read_mutex);
  if (!mailbox.ReadNewest(snapshot, luma, view_u, view_v)) return false;
  if (snapshot.sequence != jpeg_sequence) {
    DrawOverlay(snapshot, luma.data(), view_u.data(), view_v.data(), rgb.data());
    if (!EncodeJpeg(rgb.data(), snapshot.width, snapshot.height, jpeg)) return false;
    jpeg_sequence = snapshot.sequence;
    ++frames_encoded;
  }
  out = jpeg;
  sequence = jpeg_sequence;
  return true;
}

bool WebServer::Impl::TakeActionToken() {
  // A token bucket on the injected clock: action_burst at once, actions_per_s sustained.
  const int64_t now = options.now_us();
  if (refilled_us >= 0) {
    tokens =
        std::min<double>(options.action_burst, tokens + static_cast<double>(now - refilled_us) *
                                                            options.actions_per_s / 1e6);
  }
  refilled_us = now;
  if (tokens < 1) return false;
  tokens -= 1;
  return true;
}

int WebServer::Impl::Handle(mg_connection* conn) {
  ++requests;
  const mg_request_info* ri = mg_get_request_info(conn);
  const std::string_view path = ri->local_uri != nullptr ? ri->local_uri : "";
  const std::string_view method = ri->request_method != nullptr ? ri->request_method : "";
  if (path == "/action") {
    if (method != "POST") return Refuse(conn, ri, 405, "/action takes POST");
    return Action(conn, ri);
  }
  const bool known =
      path == "/" || path == "/frame.jpg" || path == "/stream" || path == "/state.json";
  if (!known) return Refuse(conn, ri, 404, "no such page (the page is /)");
  if (method != "GET") return Refuse(conn, ri, 405, "this page takes GET");
  if (ri->content_length > 0) return Refuse(conn, ri, 400, "a GET with a body");
  if (options.view_token && !SameToken(TokenOf(conn, ri, {}), options.token)) {
    return Refuse(conn, ri, 403,
                  "the view needs the token (web.view_token): open /?token=TOKEN, the token "
                  "printed at start and kept in web.token_file");
  }
  if (path == "/") return Page(conn);
  if (path == "/frame.jpg") return Frame(conn, ri);
  if (path == "/stream") return Stream(conn, ri);
  return State(conn);
}

int WebServer::Impl::Page(mg_connection* conn) {
  return Send(conn, 200, "text/html; charset=utf-8", kSetupPage);
}

int WebServer::Impl::Frame(mg_connection* conn, const mg_request_info* ri) {
  std::string jpeg_copy;
  uint64_t sequence = 0;
  if (!NewestJpeg(jpeg_copy, sequence)) {
    return Refuse(conn, ri, 503, "no frame published yet (is the camera delivering?)");
  }
  return Send(conn, 200, "image/jpeg", jpeg_copy);
}

int WebServer::Impl::Stream(mg_connection* conn, const mg_request_info* ri) {
  if (streams.fetch_add(1) >= kMaxStreams) {
    streams.fetch_sub(1);
    return Refuse(conn, ri, 503, "too many live views open (close one, or use /frame.jpg)");
  }
  mg_printf(conn,
            "HTTP/1.1 200 OK\r\nContent-Type: multipart/x-mixed-replace; boundary=%s\r\n"
            "Cache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\n"
            "Connection: close\r\n\r\n",
            kBoundary);
  const int64_t period_us = 1'000'000 / std::max(options.stream_fps, 1);
  uint64_t sent = 0;
  int64_t sent_us = -kStreamKeepaliveUs;
  std::string jpeg_copy;
  while (!stopping.load()) {
    uint64_t sequence = 0;
    const int64_t now = MonotonicUs();
    if (NewestJpeg(jpeg_copy, sequence) &&
        (sequence != sent || now - sent_us >= kStreamKeepaliveUs)) {
      char head[160];
      const int n = std::snprintf(head, sizeof head,
                                  "--%s\r\nContent-Type: image/jpeg\r\nContent-Length: %zu\r\n\r\n",
                                  kBoundary, jpeg_copy.size());
      if (mg_write(conn, head, static_cast<size_t>(n)) <= 0 ||
          mg_write(conn, jpeg_copy.data(), jpeg_copy.size()) <= 0 ||
          mg_write(conn, "\r\n", 2) <= 0) {
        break;  // the viewer went away
      }
      sent = sequence;
      sent_us = now;
    }
    // Short sleeps: Stop() ends the stream within 100 ms.
    for (int64_t slept = 0; slept < period_us && !stopping.load(); slept += 100'000) {
      std::this_thread::sleep_for(
          std::chrono::microseconds(std::min<int64_t>(period_us - slept, 100'000)));
    }
  }
  streams.fetch_sub(1);
  return 200;
}

int WebServer::Impl::State(mg_connection* conn) {
  LoopSnapshot s;
  bool published;
  {
    std::lock_guard<std::mutex> lock(read_mutex);
    published = mailbox.ReadNewest(s, {});
  }
  nlohmann::json j;
  j["published"] = published;
  j["sequence"] = s.sequence;
  j["t_ms"] = s.t_us / 1000;
  j["state"] = LoopStateName(s.state);
  j["mode"] = s.mode == Mode::kTool ? "tool" : "reach";
  j["paused"] = s.paused;
  j["camera_lost"] = s.camera_lost;
  nlohmann::json counters;
  for (const CounterField<LoopCounters>& f : kLoopCounterFields)
    counters[std::string(f.name)] = s.counters.*f.member;
  j["counters"] = counters;
  j["last_cue"] = {{"cue", CueName(s.last_cue)},
                   {"t_ms", s.last_cue_us >= 0 ? s.last_cue_us / 1000 : -1}};
  if (s.has_frame) {
    const FrameRecord& r = s.record;
    j["frame"] = {{"index", r.frame},
                  {"tool", ToolName(r.tool)},
                  {"tip", {{"x", r.tip.x}, {"y", r.tip.y}}},
                  {"target", r.target},
                  {"target_xy", {r.target_x, r.target_y}},
                  {"target_area", r.target_area},
                  {"contact", r.contact},
                  {"cue", CueName(r.cue)},
                  {"state_pattern", CueName(r.state)}};
  } else {
    j["frame"] = nullptr;
  }
  const vision::ColourRange& t = s.target_colour;
  j["target_colour"] = {
      {"y", {t.y_min, t.y_max}}, {"u", {t.u_min, t.u_max}}, {"v", {t.v_min, t.v_max}}};
  j["camera"] = {{"width", s.source_width}, {"height", s.source_height}};
  j["view"] = {{"width", mailbox.width()}, {"height", mailbox.height()}};
  return Send(conn, 200, "application/json", j.dump());
}

int WebServer::Impl::Action(mg_connection* conn, const mg_request_info* ri) {
  if (ri->content_length > static_cast<long long>(kMaxBodyBytes)) {
    return Refuse(conn, ri, 413, "the body is over 1024 bytes (an action is a few words)");
  }
  char body[kMaxBodyBytes + 1];
  size_t got = 0;
  while (got < sizeof body) {
    const int n = mg_read(conn, body + got, sizeof body - got);
    if (n <= 0) break;
    got += static_cast<size_t>(n);
  }
  if (got > kMaxBodyBytes) {
    return Refuse(conn, ri, 413, "the body is over 1024 bytes (an action is a few words)");
  }
  const std::string_view form(body, got);
  std::lock_guard<std::mutex> lock(action_mutex);
  if (!TakeActionToken()) {
    return Refuse(conn, ri, 429, "too many actions: wait a second and try again");
  }
  if (!SameToken(TokenOf(conn, ri, form), options.token)) {
    return Refuse(conn, ri, 403,
                  "an action needs the token (X-FingerSight-Token or token=): the one printed at "
                  "start and kept in web.token_file");
  }
  char action[16] = {}, arg[16] = {};
  if (mg_get_var(body, got, "action", action, sizeof action) <= 0) {
    return Refuse(conn, ri, 400,
                  "no action= (pulse, pause, resume, mode, state, learn, colour_use, "
                  "colour_save, mounting, aim or aim_save) in an x-www-form-urlencoded body");
  }
  const std::string_view a(action);
  if (a == "learn") return Learn(conn, ri, form);
  if (a == "colour_use") return ColourUse(conn, ri, /*save=*/false);
  if (a == "colour_save") return ColourUse(conn, ri, /*save=*/true);
  if (a == "mounting") return Mounting(conn, ri, form);
  if (a == "aim") return Aim(conn, ri);
  if (a == "aim_save") return AimSave(conn, ri);
  if (a == "state") {
    if (mg_get_var(body, got, "state", arg, sizeof arg) <= 0) {
      return Refuse(conn, ri, 400, "action=state needs state= (ready, camera_lost, ...)");
    }
    Cue state = Cue::kNone;
    for (Cue c : kStateCues) {
      if (std::string_view(CueName(c)) == arg) state = c;
    }
    if (state == Cue::kNone) {
      return Refuse(conn, ri, 400,
                    "state= takes ready, camera_lost, camera_back, tool_found, tool_lost, paused, "
                    "resumed, mode_tool, mode_reach or fault");
    }
    if (!commands.PlayState(state)) {
      return Refuse(conn, ri, 503, "the loop's command queue is full: try again in a moment");
    }
    return Done(conn, std::string("play ") + CueName(state));
  }
  Command command;
  if (a == "pulse") {
    if (mg_get_var(body, got, "tactor", arg, sizeof arg) <= 0) {
      return Refuse(conn, ri, 400, "action=pulse needs tactor=up|right|down|left");
    }
    const std::string_view t(arg);
    if (t == "up")
      command = Command::kPulseUp;
    else if (t == "right")
      command = Command::kPulseRight;
    else if (t == "down")
      command = Command::kPulseDown;
    else if (t == "left")
      command = Command::kPulseLeft;
    else
      return Refuse(conn, ri, 400, "tactor= takes up, right, down or left");
  } else if (a == "pause") {
    command = Command::kPause;
  } else if (a == "resume") {
    command = Command::kResume;
  } else if (a == "mode") {
    if (mg_get_var(body, got, "mode", arg, sizeof arg) <= 0) {
      return Refuse(conn, ri, 400, "action=mode needs mode=tool|reach");
    }
    const std::string_view m(arg);
    if (m == "tool")
      command = Command::kModeTool;
    else if (m == "reach")
      command = Command::kModeReach;
    else
      return Refuse(conn, ri, 400, "mode= takes tool or reach");
  } else {
    return Refuse(conn, ri, 400,
                  "action= takes pulse, pause, resume, mode, state, learn, colour_use, "
                  "colour_save, mounting, aim or aim_save");
  }
  if (!commands.Post(command)) {
    return Refuse(conn, ri, 503, "the loop's command queue is full: try again in a moment");
  }
  return Done(conn, CommandName(command));
}

int WebServer::Impl::Done(mg_connection* conn, const std::string& command, nlohmann::json extra) {
  ++actions;
  nlohmann::json j = extra.is_object() ? std::move(extra) : nlohmann::json::object();
  j["ok"] = true;
  j["command"] = command;
  return Send(conn, 200, "application/json", j.dump());
}

namespace {

// A whole number form field in [lo, hi]; false when missing or not one.
bool IntField(std::string_view form, const char* name, int lo, int hi, int& out) {
  char text[12] = {};
  if (mg_get_var(form.data(), form.size(), name, text, sizeof text) <= 0) return false;
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || v < lo || v > hi) return false;
  out = static_cast<int>(v);
  return true;
}

}  // namespace

int WebServer::Impl::Learn(mg_connection* conn, const mg_request_info* ri, std::string_view form) {
  const int w = mailbox.width(), h = mailbox.height();
  int x = 0, y = 0;
  if (!IntField(form, "x", 0, w - 1, x) || !IntField(form, "y", 0, h - 1, y)) {
    return Refuse(conn, ri, 400,
                  "action=learn needs x= and y=, a point of the " + std::to_string(w) + "x" +
                      std::to_string(h) + " view (tap the target on the live view)");
  }
  LoopSnapshot s;
  {
    std::lock_guard<std::mutex> lock(read_mutex);
    if (!mailbox.ReadNewest(s, learn_luma, learn_u, learn_v)) {
      return Refuse(conn, ri, 503, "no frame published yet (is the camera delivering?)");
    }
  }
  // The view is a 4:2:0 frame of its own (frame_mailbox.h): learnt on it, areas in view pixels.
  const vision::YuvView view{
      {learn_luma.data(), w, h, w}, learn_u.data(), learn_v.data(), mailbox.chroma_width(), 1};
  vision::ColourLearnParams params;
  params.min_area = options.target_min_area;
  if (options.target_max_area > 0) params.max_area = options.target_max_area;
  const vision::LearntColour c = vision::LearnColour(view, {x, y}, params, learn_scratch);
  if (!c.ok()) {
    return Refuse(conn, ri, 422,
                  "no colour learnt at (" + std::to_string(x) + ", " + std::to_string(y) +
                      "): " + vision::Describe(c.error) +
                      " (tap the food itself, held close enough to fill a thumbnail, on a plate "
                      "of another colour)");
  }
  learnt = c;
  have_learnt = true;
  learnt_at = {x, y};
  const int px = s.scale * s.scale;  // view pixels to camera pixels
  nlohmann::json j{{"y", {c.y_min, c.y_max}}, {"u", {c.u_min, c.u_max}},
                   {"v", {c.v_min, c.v_max}}, {"at", {x, y}},
                   {"area_px", c.area * px},  {"elsewhere_px", c.elsewhere * px}};
  j["warning"] = c.elsewhere > c.area / 2
                     ? "much else in view has this colour; the ring may take it for the target "
                       "(learn it on a plate of another colour)"
                     : "";
  return Done(conn, "learn", std::move(j));
}

int WebServer::Impl::ColourUse(mg_connection* conn, const mg_request_info* ri, bool save) {
  if (!have_learnt) {
    return Refuse(conn, ri, 409, "no colour learnt yet: tap the target on the live view first");
  }
  const vision::LearntColour& c = learnt;
  if (save) {
    if (options.profile.empty()) {
      return Refuse(conn, ri, 409,
                    "no wearer profile to save into: set wearer.profile in the config (a TOML "
                    "file the service user may write)");
    }
    const std::string where = "on the setup page at (" + std::to_string(learnt_at.x) + ", " +
                              std::to_string(learnt_at.y) + ") of the view";
    if (Status st = WriteTargetColour(options.profile, c.range(), where); !st.ok()) {
      return Refuse(conn, ri, 500, st.message());
    }
  }
  const vision::ColourRange range = c.range();
  if (!commands.SetTargetColour(range)) {
    if (save) {
      return Done(conn, "colour saved", {{"profile", options.profile}, {"live", false}});
    }
    return Refuse(conn, ri, 503, "the loop's command queue is full: try again in a moment");
  }
  if (save) return Done(conn, "colour saved", {{"profile", options.profile}, {"live", true}});
  return Done(conn, "colour used", {{"live", true}});
}

int WebServer::Impl::Aim(mg_connection* conn, const mg_request_info* ri) {
  // The target's offset from the image centre on each new publication for aim_ms, as
  // `fingersight calibrate` takes it on each frame (the loop publishes every publish_every-th
  // frame: fewer samples, the same arithmetic). This worker waits; the loop does not.
  std::vector<double> xs, ys;
  xs.reserve(512);
  ys.reserve(512);
  // Only what is published after the press counts: the newest publication now may be older.
  uint64_t seen = 0;
  {
    LoopSnapshot s;
    std::lock_guard<std::mutex> lock(read_mutex);
    if (mailbox.ReadNewest(s, {})) seen = s.sequence;
  }
  int frames = 0, width = 0;
  const int64_t end_us = MonotonicUs() + int64_t{options.aim_ms} * 1000;
  while (!stopping.load() && MonotonicUs() < end_us) {
    LoopSnapshot s;
    bool got = false;
    {
      std::lock_guard<std::mutex> lock(read_mutex);
      got = mailbox.ReadNewest(s, {});
    }
    if (got && s.has_frame && s.sequence != seen) {
      seen = s.sequence;
      ++frames;
      width = s.source_width;
      if (s.record.target && xs.size() < xs.capacity()) {
        xs.push_back(s.record.target_x - s.source_width / 2);
        ys.push_back(s.record.target_y - s.source_height / 2);
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (frames == 0) return Refuse(conn, ri, 503, "no frame published (is the camera delivering?)");
  const AimMeasure m = MeasureAim(xs, ys, width, options.aim);
  char figures[96];
  std::snprintf(figures, sizeof figures, "target in %d of %d frames, spread %.0f px", m.used,
                frames, m.spread_px);
  if (m.too_few) {
    return Refuse(conn, ri, 422,
                  std::string("too few frames with the target: ") + figures + " (need " +
                      std::to_string(options.aim.min_frames) +
                      "; the wearer points the ring at the red target straight ahead and keeps "
                      "it in view, then measure again)");
  }
  if (m.moved) {
    return Refuse(conn, ri, 422,
                  std::string("the target moved during the measurement: ") + figures +
                      " at 640x480, at most " + std::to_string(options.aim.max_spread_px) +
                      " (hold the ring and the target still, then measure again)");
  }
  aim = m;
  aim_frames = frames;
  have_aim = true;
  return Done(conn, "aim", {{"used", m.used},
                            {"frames", frames},
                            {"dx", std::round(m.dx * 10) / 10},
                            {"dy", std::round(m.dy * 10) / 10},
                            {"spread_px", std::round(m.spread_px * 10) / 10},
                            {"aim_dx", m.aim_dx},
                            {"aim_dy", m.aim_dy},
                            {"zeroed", m.zeroed},
                            {"clamped", m.clamped}});
}

int WebServer::Impl::AimSave(mg_connection* conn, const mg_request_info* ri) {
  if (!have_aim) return Refuse(conn, ri, 409, "no aim measured yet: press Measure first");
  if (options.profile.empty()) {
    return Refuse(conn, ri, 409,
                  "no wearer profile to save into: set wearer.profile in the config (a TOML file "
                  "the service user may write)");
  }
  char note[128];
  std::snprintf(note, sizeof note, "on the setup page: target in %d of %d frames, spread %.1f%s%s",
                aim.used, aim_frames, aim.spread_px, aim.zeroed ? ", zeroed (deadband)" : "",
                aim.clamped ? ", clamped (max)" : "");
  if (Status st = WriteAimProfile(options.profile, aim.aim_dx, aim.aim_dy, note); !st.ok()) {
    return Refuse(conn, ri, 500, st.message());
  }
  // guidance.aim_* are read at start, like the mounting: the running loop keeps its own.
  return Done(conn, "aim saved", {{"profile", options.profile},
                                  {"aim_dx", aim.aim_dx},
                                  {"aim_dy", aim.aim_dy},
                                  {"live", false}});
}

int WebServer::Impl::Mounting(mg_connection* conn, const mg_request_info* ri,
                              std::string_view form) {
  int rotation = -1;
  char mirror[8] = {};
  if (!IntField(form, "rotation", 0, 270, rotation) || rotation % 90 != 0 ||
      mg_get_var(form.data(), form.size(), "mirror", mirror, sizeof mirror) <= 0 ||
      (std::string_view(mirror) != "true" && std::string_view(mirror) != "false")) {
    return Refuse(conn, ri, 400,
                  "action=mounting needs rotation=0|90|180|270 and mirror=true|false");
  }
  if (options.profile.empty()) {
    return Refuse(conn, ri, 409,
                  "no wearer profile to save into: set wearer.profile in the config (a TOML file "
                  "the service user may write)");
  }
  const bool mirrored = std::string_view(mirror) == "true";
  const std::pair<std::string_view, int64_t> values[] = {{"rotation", rotation}};
  const std::pair<std::string_view, bool> flags[] = {{"mirror", mirrored}};
  const std::string line = std::string(kMountingMarker) +
                           " guidance.rotation and guidance.mirror, set on the setup page\n";
  if (Status st =
          UpdateWearerProfile(options.profile, "guidance", values, flags, kMountingMarker, line);
      !st.ok()) {
    return Refuse(conn, ri, 500, st.message());
  }
  return Done(conn, "mounting saved",
              {{"profile", options.profile},
               {"rotation", rotation},
               {"mirror", mirrored},
               {"note", "read at the next start of the ring"}});
}

WebServer::WebServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

WebServer::~WebServer() { Stop(); }

void WebServer::Impl::WakeMaster(int port) {
  // The wildcard addresses are not connectable: their loopback stands in.
  const bool v6 = options.address.find(':') != std::string::npos;
  const std::string& a = options.address;
  const char* host =
      v6 ? (a == "::" ? "::1" : a.c_str()) : (a == "0.0.0.0" ? "127.0.0.1" : a.c_str());
  sockaddr_storage addr{};
  socklen_t len = 0;
  if (v6) {
    auto* a6 = reinterpret_cast<sockaddr_in6*>(&addr);
    a6->sin6_family = AF_INET6;
    a6->sin6_port = htons(static_cast<uint16_t>(port));
    if (inet_pton(AF_INET6, host, &a6->sin6_addr) != 1) return;
    len = sizeof *a6;
  } else {
    auto* a4 = reinterpret_cast<sockaddr_in*>(&addr);
    a4->sin_family = AF_INET;
    a4->sin_port = htons(static_cast<uint16_t>(port));
    if (inet_pton(AF_INET, host, &a4->sin_addr) != 1) return;
    len = sizeof *a4;
  }
  const int fd = ::socket(addr.ss_family, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) return;
  // Non-blocking: a connect in progress is enough to wake poll(); closed at once, so a worker
  // that accepted it (before the flag was seen) reads the end and lets go.
  (void)::connect(fd, reinterpret_cast<const sockaddr*>(&addr), len);
  ::close(fd);
  ++stop_wakeups;
}

void WebServer::Stop() {
  if (impl_ == nullptr || impl_->ctx == nullptr) return;
  impl_->stopping.store(true);
  // mg_stop sets civetweb's stop flag and joins its master thread, which looks at the flag only
  // between poll()s of up to 2 s (SOCKET_TIMEOUT_QUANTUM, compiled into the library; no option
  // changes it). Wake-up connections until it returns end the poll at once; the workers are
  // joined after them (streams see `stopping` within 100 ms).
  std::atomic<bool> stopped{false};
  std::thread waker([this, &stopped] {
    while (!stopped.load()) {
      impl_->WakeMaster(port_);
      SleepUntilUs(MonotonicUs() + kStopWakeUs);
    }
  });
  mg_stop(impl_->ctx);
  stopped.store(true);
  waker.join();
  impl_->ctx = nullptr;
  mg_exit_library();
}

WebCounters WebServer::counters() const {
  return {impl_->requests.load(), impl_->refused.load(), impl_->actions.load(),
          impl_->frames_encoded.load(), impl_->stop_wakeups.load()};
}

Result<std::unique_ptr<WebServer>> WebServer::Start(const WebOptions& options,
                                                    FrameMailbox& mailbox, PageSink& commands) {
  if (options.token.empty()) return Status::InvalidArgument("the setup page needs a token (a bug)");
  auto impl = std::make_unique<Impl>(options, mailbox, commands);
  const bool v6 = options.address.find(':') != std::string::npos;
  const std::string listen =
      (v6 ? "[" + options.address + "]" : options.address) + ":" + std::to_string(options.port);
  const std::string threads = std::to_string(kWorkerThreads);
  const char* mg_options[] = {"listening_ports",
                              listen.c_str(),
                              "num_threads",
                              threads.c_str(),
                              "request_timeout_ms",
                              "10000",
                              "max_request_size",
                              "8192",  // the request line and headers
                              "enable_keep_alive",
                              "no",
                              "enable_directory_listing",
                              "no",
                              nullptr};
  mg_callbacks callbacks{};
  callbacks.http_error = LogHttpError;
  callbacks.log_message = LogMessage;
  callbacks.init_thread = LowerThreadPriority;
  mg_init_library(0);
  g_start_error.clear();
  impl->ctx = mg_start(&callbacks, impl.get(), mg_options);
  if (impl->ctx == nullptr) {
    mg_exit_library();
    return Status::Unavailable("setup page: cannot listen on " + listen +
                               (g_start_error.empty() ? "" : " (" + g_start_error + ")") +
                               ": pick another web.port, or a web.address of this machine");
  }
  mg_set_request_handler(impl->ctx, "/", HandleRequest, impl.get());
  mg_server_port ports[1];
  const int n = mg_get_server_ports(impl->ctx, 1, ports);
  std::unique_ptr<WebServer> server(new WebServer(std::move(impl)));
  server->port_ = n > 0 ? ports[0].port : options.port;
  return server;
}

Result<std::string> MakeToken() {
  uint8_t bytes[16];
  size_t got = 0;
  while (got < sizeof bytes) {
    const ssize_t n = getrandom(bytes + got, sizeof bytes - got, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      return Status::Unavailable(std::string("setup page: no random token: getrandom: ") +
                                 std::strerror(errno));
    }
    got += static_cast<size_t>(n);
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string token;
  for (uint8_t b : bytes) {
    token += kHex[b >> 4];
    token += kHex[b & 0xf];
  }
  return token;
}

Status WriteTokenFile(const std::string& path, const std::string& token) {
  // O_NOFOLLOW: a link planted at the path is not followed; fchmod: a file that was there with
  // a wider mode is narrowed before the token goes in.
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd < 0) {
    return Status::Unavailable("web.token_file: cannot write " + path + ": " +
                               std::strerror(errno) +
                               " (give a path the service user may write, e.g. under "
                               "/var/lib/fingersight with the unit's web drop-in)");
  }
  Status result;
  const std::string line = token + "\n";
  if (::fchmod(fd, 0600) != 0 ||
      ::write(fd, line.data(), line.size()) != static_cast<ssize_t>(line.size())) {
    result =
        Status::Unavailable("web.token_file: cannot write " + path + ": " + std::strerror(errno));
  }
  ::close(fd);
  return result;
}

std::string DefaultTokenFile(const std::string& profile) {
  if (const char* state = std::getenv("STATE_DIRECTORY"); state != nullptr && *state != '\0') {
    // systemd may list several, colon-separated: the first is ours.
    std::string dir(state);
    dir = dir.substr(0, dir.find(':'));
    return dir + "/web-token";
  }
  if (!profile.empty()) {
    const std::filesystem::path p(profile);
    return (p.parent_path().empty() ? std::filesystem::path(".") : p.parent_path()) / "web-token";
  }
  // A bench run from a desktop session: the user's own runtime directory (mode 0700, gone at
  // logout), so `run --web 8080` works with nothing else set.
  if (const char* run = std::getenv("XDG_RUNTIME_DIR"); run != nullptr && *run != '\0') {
    return std::string(run) + "/fingersight-web-token";
  }
  return {};
}

Status ParseWebAddress(const std::string& text, std::string& address, int& port) {
  const auto bad = [&text] {
    return Status::InvalidArgument("--web " + text +
                                   ": takes PORT or ADDR:PORT (e.g. 8080, 0.0.0.0:8080, "
                                   "[::1]:8080), PORT 0..65535");
  };
  std::string addr = address;
  std::string port_text = text;
  if (const size_t colon = text.rfind(':'); colon != std::string::npos) {
    addr = text.substr(0, colon);
    port_text = text.substr(colon + 1);
    if (addr.size() >= 2 && addr.front() == '[' && addr.back() == ']') {
      addr = addr.substr(1, addr.size() - 2);
      in6_addr a6;
      if (inet_pton(AF_INET6, addr.c_str(), &a6) != 1) return bad();
    } else {
      in_addr a4;
      if (inet_pton(AF_INET, addr.c_str(), &a4) != 1) return bad();
    }
  }
  if (port_text.empty() || port_text.size() > 5 ||
      port_text.find_first_not_of("0123456789") != std::string::npos) {
    return bad();
  }
  const int p = std::atoi(port_text.c_str());
  if (p > 65535) return bad();
  address = addr;
  port = p;
  return {};
}

}  // namespace fs::firmware
