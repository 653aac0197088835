// Internal: frame propagation shared by computeFrames() and encode().
#pragma once

#include <vector>

#include "skelmorph/morph/frames.h"

namespace skelmorph::morph::detail {

struct Propagation {
  std::vector<Quat> frames;  // n edge frames
  std::vector<Quat> q;       // n - 1 progressions R_i^{-1} R_{i+1}
  std::vector<double> alpha, theta, phi;
};

/// Propagates the frames of `type` along validated points and splits each progression
/// into (alpha, theta, phi), theta unwrapped and filled where the binormal is undefined.
Propagation propagate(const std::vector<Vec3>& points, FrameType type);

}  // namespace skelmorph::morph::detail
