// The memory a frame of a scene takes, estimated before anything is built.
#pragma once

#include <vector>

#include "morph/timeline.h"
#include "scene/scene.h"

namespace scene {

/// About how many bytes one frame takes while it is built and written: its curves, tubes,
/// convolution grids and meshes and preview, the largest over the key frames. `run` keeps
/// no more frames in flight than the machine's memory holds.
double frameBytes(const Scene& s, const std::vector<morph::Timeline>& timelines);

}  // namespace scene
