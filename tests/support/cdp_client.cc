#include "support/cdp_client.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

namespace fs::testing {
namespace {

constexpr std::string_view kBase64 =
    "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

int64_t NowMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

Result<std::unique_ptr<CdpBrowser>> CdpBrowser::Launch(const std::string& chromium,
                                                       const std::vector<std::string>& flags) {
  std::string dir = (std::filesystem::temp_directory_path() / "fs_cdp_XXXXXX").string();
  if (::mkdtemp(dir.data()) == nullptr) {
    return Status::FromErrno(errno, "cannot make a folder for the browser's profile");
  }
  std::vector<std::string> args{chromium};
  args.insert(args.end(), flags.begin(), flags.end());
  args.push_back("--remote-debugging-pipe");
  args.push_back("--user-data-dir=" + dir + "/profile");
  args.push_back("about:blank");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);

  // Every descriptor close-on-exec: the browser gets only its fds 0-4, made in the child.
  int to[2], from[2];
  if (::pipe2(to, O_CLOEXEC) != 0) return Status::FromErrno(errno, "cannot make the CDP pipes");
  if (::pipe2(from, O_CLOEXEC) != 0) {
    ::close(to[0]);
    ::close(to[1]);
    return Status::FromErrno(errno, "cannot make the CDP pipes");
  }
  const int log =
      ::open((dir + "/browser.log").c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const int null = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  // A write to a browser that died is an error here, not the test's death by SIGPIPE.
  ::signal(SIGPIPE, SIG_IGN);
  const pid_t pid = ::fork();
  if (pid == 0) {
    // Only async-signal-safe calls: the test has other threads (the loop, the server). Its own
    // process group, so the destructor's kill reaches the renderers too; and it dies with us.
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    // Above 4 first, so that placing one pipe end on fd 3 or 4 cannot close the other.
    const int in = ::fcntl(to[0], F_DUPFD_CLOEXEC, 5);
    const int out = ::fcntl(from[1], F_DUPFD_CLOEXEC, 5);
    if (in < 0 || out < 0 || log < 0 || null < 0 || ::dup2(null, 0) < 0 || ::dup2(log, 1) < 0 ||
        ::dup2(log, 2) < 0 || ::dup2(in, 3) < 0 || ::dup2(out, 4) < 0) {
      ::_exit(126);
    }
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  const int fork_errno = errno;
  ::close(to[0]);
  ::close(from[1]);
  if (log >= 0) ::close(log);
  if (null >= 0) ::close(null);
  if (pid < 0) {
    ::close(to[1]);
    ::close(from[0]);
    std::error_code ignored;
    std::filesystem::remove_all(dir, ignored);
    return Status::FromErrno(fork_errno, "cannot start " + chromium);
  }
  ::setpgid(pid, pid);  // as the child does, in case the kill comes before it ran
  ::fcntl(to[1], F_SETFL, O_NONBLOCK);
  ::fcntl(from[0], F_SETFL, O_NONBLOCK);
  return std::unique_ptr<CdpBrowser>(new CdpBrowser(pid, to[1], from[0], dir));
}

CdpBrowser::~CdpBrowser() {
  ::kill(-pid_, SIGKILL);
  while (::waitpid(pid_, nullptr, 0) < 0 && errno == EINTR) {
  }
  ::close(to_browser_);
  ::close(from_browser_);
  std::error_code ignored;
  std::filesystem::remove_all(dir_, ignored);
}

Status CdpBrowser::Send(const std::string& message, int64_t deadline_ms) {
  size_t sent = 0;
  while (sent < message.size()) {
    pollfd p{to_browser_, POLLOUT, 0};
    const int64_t left = deadline_ms - NowMs();
    if (left <= 0) return Status::DeadlineExceeded("the browser does not read its DevTools pipe");
    if (::poll(&p, 1, static_cast<int>(left)) <= 0) continue;
    const ssize_t n = ::write(to_browser_, message.data() + sent, message.size() - sent);
    if (n < 0 && errno != EAGAIN && errno != EINTR) {
      return Status::Unavailable("the browser closed its DevTools pipe (did it exit? " +
                                 log().substr(0, 2000) + ")");
    }
    if (n > 0) sent += static_cast<size_t>(n);
  }
  return Status::Ok();
}

Result<nlohmann::json> CdpBrowser::Call(std::string_view method, const nlohmann::json& params,
                                        std::string_view session, int timeout_ms) {
  const int id = next_id_++;
  nlohmann::json command = {{"id", id}, {"method", std::string(method)}, {"params", params}};
  if (!session.empty()) command["sessionId"] = std::string(session);
  const int64_t deadline_ms = NowMs() + timeout_ms;
  FS_TRY(Send(command.dump() + '\0', deadline_ms));
  for (;;) {
    for (size_t end = pending_.find('\0'); end != std::string::npos; end = pending_.find('\0')) {
      const nlohmann::json reply =
          nlohmann::json::parse(pending_.begin(), pending_.begin() + static_cast<long>(end),
                                nullptr, /*allow_exceptions=*/false);
      pending_.erase(0, end + 1);
      if (!reply.is_object() || reply.value("id", -1) != id) continue;  // an event
      if (reply.contains("error")) {
        return Status::Unknown(std::string(method) + ": " + reply["error"].dump());
      }
      return reply.value("result", nlohmann::json::object());
    }
    const int64_t left = deadline_ms - NowMs();
    if (left <= 0) {
      return Status::DeadlineExceeded(std::string(method) + ": no reply from the browser in " +
                                      std::to_string(timeout_ms) + " ms");
    }
    pollfd p{from_browser_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left)) <= 0) continue;
    char buf[1 << 16];
    const ssize_t n = ::read(from_browser_, buf, sizeof buf);
    if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR)) {
      return Status::Unavailable(std::string(method) +
                                 ": the browser closed its DevTools pipe (did it exit? " +
                                 log().substr(0, 2000) + ")");
    }
    if (n > 0) pending_.append(buf, static_cast<size_t>(n));
  }
}

