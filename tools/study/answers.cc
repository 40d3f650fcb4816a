#include "fs/study/answers.h"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <array>
#include <cctype>
#include <cerrno>
#include <cstring>

namespace fs::study {
namespace {

std::optional<int> ParseWord(std::string word) {
  for (char& c : word) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (word == "up" || word == "u") return 0;
  if (word == "right" || word == "r") return 1;
  if (word == "down" || word == "d") return 2;
  if (word == "left" || word == "l") return 3;
  return std::nullopt;
}

// The signal handler's state: a flag and a self-pipe that wakes the poll() in Next(). Both are
// process-wide, hence one TerminalAnswers at a time.
constexpr std::array<int, 4> kSignals = {SIGINT, SIGTERM, SIGHUP, SIGQUIT};
volatile std::sig_atomic_t g_signal = 0;
int g_wake[2] = {-1, -1};
bool g_open = false;

extern "C" void OnSignal(int signal) {
  const int saved_errno = errno;
  g_signal = signal;
  if (write(g_wake[1], "!", 1) < 0) {
    // The pipe is full: the poll() wakes anyway.
  }
  errno = saved_errno;
}

const char* SignalName(int signal) {
  switch (signal) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    case SIGHUP:
      return "SIGHUP (the terminal went away)";
    case SIGQUIT:
      return "SIGQUIT";
    default:
      return "a signal";
  }
}

constexpr unsigned char kEscape = 0x1b;
constexpr unsigned char kCtrlC = 0x03;
constexpr unsigned char kCtrlD = 0x04;

}  // namespace

std::optional<int> ScriptedAnswers::Next() {
  std::string word;
  if (!(in_ >> word)) {
    reason_ = "input ended";
    return std::nullopt;
  }
  ++words_;
  if (std::optional<int> direction = ParseWord(word)) return direction;
  if (word == "q" || word == "quit") {
    reason_ = "quit";
  } else {
    reason_ = "unknown answer '" + word + "' (word " + std::to_string(words_) +
              "; use up right down left, or u r d l)";
  }
  return std::nullopt;
}

std::optional<std::string> ScriptedAnswers::NextWord() {
  std::string word;
  if (!(in_ >> word)) {
    reason_ = "input ended";
    return std::nullopt;
  }
  ++words_;
  if (word == "q" || word == "quit") {
    reason_ = "quit";
    return std::nullopt;
  }
  return word;
}

Result<std::unique_ptr<TerminalAnswers>> TerminalAnswers::Open(int fd) {
  return OpenMode(fd, false);
}

Result<std::unique_ptr<TerminalAnswers>> TerminalAnswers::OpenLines(int fd) {
  return OpenMode(fd, true);
}

Result<std::unique_ptr<TerminalAnswers>> TerminalAnswers::OpenMode(int fd, bool lines) {
  if (g_open) return Status::Unavailable("the terminal is already taken by another study");
  if (!isatty(fd)) {
    return Status::FailedPrecondition(
        "answers: input is not a terminal (pipe the answers as words: up right down left, or "
        "u r d l)");
  }
  termios saved{};
  if (tcgetattr(fd, &saved) != 0) {
    return Status::FromErrno(
        errno, std::string("cannot read the terminal settings: ") + std::strerror(errno));
  }
  if (pipe2(g_wake, O_CLOEXEC | O_NONBLOCK) != 0) {
    return Status::FromErrno(errno, std::string("cannot create a pipe: ") + std::strerror(errno));
  }
  // From here the destructor undoes whatever was done.
  std::unique_ptr<TerminalAnswers> t(new TerminalAnswers(fd, lines));
  g_open = true;
  t->saved_ = saved;
  g_signal = 0;
  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  for (size_t i = 0; i < kSignals.size(); ++i) {
    sigaction(kSignals[i], &action, &t->saved_actions_[i]);
  }
  if (lines) return t;  // line editing, echo and Ctrl-C as SIGINT stay as they are
  termios raw = saved;
  raw.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO | ISIG | IEXTEN);
  raw.c_iflag &= ~static_cast<tcflag_t>(IXON | ICRNL);
  raw.c_cc[VMIN] = 1;
  raw.c_cc[VTIME] = 0;
  if (tcsetattr(fd, TCSANOW, &raw) != 0) {
    return Status::FromErrno(
        errno, std::string("cannot put the terminal in raw mode: ") + std::strerror(errno));
  }
  return t;
}

TerminalAnswers::~TerminalAnswers() {
  // TCSAFLUSH drops unread keys, so arrows typed after the end do not land in the shell.
  tcsetattr(fd_, TCSAFLUSH, &saved_);
  for (size_t i = 0; i < kSignals.size(); ++i) sigaction(kSignals[i], &saved_actions_[i], nullptr);
  close(g_wake[0]);
  close(g_wake[1]);
  g_wake[0] = g_wake[1] = -1;
  g_signal = 0;
  g_open = false;
}

