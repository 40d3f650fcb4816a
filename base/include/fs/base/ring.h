// The ring's fixed vocabulary: its four tactors, in ring order, and the wearer's hand.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace fs {

inline constexpr int kTactorCount = 4;

// Finger-centric, clockwise as the wearer looks along the finger. The value is the tactor's
// line index everywhere (config pins, edge logs, outputs).
enum class Tactor : uint8_t { kUp = 0, kRight = 1, kDown = 2, kLeft = 3 };

inline constexpr int LineOf(Tactor t) { return static_cast<int>(t); }

// "up", "right", "down", "left"; "?" outside 0..3.
inline constexpr const char* TactorName(int line) {
  constexpr std::array<const char*, kTactorCount> kNames = {"up", "right", "down", "left"};
  return line >= 0 && line < kTactorCount ? kNames[static_cast<std::size_t>(line)] : "?";
}

// The hand that holds the tool: its corner of the view is where the tool comes from
// (bottom-right for a right hand, bottom-left for a left hand).
enum class Hand : uint8_t { kRight, kLeft };

}  // namespace fs
