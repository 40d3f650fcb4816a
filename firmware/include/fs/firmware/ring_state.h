// What the ring says about itself, and what the wearer's commands change (pause, mode, repeat).
//
// The wearer cannot see the ring, so its own state is felt. Every state pattern is made of LONG
// pulses (state.pulse_ms, by default twice the guidance pulse and at least 200 ms: five times an
// alert pulse), so a long buzz always means "the ring is talking about itself", never "move".
// The first pulse names the subject (up: the ring, down: the camera, right: the tool, left: what
// the wearer asked for); the last says how it is (up: going, down: stopped or gone):
//
//   pattern      lines      played when
//   ready        U U        the loop runs and the camera delivers (once, at the first frame)
//   camera_lost  D D D      no frame for state.lost_after_ms (a shorter hiccup only silences the
//                           lines), or no camera at start; again every state.lost_repeat_ms
//   camera_back  D U        frames again after a camera_lost
//   tool_found   R U        the tool came into view (state.tool_events, tool mode)
//   tool_lost    R D        the tool has been out of view for guidance.lost_ms (the same)
//   paused       L D        the wearer paused guidance; also the answer to "repeat" while paused
//                           (every command is answered: "repeat" before any cue plays the mode)
//   resumed      L U        guidance again
//   mode_tool    L R        guiding the tool's tip to the target
//   mode_reach   L L        guiding the finger (the aim point) to the target
//   fault        U D D      a tactor write failed, and the lines answer again
//
// Precedence (scheduler.h): the safety rules (one line at a time, the on-time cap, stop, the loop
// watchdog, the silence on a camera stall) beat every pattern; then state patterns, then the
// out-of-view alert and the contact sequences, then guidance. A cue the policy decides while a
// state pattern plays waits for its end (the newest one; the policy would not repeat it for up to
// guidance.repeat_ms); a direction plays then only if the policy still stands by it
// (Decision::standing), since "ready" lasts 700 ms and the target moves. While paused the ring
// plays state patterns only; vision keeps running, so guidance resumes without a warm-up.
//
// RingState is pure logic on fixed state (no clock, no I/O, no allocation), shared by the board
// loop and the bench, so a replay plays the same patterns at the same moments as the ring.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

#include "fs/firmware/policy.h"
#include "fs/firmware/scheduler.h"

