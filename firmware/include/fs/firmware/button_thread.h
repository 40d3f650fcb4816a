// The wearer's button on a thread of its own: edges from the GPIO line (drivers::GpioButton),
// gestures from drivers::ButtonGestures, and each gesture's command posted to the loop (short:
// pause/resume, long: switch mode, double: repeat the last cue; ring_state.h). The loop serves
// commands at its next turn, with or without frames, so a press is answered within a frame
// period plus the gesture's own timing (a short press is decided button.double_ms after its
// release, a long one at button.long_ms while still held).
//
// Never blocks the loop: the loop's command queue is a fixed SPSC queue, and this thread is its
// one producer. Nothing is allocated per edge. The thread wakes at the next gesture deadline or
// every 100 ms (to see Stop()).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>

#include "fs/base/status.h"
#include "fs/drivers/button.h"
#include "fs/firmware/counters.h"
#include "fs/firmware/ring_state.h"

namespace fs::firmware {

// Where commands go: the loop (Loop::Post), or a test's recorder. One producer thread.
class CommandSink {
 public:
  virtual ~CommandSink() = default;
  virtual bool Post(Command command) = 0;
};

// What a gesture asks for: the bench's words (CommandForPress) are the gestures' names.
Command CommandFor(drivers::Gesture gesture);

struct ButtonCounters {
  uint64_t edges = 0;     // edges read from the line
  uint64_t gestures = 0;  // gestures decided (each one a command)
  uint64_t bounces = 0;   // edges ignored as bounce
  uint64_t refused = 0;   // commands the loop's queue had no room for
  uint64_t errors = 0;    // failed waits or reads of the line
};

inline constexpr std::array<CounterField<ButtonCounters>, 5> kButtonCounterFields{{
    {"button_edges", &ButtonCounters::edges},
    {"button_gestures", &ButtonCounters::gestures},
    {"button_bounces", &ButtonCounters::bounces},
    {"button_refused", &ButtonCounters::refused},
    {"button_errors", &ButtonCounters::errors},
}};
static_assert(NamesEveryField(kButtonCounterFields));

class ButtonThread {
 public:
  // Start-up. Opens the line (errors as drivers::GpioButton::Open, naming button.*).
  static Result<std::unique_ptr<ButtonThread>> Open(const drivers::ButtonConfig& config,
                                                    CommandSink& sink);
  ~ButtonThread() { Stop(); }
  ButtonThread(const ButtonThread&) = delete;
  ButtonThread& operator=(const ButtonThread&) = delete;

  void Start();
  // Joins the thread (within 100 ms). Safe to call twice.
  void Stop();
  // Read after Stop().
  const ButtonCounters& counters() const { return counters_; }
  const std::string& chip_name() const { return button_->chip_name(); }

 private:
  ButtonThread(std::unique_ptr<drivers::GpioButton> button, const drivers::ButtonConfig& config,
               CommandSink& sink)
      : button_(std::move(button)), gestures_(config), sink_(sink) {}
  void Run();
  void Post(const drivers::ButtonGestures::Out& decided);

  std::unique_ptr<drivers::GpioButton> button_;
  drivers::ButtonGestures gestures_;
  CommandSink& sink_;
  ButtonCounters counters_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace fs::firmware
