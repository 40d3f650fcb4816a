// The standard suite: the named clips the bench and the tests use, with fixed seeds.
#include <string>
#include <utility>
#include <vector>

#include "fs/clipgen/clipgen.h"
#include "internal.h"

namespace fs::clipgen {

std::vector<ClipSpec> StandardSuite(SeedSet seeds) {
  auto clip = [](std::string name, ClipType type, uint32_t seed, std::string description) {
    ClipSpec s;
    s.name = std::move(name);
    s.type = type;
    s.seed = seed;
    s.description = std::move(description);
    if (internal::IsContact(type) && type != ClipType::kDemo) s.frames = 240;
    s.target = internal::IsContact(type);
    return s;
  };
  std::vector<ClipSpec> suite;
  suite.push_back(clip("checker_spoon_near", ClipType::kChecker, 101,
                       "spoon, near posture (7 cm), waving over a checkerboard"));
  suite.push_back(clip("checker_spoon_far", ClipType::kChecker, 102,
                       "spoon, far posture (10.5 cm): shorter and thinner in the image"));
  suite.back().distance = Distance::kFar;
  suite.push_back(clip("checker_thin_spoon_near", ClipType::kChecker, 103,
                       "thin-necked spoon (neck ~5 px), near"));
  suite.back().tool = ToolKind::kThinSpoon;
  suite.push_back(
      clip("checker_fork_near", ClipType::kChecker, 104, "fork with 3-4 thin tines, near"));
  suite.back().tool = ToolKind::kFork;
  suite.push_back(clip("checker_fork_far", ClipType::kChecker, 105, "fork, far posture"));
  suite.back().tool = ToolKind::kFork;
  suite.back().distance = Distance::kFar;
  suite.push_back(clip("checker_spoon_left_hand", ClipType::kChecker, 106,
                       "left-handed wearer: the tool enters from the bottom-left corner"));
  suite.back().hand = Hand::kLeft;
  suite.push_back(clip("checker_spoon_dim", ClipType::kChecker, 107,
                       "dim room (gain 0.55): lower contrast, relatively more noise"));
  suite.back().light = Light::kDim;
  suite.push_back(clip("photo_spoon_near", ClipType::kPhoto, 108,
                       "waving over real photos instead of a checkerboard"));
  suite.push_back(clip("plain_spoon_near", ClipType::kPlain, 109,
                       "plain tablecloth: no visible motion, the detector must report no tool"));
  suite.push_back(clip("slowing_spoon_near", ClipType::kSlowing, 110,
                       "waving for 4 s, then the hand slows to rest"));
  suite.push_back(clip("static_spoon_near", ClipType::kStatic, 111,
                       "the camera never moves: nothing distinguishes the tool"));
  suite.push_back(clip("contact_miss", ClipType::kContactMiss, 112,
                       "approach a cherry, then the tool passes it without contact"));
  suite.push_back(clip("contact_bump", ClipType::kContactBump, 113,
                       "approach, then the cherry is bumped forward along the tool"));
  suite.push_back(clip("contact_roll_left", ClipType::kContactRollLeft, 114,
                       "approach, then the cherry rolls off to the left of the tip"));
  suite.push_back(clip("contact_roll_right", ClipType::kContactRollRight, 115,
                       "approach, then the cherry rolls off to the right of the tip"));
  suite.push_back(clip("demo", ClipType::kDemo, 116,
                       "sample clip: waving with a cherry in view, approach, roll off left"));
  if (seeds == SeedSet::kScoring) {
    for (ClipSpec& s : suite) s.seed += kScoringSeedOffset;
  }
  return suite;
}

Result<ClipSpec> FindInSuite(std::string_view name) {
  for (ClipSpec& s : StandardSuite()) {
    if (s.name == name) return std::move(s);
  }
  return Status::NotFound("no suite clip is named '" + std::string(name) +
                          "' (fs_clipgen --list shows the names)");
}

}  // namespace fs::clipgen
