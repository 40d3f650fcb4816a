// Where the study's answers come from: the wearer's arrow keys on a terminal, or a script of
// words (tests and scripted runs). Directions are the tactor lines: 0 up, 1 right, 2 down, 3 left.
// Every call happens on the study's one thread.
#pragma once

#include <termios.h>

#include <csignal>
#include <istream>
#include <memory>
#include <optional>
#include <string>

#include "fs/base/status.h"

namespace fs::study {

class AnswerSource {
 public:
  virtual ~AnswerSource() = default;
  // Blocks (no time limit) until the next answer. nullopt when the input ended, the wearer quit
  // or the run was interrupted; StopReason() then says which.
  virtual std::optional<int> Next() = 0;
  // Called when a signal has ended, before Next(): answers given before this point were typed
  // ahead and must not count for the signal just felt. A script keeps them.
  virtual void DiscardTypedAhead() {}
  // The state study's answers: the next word or typed line as given (the study parses it).
  // nullopt as for Next(). Sources that only know directions end here.
  virtual std::optional<std::string> NextWord() { return std::nullopt; }
  // Why Next() returned nullopt, for the error message ("input ended", "quit", ...).
  virtual std::string StopReason() const { return "input ended"; }
};

// Words separated by whitespace: "up right down left" or "u r d l" (any case); "q" or "quit"
// ends the run. An unknown word stops the run and StopReason() names it. NextWord() hands over
// any word but "q" / "quit".
class ScriptedAnswers final : public AnswerSource {
 public:
  explicit ScriptedAnswers(std::istream& in) : in_(in) {}
  std::optional<int> Next() override;
  std::optional<std::string> NextWord() override;
  std::string StopReason() const override { return reason_; }

 private:
  std::istream& in_;
  int words_ = 0;
  std::string reason_ = "input ended";
};

// The arrow keys of a terminal (ESC [ A/B/C/D, or ESC O A.. in application mode); 'q', Ctrl-C
// and Ctrl-D quit; other keys are ignored. While it exists the terminal is in raw mode (no echo,
// no line buffering, Ctrl-C and Ctrl-Z as plain keys) and SIGINT, SIGTERM, SIGHUP and SIGQUIT
// end the input instead of the process, so the caller's clean-up (tactors off) runs. The
// destructor restores the terminal and the previous signal handlers, also when an exception
// unwinds. One instance at a time.
//
// OpenLines() is the state study's terminal: the terminal keeps its line editing and echo (the
// wearer types a name or a number and Enter); NextWord() returns each non-empty line, trimmed;
// "q" quits, Ctrl-D ends the input, and the same signals (Ctrl-C is SIGINT here) end it instead
// of the process. Next() is not for this mode.
class TerminalAnswers final : public AnswerSource {
 public:
  // Fails when fd is not a terminal (pipe the answers as words instead) or one is already open.
  static Result<std::unique_ptr<TerminalAnswers>> Open(int fd);
  static Result<std::unique_ptr<TerminalAnswers>> OpenLines(int fd);
  ~TerminalAnswers() override;
  TerminalAnswers(const TerminalAnswers&) = delete;
  TerminalAnswers& operator=(const TerminalAnswers&) = delete;

  std::optional<int> Next() override;
  std::optional<std::string> NextWord() override;
  void DiscardTypedAhead() override;
  std::string StopReason() const override { return reason_; }

 private:
  static constexpr int kSignalCount = 4;
  explicit TerminalAnswers(int fd, bool lines) : fd_(fd), lines_(lines) {}
  static Result<std::unique_ptr<TerminalAnswers>> OpenMode(int fd, bool lines);
  // Blocks until one byte arrives; nullopt when stopped or the terminal ended (sets reason_;
  // `ended` is the reason when the read finds the end of input).
  std::optional<unsigned char> ReadByte(const char* ended);
  // One byte into the arrow-key decoder: a direction when a sequence completes.
  std::optional<int> Feed(unsigned char byte);
  bool Stopped();  // a quit key or a signal has arrived (sets reason_)

  int fd_;
  bool lines_ = false;  // OpenLines(): cooked terminal, whole lines
  termios saved_{};
  struct sigaction saved_actions_[kSignalCount] = {};
  int escape_state_ = 0;  // 0 none, 1 after ESC, 2 after ESC [ or ESC O
  bool quit_ = false;
  std::string reason_ = "input ended";
};

}  // namespace fs::study
