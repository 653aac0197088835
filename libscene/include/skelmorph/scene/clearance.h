// Self-intersection of a scene's skins, every frame (docs/closed-loops.md): where a skeleton passes
// through itself, or two skeletons of one convolution skin, closer than the skin reaches.
// Tubes reach r times the profile's extent; convolution skins reach the kernel's support,
// lambda r, where the fields of two parts add and the surfaces merge. skin::findContacts
// (skin/clearance.h) does the geometry; this names skins, skeletons and frames, and picks the
// blend choices of skeletons whose policy is "avoid".
#pragma once

#include <string>
#include <vector>

#include "skelmorph/io/interrupter.h"
#include "skelmorph/scene/evaluate.h"
#include "skelmorph/scene/scene.h"
#include "skelmorph/skin/clearance.h"

namespace skelmorph::scene {

/// One contact of one skin on one frame.
struct SkinContact {
  double frame = 0;
  std::string skin;                  ///< "tube 'NAME'" or "convolution 'NAME'"
  std::string skeletonA, skeletonB;  ///< the skeletons of each side (the same for a fold)
  SelfIntersection policy = SelfIntersection::Warn;  ///< the stricter of the two skeletons'
  skin::Contact where;  ///< arc ranges (world units) and the clearance (< 0)
  std::string tangle;   ///< set instead of `where` when the skin is too tangled to list
};

/// "frame 12: tube 'ring': skeleton 'ring' s 1.2-1.85 and s 4.1-4.7 pass within the skin's
/// reach (clearance -0.031)".
std::string describe(const SkinContact& c);

/// The contacts of every skin at `frame` of curves made by scene::evaluate. `interrupter`
/// (here and below) is polled inside the contact search and between frames and skins: a stop
/// throws io::Interrupted within milliseconds.
std::vector<SkinContact> frameContacts(const Scene& s, const std::vector<morph::Curve>& curves,
                                       double frame, const io::Interrupter* interrupter = nullptr);

/// The contacts over frames first..last (inclusive), in frame order.
std::vector<SkinContact> rangeContacts(const Scene& s, const Timelines& timelines, int first,
                                       int last, const io::Interrupter* interrupter = nullptr);

/// For every skeleton whose policy is Avoid (parents first), the first blend choice, of the
/// scene's own and then method x roll x twist mode, whose whole animation (the scene's frames)
/// leaves no contact in the skins that hold the skeleton; the scene's skeleton options and
/// `timelines` are changed to it. Returns one line per such skeleton: the choice made, or
/// that none keeps it clear (the scene's choice is kept then, and its contacts are reported
/// like "warn"). `timelines` must be those of `s` as it is (buildTimelines(s), or rebuilt
/// with it): a choice is encoded from the keys' resampled points they hold
/// (Timelines::rebuild(s, i, s)), not resampled again.
std::vector<std::string> avoidSelfIntersections(Scene& s, Timelines& timelines,
                                                const io::Interrupter* interrupter = nullptr);

}  // namespace skelmorph::scene