bool TerminalAnswers::Stopped() {
  if (quit_) return true;
  if (const int signal = g_signal; signal != 0) {
    reason_ = std::string("interrupted by ") + SignalName(signal);
    return true;
  }
  return false;
}

std::optional<int> TerminalAnswers::Feed(unsigned char byte) {
  if (escape_state_ == 2) {
    escape_state_ = 0;
    switch (byte) {
      case 'A':
        return 0;
      case 'C':
        return 1;
      case 'B':
        return 2;
      case 'D':
        return 3;
      default:
        return std::nullopt;  // another key with a sequence (Home, F1, ...)
    }
  }
  if (escape_state_ == 1) {
    escape_state_ = 0;
    if (byte == '[' || byte == 'O') {
      escape_state_ = 2;
      return std::nullopt;
    }
    // A lone Escape: the byte starts afresh.
  }
  if (byte == kEscape) {
    escape_state_ = 1;
  } else if (byte == 'q' || byte == 'Q' || byte == kCtrlC || byte == kCtrlD) {
    quit_ = true;
    reason_ = byte == 'q' || byte == 'Q' ? "quit"
              : byte == kCtrlC           ? "quit (Ctrl-C)"
                                         : "quit (Ctrl-D)";
  }
  return std::nullopt;
}

std::optional<int> TerminalAnswers::Next() {
  if (lines_) {
    reason_ = "this terminal takes typed lines, not arrow keys (a bug: use NextWord)";
    return std::nullopt;
  }
  while (const std::optional<unsigned char> byte = ReadByte("the terminal was closed")) {
    if (std::optional<int> direction = Feed(*byte)) return direction;
  }
  return std::nullopt;
}

std::optional<unsigned char> TerminalAnswers::ReadByte(const char* ended) {
  for (;;) {
    if (Stopped()) return std::nullopt;
    pollfd fds[2] = {{fd_, POLLIN, 0}, {g_wake[0], POLLIN, 0}};
    if (poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      reason_ = std::string("cannot wait for the terminal: ") + std::strerror(errno);
      return std::nullopt;
    }
    if (fds[1].revents != 0) continue;  // a signal: Stopped() says which
    if ((fds[0].revents & POLLNVAL) != 0) {
      reason_ = "the terminal was closed";
      return std::nullopt;
    }
    if (fds[0].revents == 0) continue;
    unsigned char byte = 0;
    const ssize_t n = read(fd_, &byte, 1);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (n <= 0) {
      reason_ = n == 0 ? std::string(ended)
                       : std::string("cannot read the terminal: ") + std::strerror(errno);
      return std::nullopt;
    }
    return byte;
  }
}

std::optional<std::string> TerminalAnswers::NextWord() {
  std::string line;
  for (;;) {
    const std::optional<unsigned char> byte = ReadByte("input ended (Ctrl-D)");
    if (!byte) return std::nullopt;
    if (*byte != '\n') {
      line += static_cast<char>(*byte);
      continue;
    }
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) {  // an empty line: wait for the answer
      line.clear();
      continue;
    }
    line = line.substr(first, line.find_last_not_of(" \t\r") - first + 1);
    if (line == "q" || line == "Q" || line == "quit") {
      quit_ = true;
      reason_ = "quit";
      return std::nullopt;
    }
    return line;
  }
}

void TerminalAnswers::DiscardTypedAhead() {
  if (lines_) {
    // Whole lines typed during the pattern are dropped, a "q" among them still quits; then the
    // unfinished line goes too.
    for (;;) {
      pollfd fd{fd_, POLLIN, 0};
      if (poll(&fd, 1, 0) <= 0 || (fd.revents & POLLIN) == 0) break;
      char bytes[256];
      const ssize_t n = read(fd_, bytes, sizeof bytes);
      if (n <= 0) break;
      const std::string text(bytes, static_cast<size_t>(n));
      if (text == "q\n" || text == "Q\n" || text == "quit\n") {
        quit_ = true;
        reason_ = "quit";
      }
    }
    tcflush(fd_, TCIFLUSH);
    return;
  }
  for (;;) {
    pollfd fd{fd_, POLLIN, 0};
    if (poll(&fd, 1, 0) <= 0 || (fd.revents & POLLIN) == 0) break;
    unsigned char bytes[64];
    const ssize_t n = read(fd_, bytes, sizeof bytes);
    if (n <= 0) break;
    // Directions typed ahead are dropped; a quit key typed ahead still quits.
    for (ssize_t i = 0; i < n; ++i) (void)Feed(bytes[i]);
  }
  escape_state_ = 0;
}

}  // namespace fs::study
