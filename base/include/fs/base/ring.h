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

// Where the tool comes into the view: from the bottom corner on the hand's side (the ring worn on
// the side of the finger), or from the middle of the bottom edge (worn on top of it, or a gripper
// as in the ADA frames).
enum class Entry : uint8_t { kCorner, kBottom };

// The point the tool enters the view from. The tip is the tool pixel farthest from it, and the
// tool points from it through the tip.
struct ToolOrigin {
  Hand hand = Hand::kRight;
  Entry entry = Entry::kCorner;
  constexpr ToolOrigin(Hand h = Hand::kRight, Entry e = Entry::kCorner)  // NOLINT: from a Hand
      : hand(h), entry(e) {}
  // Twice its x in a frame `width` wide (the bottom centre of an even width is a half pixel);
  // its y is the bottom row.
  constexpr int TwiceX(int width) const {
    if (entry == Entry::kBottom) return width - 1;
    return hand == Hand::kRight ? 2 * (width - 1) : 0;
  }
};

}  // namespace fs
