// A headless Chromium driven over the DevTools protocol on --remote-debugging-pipe, for the
// setup page's browser test: commands go to the browser's fd 3 and replies and events come back
// on its fd 4, one JSON object per message, each ended by a NUL byte. No WebSocket and no new
// package: the browser is a child process of the test, and every read waits at most a deadline,
// so a browser that hangs fails the test instead of hanging ctest.
//
// One thread only (the test's). Errors are Status values that say what did not answer.
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "fs/base/status.h"

namespace fs::testing {

class CdpBrowser {
 public:
  // Starts `chromium` with `flags`, --remote-debugging-pipe and a fresh --user-data-dir in a
  // temporary folder (its stdout and stderr go to log() there). kUnavailable when the fork or
  // the pipes fail.
  static Result<std::unique_ptr<CdpBrowser>> Launch(const std::string& chromium,
                                                    const std::vector<std::string>& flags);
  // Kills the browser's process group, reaps it and removes the temporary folder.
  ~CdpBrowser();
  CdpBrowser(const CdpBrowser&) = delete;
  CdpBrowser& operator=(const CdpBrowser&) = delete;

  // Sends `method` (to the browser when `session` is empty, else to that attached target) and
  // returns the reply's result; the events that arrive before it are dropped. kDeadlineExceeded
  // after timeout_ms without the reply, kUnavailable when the browser closed the pipe, kUnknown
  // with the protocol's message when the command failed.
  Result<nlohmann::json> Call(std::string_view method, const nlohmann::json& params,
                              std::string_view session = {}, int timeout_ms = 10'000);

  // A new page at about:blank with a width x height CSS pixel viewport, attached flat: the
  // session id for Call. (A new target's viewport is not --window-size: the window's frame is
  // taken off it, and a new tab's size is the browser's own default.)
  Result<std::string> OpenPage(int width, int height);
  // Runtime.evaluate in the page, by value (a promise is awaited); a thrown exception is
  // kUnknown with its text.
  Result<nlohmann::json> Evaluate(std::string_view session, std::string_view expression);
  // Evaluates `expression` every 100 ms until it is true; kDeadlineExceeded after timeout_ms.
  Status WaitFor(std::string_view session, std::string_view expression, int timeout_ms);
  // A left click as a person's (Input.dispatchMouseEvent pressed then released) at (x, y) in the
  // page's CSS pixels.
  Status Click(std::string_view session, double x, double y);
  // The page's viewport as PNG bytes (Page.captureScreenshot, base64 decoded).
  Result<std::string> Screenshot(std::string_view session);

  // What the browser printed so far (for a failure message).
  std::string log() const;

 private:
  CdpBrowser(pid_t pid, int to_browser, int from_browser, std::filesystem::path dir)
      : pid_(pid), to_browser_(to_browser), from_browser_(from_browser), dir_(std::move(dir)) {}
  Status Send(const std::string& message, int64_t deadline_ms);

  pid_t pid_;
  int to_browser_;
  int from_browser_;
  std::filesystem::path dir_;
  std::string pending_;  // bytes read after the last NUL
  int next_id_ = 1;
};

}  // namespace fs::testing
