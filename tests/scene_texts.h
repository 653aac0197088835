// The scene texts several suites share.
#pragma once

#include <string>

namespace fixtures {

// Two skeletons over frames 1-5 ("arm" bends from a segment into an arc, "leg" keeps its
// shape and writes no curve), then `skins`: the tables of the case.
inline std::string sceneText(const std::string& output, const std::string& skins) {
  return R"(version = 1
[timeline]
frames = [1, 5]
[output]
)" + output +
         R"(
[[skeleton]]
name = "arm"
samples = 20
  [[skeleton.key]]
  frame = 1
  line = { from = [0, 0, 0], to = [2, 0, 0] }
  [[skeleton.key]]
  frame = 5
  arc = { radius = 1, angle = 2 }
[[skeleton]]
name = "leg"
write_curve = false
  [[skeleton.key]]
  frame = 1
  line = { from = [0, 0, 1], to = [0, 1, 1], samples = 10 }
)" + skins;
}

inline constexpr const char* kArmTube =
    "[[tube]]\nname = \"arm_tube\"\nskeleton = \"arm\"\nradius = 0.05\nsides = 8\n";
inline constexpr const char* kLegTube =
    "[[tube]]\nname = \"leg_tube\"\nskeleton = \"leg\"\nradius = 0.05\nsides = 6\n";
inline constexpr const char* kBlob =
    "[[convolution]]\nname = \"blob\"\nskeletons = [\"arm\"]\nradius = 0.1\nvoxel = 0.05\n";

}  // namespace fixtures