Result<std::string> CdpBrowser::OpenPage(int width, int height) {
  FS_TRY_ASSIGN(const nlohmann::json target, Call("Target.createTarget", {{"url", "about:blank"}}));
  FS_TRY_ASSIGN(const nlohmann::json attached,
                Call("Target.attachToTarget",
                     {{"targetId", target.value("targetId", "")}, {"flatten", true}}));
  const std::string session = attached.value("sessionId", "");
  FS_TRY(Call("Emulation.setDeviceMetricsOverride",
              {{"width", width}, {"height", height}, {"deviceScaleFactor", 1}, {"mobile", false}},
              session));
  return session;
}

Result<nlohmann::json> CdpBrowser::Evaluate(std::string_view session, std::string_view expression) {
  FS_TRY_ASSIGN(const nlohmann::json r, Call("Runtime.evaluate",
                                             {{"expression", std::string(expression)},
                                              {"returnByValue", true},
                                              {"awaitPromise", true}},
                                             session));
  if (r.contains("exceptionDetails")) {
    return Status::Unknown("the page threw on `" + std::string(expression) +
                           "`: " + r["exceptionDetails"].dump());
  }
  return r.contains("result") ? r["result"].value("value", nlohmann::json()) : nlohmann::json();
}

Status CdpBrowser::WaitFor(std::string_view session, std::string_view expression, int timeout_ms) {
  const int64_t deadline_ms = NowMs() + timeout_ms;
  std::string last = "false";
  while (NowMs() < deadline_ms) {
    // A failure is kept, not returned: while the page is still loading there is no context.
    const Result<nlohmann::json> v = Evaluate(session, expression);
    if (v.ok() && v.value() == true) return Status::Ok();
    last = v.ok() ? v->dump() : v.status().message();
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return Status::DeadlineExceeded("`" + std::string(expression) + "` not true after " +
                                  std::to_string(timeout_ms) + " ms (last: " + last + ")");
}

Status CdpBrowser::Click(std::string_view session, double x, double y) {
  // The pointer moves there first, as a hand's would; then press and release.
  const std::vector<nlohmann::json> events = {{{"type", "mouseMoved"}, {"x", x}, {"y", y}},
                                              {{"type", "mousePressed"},
                                               {"x", x},
                                               {"y", y},
                                               {"button", "left"},
                                               {"buttons", 1},
                                               {"clickCount", 1}},
                                              {{"type", "mouseReleased"},
                                               {"x", x},
                                               {"y", y},
                                               {"button", "left"},
                                               {"buttons", 0},
                                               {"clickCount", 1}}};
  for (const nlohmann::json& e : events) FS_TRY(Call("Input.dispatchMouseEvent", e, session));
  return Status::Ok();
}

Result<std::string> CdpBrowser::Screenshot(std::string_view session) {
  FS_TRY_ASSIGN(const nlohmann::json shot,
                Call("Page.captureScreenshot", {{"format", "png"}}, session));
  const std::string base64 = shot.value("data", "");
  std::string bytes;
  uint32_t bits = 0;
  int have = 0;
  for (const char c : base64) {
    const size_t v = kBase64.find(c);
    if (v == std::string_view::npos) break;  // '=' padding ends it
    bits = (bits << 6) | static_cast<uint32_t>(v);
    have += 6;
    if (have >= 8) {
      have -= 8;
      bytes.push_back(static_cast<char>((bits >> have) & 0xff));
    }
  }
  return bytes;
}

std::string CdpBrowser::log() const {
  std::ifstream in(dir_ / "browser.log");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace fs::testing
