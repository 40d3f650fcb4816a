// The spec's names as the CLI and the CSV spell them, and its validation.
#include <array>
#include <string>
#include <utility>

#include "fs/clipgen/clipgen.h"
#include "internal.h"
#include "script.h"

namespace fs::clipgen {
namespace {

constexpr std::array<std::pair<ClipType, std::string_view>, 10> kClipTypeNames = {{
    {ClipType::kChecker, "checker"},
    {ClipType::kPhoto, "photo"},
    {ClipType::kPlain, "plain"},
    {ClipType::kSlowing, "slowing"},
    {ClipType::kStatic, "static"},
    {ClipType::kContactMiss, "contact_miss"},
    {ClipType::kContactBump, "contact_bump"},
    {ClipType::kContactRollLeft, "contact_roll_left"},
    {ClipType::kContactRollRight, "contact_roll_right"},
    {ClipType::kDemo, "demo"},
}};
constexpr std::array<std::pair<ToolKind, std::string_view>, 3> kToolNames = {
    {{ToolKind::kSpoon, "spoon"}, {ToolKind::kThinSpoon, "thin_spoon"}, {ToolKind::kFork, "fork"}}};
constexpr std::array<std::pair<Distance, std::string_view>, 2> kDistanceNames = {
    {{Distance::kNear, "near"}, {Distance::kFar, "far"}}};
constexpr std::array<std::pair<Light, std::string_view>, 3> kLightNames = {
    {{Light::kNormal, "normal"}, {Light::kDim, "dim"}, {Light::kBright, "bright"}}};
constexpr std::array<std::pair<Hand, std::string_view>, 2> kHandNames = {
    {{Hand::kRight, "right"}, {Hand::kLeft, "left"}}};

template <class E, size_t N>
std::string_view NameOf(const std::array<std::pair<E, std::string_view>, N>& table, E value) {
  for (const auto& [e, name] : table) {
    if (e == value) return name;
  }
  return "?";
}

template <class E, size_t N>
std::optional<E> ValueOf(const std::array<std::pair<E, std::string_view>, N>& table,
                         std::string_view text) {
  for (const auto& [e, name] : table) {
    if (name == text) return e;
  }
  return std::nullopt;
}

}  // namespace

Status ValidateSpec(const ClipSpec& spec) {
  const int min_frames = internal::IsContact(spec.type) ? internal::kMinContactFrames : 1;
  if (spec.frames < min_frames || spec.frames > 100000) {
    return Status::InvalidArgument("frames must be " + std::to_string(min_frames) +
                                   "..100000 for a " + std::string(ToString(spec.type)) +
                                   " clip (got " + std::to_string(spec.frames) + ")");
  }
  if (!(spec.fps >= 1 && spec.fps <= 240)) return Status::InvalidArgument("fps must be 1..240");
  if (spec.width < 64 || spec.width > 4096 || spec.height < 64 || spec.height > 4096 ||
      spec.width % 2 || spec.height % 2) {
    return Status::InvalidArgument("size must be even, 64..4096 on each side (got " +
                                   std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                                   ")");
  }
  return Status::Ok();
}

std::string_view ToString(ClipType type) { return NameOf(kClipTypeNames, type); }
std::string_view ToString(ToolKind tool) { return NameOf(kToolNames, tool); }
std::string_view ToString(Distance distance) { return NameOf(kDistanceNames, distance); }
std::string_view ToString(Light light) { return NameOf(kLightNames, light); }
std::string_view ToString(Hand hand) { return NameOf(kHandNames, hand); }
std::optional<ClipType> ParseClipType(std::string_view text) {
  return ValueOf(kClipTypeNames, text);
}
std::optional<ToolKind> ParseToolKind(std::string_view text) { return ValueOf(kToolNames, text); }
std::optional<Distance> ParseDistance(std::string_view text) {
  return ValueOf(kDistanceNames, text);
}
std::optional<Light> ParseLight(std::string_view text) { return ValueOf(kLightNames, text); }
std::optional<Hand> ParseHand(std::string_view text) { return ValueOf(kHandNames, text); }

}  // namespace fs::clipgen
