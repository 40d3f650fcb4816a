#include "fs/firmware/ring_state.h"

#include <algorithm>

namespace fs::firmware {
namespace {

constexpr int8_t U = LineOf(Tactor::kUp), R = LineOf(Tactor::kRight), D = LineOf(Tactor::kDown),
                 L = LineOf(Tactor::kLeft);

// The table in ring_state.h, in kStateCues order.
constexpr std::array<int8_t, 2> kReadyLines{U, U};
constexpr std::array<int8_t, 3> kCameraLostLines{D, D, D};
constexpr std::array<int8_t, 2> kCameraBackLines{D, U};
constexpr std::array<int8_t, 2> kToolFoundLines{R, U};
constexpr std::array<int8_t, 2> kToolLostLines{R, D};
constexpr std::array<int8_t, 2> kPausedLines{L, D};
constexpr std::array<int8_t, 2> kResumedLines{L, U};
constexpr std::array<int8_t, 2> kModeToolLines{L, R};
constexpr std::array<int8_t, 2> kModeReachLines{L, L};
constexpr std::array<int8_t, 3> kFaultLines{U, D, D};

}  // namespace

std::span<const int8_t> StateLines(Cue state) {
  switch (state) {
    case Cue::kReady:
      return kReadyLines;
    case Cue::kCameraLost:
      return kCameraLostLines;
    case Cue::kCameraBack:
      return kCameraBackLines;
    case Cue::kToolFound:
      return kToolFoundLines;
    case Cue::kToolLost:
      return kToolLostLines;
    case Cue::kPaused:
      return kPausedLines;
    case Cue::kResumed:
      return kResumedLines;
    case Cue::kModeTool:
      return kModeToolLines;
    case Cue::kModeReach:
      return kModeReachLines;
    case Cue::kFault:
      return kFaultLines;
    default:
      return {};
  }
}

StateParams Resolved(const StateParams& params, int guidance_pulse_ms, int max_on_ms) {
  StateParams r = params;
  if (r.pulse_ms == 0) r.pulse_ms = std::min(std::max(200, 2 * guidance_pulse_ms), max_on_ms);
  return r;
}

bool IsStateCue(Cue cue) { return !StateLines(cue).empty(); }

Pattern StatePattern(Cue state, const StateParams& params) {
  Pattern p;
  p.priority = CuePriority::kState;
  p.cue = static_cast<uint8_t>(state);
  for (int8_t line : StateLines(state)) {
    p.steps[p.count++] = {line, static_cast<uint32_t>(params.pulse_ms) * 1000,
                          static_cast<uint32_t>(params.gap_ms) * 1000};
  }
  return p;
}

const char* CommandName(Command command) {
  switch (command) {
    case Command::kPauseToggle:
      return "pause/resume";
    case Command::kModeToggle:
      return "switch mode";
    case Command::kRepeat:
      return "repeat";
    case Command::kPause:
      return "pause";
    case Command::kResume:
      return "resume";
    case Command::kModeTool:
      return "mode tool";
    case Command::kModeReach:
      return "mode reach";
    case Command::kPulseUp:
      return "pulse up";
    case Command::kPulseRight:
      return "pulse right";
    case Command::kPulseDown:
      return "pulse down";
    case Command::kPulseLeft:
      return "pulse left";
  }
  return "?";
}

int PulseLineOf(Command command) {
  switch (command) {
    case Command::kPulseUp:
      return LineOf(Tactor::kUp);
    case Command::kPulseRight:
      return LineOf(Tactor::kRight);
    case Command::kPulseDown:
      return LineOf(Tactor::kDown);
    case Command::kPulseLeft:
      return LineOf(Tactor::kLeft);
    default:
      return -1;
  }
}

std::optional<Command> CommandForPress(std::string_view press) {
  if (press == "short") return Command::kPauseToggle;
  if (press == "long") return Command::kModeToggle;
  if (press == "double") return Command::kRepeat;
  return std::nullopt;
}

RingState::RingState(const StateParams& params, Mode mode, int lost_ms)
    : p_(params), mode_(mode), lost_us_(int64_t{lost_ms} * 1000) {}

void RingState::AddState(Outgoing& out, Cue state, int64_t t_us) {
  const Pattern& p = out.patterns[static_cast<size_t>(out.count++)] = StatePattern(state, p_);
  out.state = state;
  state_until_us_ = t_us + p.DurationUs();
}

Outgoing RingState::OnFrame(const Decision& decision, bool tool_seen, int64_t t_us) {
  Outgoing out;
  if (!ready_played_ || camera_lost_) {
    AddState(out, ready_played_ ? Cue::kCameraBack : Cue::kReady, t_us);
    ready_played_ = true;
    camera_lost_ = false;
  }

  // Tool events: found after found_frames in a row, lost after lost_ms without it. A change
  // while paused (or in reach mode, where no tool is held) is said once the ring speaks again.
  if (tool_seen) {
    ++tool_frames_;
    tool_seen_us_ = t_us;
  } else {
    tool_frames_ = 0;
  }
  // Said only between other state patterns: an event must not cut "ready" or a command's answer.
  if (p_.tool_events && mode_ == Mode::kTool && !paused_ && out.count == 0 &&
      t_us >= state_until_us_) {
    if (!tool_announced_ && tool_frames_ >= p_.found_frames) {
      AddState(out, Cue::kToolFound, t_us);
      tool_announced_ = true;
    } else if (tool_announced_ && !tool_seen && t_us - tool_seen_us_ >= lost_us_) {
      AddState(out, Cue::kToolLost, t_us);
      tool_announced_ = false;
    }
  }

  if (decision.cue != Cue::kNone) {
    last_cue_ = decision.pattern;
    have_last_cue_ = true;
  }
  if (paused_) {
    have_waiting_ = false;
    return out;
  }
  // A direction held back while "ready" played (700 ms) can be stale by its end: the target or
  // the tip moved on. It plays only while the policy still stands by it; a contact's sequence
  // names an event that happened, and waits whatever the policy says now.
  if (have_waiting_ && LineOf(static_cast<Cue>(waiting_.cue)) >= 0 &&
      decision.standing != static_cast<Cue>(waiting_.cue)) {
    have_waiting_ = false;
  }
  // A state pattern would drop the cue (scheduler precedence): it waits for the pattern's end.
  if (decision.cue != Cue::kNone && (out.count > 0 || t_us < state_until_us_)) {
    waiting_ = decision.pattern;
    have_waiting_ = true;
  } else if (decision.cue != Cue::kNone) {
    out.patterns[static_cast<size_t>(out.count++)] = decision.pattern;
    out.cue = decision.cue;
    have_waiting_ = false;
  } else if (have_waiting_ && out.count == 0 && t_us >= state_until_us_) {
    out.patterns[static_cast<size_t>(out.count++)] = waiting_;
    out.cue = static_cast<Cue>(waiting_.cue);
    have_waiting_ = false;
  }
  return out;
}

Outgoing RingState::OnNoFrame(int64_t t_us, int64_t since_us) {
  Outgoing out;
  tool_frames_ = 0;
  if (t_us - since_us < int64_t{p_.lost_after_ms} * 1000) return out;
  if (!camera_lost_ || t_us - lost_played_us_ >= int64_t{p_.lost_repeat_ms} * 1000) {
    AddState(out, Cue::kCameraLost, t_us);
    lost_played_us_ = t_us;
  }
  camera_lost_ = true;
  have_waiting_ = false;  // a cue from before the loss means nothing now
  return out;
}

Outgoing RingState::OnCommand(Command command, int64_t t_us) {
  Outgoing out;
  switch (command) {
    case Command::kPauseToggle:
    case Command::kPause:
    case Command::kResume:
      paused_ = command == Command::kPauseToggle ? !paused_ : command == Command::kPause;
      AddState(out, paused_ ? Cue::kPaused : Cue::kResumed, t_us);
      break;
    case Command::kModeToggle:
    case Command::kModeTool:
    case Command::kModeReach: {
      const Mode next = command == Command::kModeToggle
                            ? (mode_ == Mode::kTool ? Mode::kReach : Mode::kTool)
                            : (command == Command::kModeTool ? Mode::kTool : Mode::kReach);
      if (next != mode_) {
        mode_ = next;
        have_last_cue_ = false;  // a cue of the other mode means nothing now
        have_waiting_ = false;
        tool_announced_ = false;
      }
      AddState(out, mode_ == Mode::kTool ? Cue::kModeTool : Cue::kModeReach, t_us);
      break;
    }
    case Command::kRepeat:
      if (paused_) {
        AddState(out, Cue::kPaused, t_us);  // a press is always answered: still paused
      } else if (have_last_cue_) {
        out.patterns[static_cast<size_t>(out.count++)] = last_cue_;
        out.cue = static_cast<Cue>(last_cue_.cue);
      } else {  // nothing to repeat yet: the mode, so the press is not met with silence
        AddState(out, mode_ == Mode::kTool ? Cue::kModeTool : Cue::kModeReach, t_us);
      }
      break;
    case Command::kPulseUp:
    case Command::kPulseRight:
    case Command::kPulseDown:
    case Command::kPulseLeft:
      break;  // the loop's (PulseLineOf)
  }
  return out;
}

Outgoing RingState::OnPlayState(Cue state, int64_t t_us) {
  Outgoing out;
  if (IsStateCue(state)) AddState(out, state, t_us);
  return out;
}

Outgoing RingState::OnTactorsBack(int64_t t_us) {
  Outgoing out;
  AddState(out, Cue::kFault, t_us);
  return out;
}

}  // namespace fs::firmware