namespace fs::firmware {

// state.*: the wearer's state patterns.
struct StateParams {
  int pulse_ms = 0;  // every state pulse; 0: twice guidance.pulse_ms, at least 200 (Resolved)
  int gap_ms = 150;
  bool tool_events = false;     // play tool_found / tool_lost (some wearers find them noise)
  int lost_after_ms = 1000;     // camera_lost once frames have been missing this long
  int lost_repeat_ms = 10'000;  // camera_lost again this often while the camera stays away
  int found_frames = 3;         // tool_found after the tool is seen on this many frames in a row
};

// pulse_ms = 0 made concrete: twice the wearer's guidance pulse, at least 200 ms, at most the
// on-time cap. Validate() checks that the result is at least 1.5x the guidance pulse.
StateParams Resolved(const StateParams& params, int guidance_pulse_ms, int max_on_ms);

bool IsStateCue(Cue cue);
// The lines of a state cue, in order (empty for any other cue): the table above.
std::span<const int8_t> StateLines(Cue state);
// The pattern of a state cue, priority kState.
Pattern StatePattern(Cue state, const StateParams& params);
// The ten state cues in the table's order (study, README, tests).
inline constexpr std::array<Cue, 10> kStateCues = {
    Cue::kReady,  Cue::kCameraLost, Cue::kCameraBack, Cue::kToolFound, Cue::kToolLost,
    Cue::kPaused, Cue::kResumed,    Cue::kModeTool,   Cue::kModeReach, Cue::kFault};

// What the wearer (a button gesture), the bench (--press) or the setup page asks of the loop.
enum class Command : uint8_t {
  kPauseToggle,  // short press: pause / resume guidance
  kModeToggle,   // long press: tool mode <-> reach mode
  kRepeat,       // double press: the last cue again
  // The setup page's (web.h): the state asked for, not a toggle (the fitter sees the page, the
  // wearer does not); each answered like the toggles (paused, resumed, mode_*), even when
  // already so.
  kPause,
  kResume,
  kModeTool,
  kModeReach,
  // One guidance-length pulse on one tactor (the fitter's wiring test): played even while
  // paused, at the state patterns' priority (guidance and alerts neither cut nor drop it), under
  // the same caps as every pattern (scheduler.h). The loop builds it (it knows
  // guidance.pulse_ms); OnCommand ignores it.
  kPulseUp,
  kPulseRight,
  kPulseDown,
  kPulseLeft,
};
const char* CommandName(Command command);
// The tactor line a kPulse* command drives; -1 for every other command.
int PulseLineOf(Command command);
// The bench's and the button's words for a gesture: "short", "long", "double".
std::optional<Command> CommandForPress(std::string_view press);

// At most two patterns come out of one step: a state pattern, then the frame's own cue.
struct Outgoing {
  std::array<Pattern, 2> patterns{};
  int count = 0;
  Cue state = Cue::kNone;  // the state pattern among them, for the record
  Cue cue = Cue::kNone;    // the cue among them (guidance, alert, sequence), for the record
  std::span<const Pattern> list() const { return std::span(patterns).first(count); }
};

class RingState {
 public:
  // `lost_ms`: guidance.lost_ms, how long the tool may be out of view before tool_lost.
  RingState(const StateParams& params, Mode mode, int lost_ms);

  // A processed frame and the policy's decision on it: ready / camera_back on the first frame
  // (after a loss), tool events, and the decision's pattern unless paused.
  Outgoing OnFrame(const Decision& decision, bool tool_seen, int64_t t_us);
  // A turn of the loop without a frame (the camera stalled, failed, or is not there yet) since
  // `since_us`: camera_lost once that is lost_after_ms ago, then every lost_repeat_ms. Call
  // after silencing the lines.
  Outgoing OnNoFrame(int64_t t_us, int64_t since_us);
  // A command: its answer (paused, resumed, mode_*, or the repeated cue). After kModeToggle the
  // caller switches the pipeline to mode().
  Outgoing OnCommand(Command command, int64_t t_us);
  // Tactor writes work again after a refused one.
  Outgoing OnTactorsBack(int64_t t_us);
  // The setup page's "play this pattern" (the fitter checks the wearer knows it): `state`'s
  // pattern, played even while paused, with a cue decided meanwhile waiting for its end like
  // after any state pattern. Nothing else changes (playing "paused" does not pause). Empty for
  // a cue that is not a state cue.
  Outgoing OnPlayState(Cue state, int64_t t_us);

  bool paused() const { return paused_; }
  Mode mode() const { return mode_; }
  bool camera_lost() const { return camera_lost_; }

 private:
  void AddState(Outgoing& out, Cue state, int64_t t_us);

  StateParams p_;
  Mode mode_;
  int64_t lost_us_;
  bool paused_ = false;
  bool ready_played_ = false;
  bool camera_lost_ = false;  // camera_lost said, camera_back not yet
  int64_t lost_played_us_ = 0;
  // Tool events: frames in a row with the tool, when it was last seen, and what was last said.
  int tool_frames_ = 0;
  int64_t tool_seen_us_ = -1;
  bool tool_announced_ = false;  // tool_found said and tool_lost not since
  Pattern last_cue_;             // the last guidance or sequence pattern, for kRepeat
  bool have_last_cue_ = false;
  int64_t state_until_us_ = 0;  // the last state pattern plays until then
  Pattern waiting_;             // the newest cue decided while it played
  bool have_waiting_ = false;
};

}  // namespace fs::firmware
