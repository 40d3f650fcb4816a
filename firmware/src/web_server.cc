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
#include <sys/random.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string_view>
#include <thread>
#include <vector>

#include "fs/firmware/clock.h"
#include "fs/firmware/web.h"
#include "web_page.h"

namespace fs::firmware {

namespace {

constexpr int kWorkerThreads = kMaxStreams + 2;    // streams never starve the page and actions
constexpr int kWebNice = 10;                       // below the loop (the unit runs it at -5)
constexpr int64_t kStreamKeepaliveUs = 1'000'000;  // a still scene is re-sent this often
constexpr const char* kBoundary = "fingersightframe";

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
  Impl(const WebOptions& o, FrameMailbox& m, CommandSink& c)
      : options(o), mailbox(m), commands(c), tokens(o.action_burst) {
    if (!options.now_us) options.now_us = [] { return MonotonicUs(); };
    luma.resize(mailbox.image_bytes());
    rgb.resize(mailbox.image_bytes() * 3);
  }

  WebOptions options;
  FrameMailbox& mailbox;
  CommandSink& commands;
  mg_context* ctx = nullptr;
  std::atomic<bool> stopping{false};
  std::atomic<int> streams{0};

  // The mailbox has one reader: these web threads take turns. The newest JPEG is kept, so every
  // viewer of one publication shares one encode.
  std::mutex read_mutex;
  LoopSnapshot snapshot;
  std::vector<uint8_t> luma;
  std::vector<uint8_t> rgb;
  std::string jpeg;
  uint64_t jpeg_sequence = 0;

  // The page queue has one producer, and the rate limit one bucket.
  std::mutex action_mutex;
  double tokens;
  int64_t refilled_us = -1;

  std::atomic<uint64_t> requests{0}, refused{0}, actions{0}, frames_encoded{0};

  // Handlers.
  int Handle(mg_connection* conn);
  int Page(mg_connection* conn);
  int Frame(mg_connection* conn, const mg_request_info* ri);
  int Stream(mg_connection* conn, const mg_request_info* ri);
  int State(mg_connection* conn);
  int Action(mg_connection* conn, const mg_request_info* ri);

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
    case 429:
      return "Too Many Requests";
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
  if (!mailbox.ReadNewest(snapshot, luma)) return false;
  if (snapshot.sequence != jpeg_sequence) {
    DrawOverlay(snapshot, luma.data(), rgb.data());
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
                  "no action= (pulse, pause, resume or mode) in an x-www-form-urlencoded body");
  }
  const std::string_view a(action);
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
    return Refuse(conn, ri, 400, "action= takes pulse, pause, resume or mode");
  }
  if (!commands.Post(command)) {
    return Refuse(conn, ri, 503, "the loop's command queue is full: try again in a moment");
  }
  ++actions;
  return Send(conn, 200, "application/json",
              nlohmann::json{{"ok", true}, {"command", CommandName(command)}}.dump());
}

WebServer::WebServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

WebServer::~WebServer() { Stop(); }

void WebServer::Stop() {
  if (impl_ == nullptr || impl_->ctx == nullptr) return;
  impl_->stopping.store(true);
  mg_stop(impl_->ctx);  // joins the workers (streams see `stopping` within 100 ms)
  impl_->ctx = nullptr;
  mg_exit_library();
}

WebCounters WebServer::counters() const {
  return {impl_->requests.load(), impl_->refused.load(), impl_->actions.load(),
          impl_->frames_encoded.load()};
}

Result<std::unique_ptr<WebServer>> WebServer::Start(const WebOptions& options,
                                                    FrameMailbox& mailbox, CommandSink& commands) {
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
