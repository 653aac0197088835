// The scene argument of `run` and `cache`, apart from app.h: the scene's headers bring
// OpenVDB's, whose static objects would make every command load libopenvdb (skelmorph-mesh,
// the core of `tube` and `blend`, does not).
#pragma once

#include <string>

#include "skelmorph/scene/scene.h"

namespace skelmorph::app {

/// The scene file at `path`, or the embedded demo when `path` is empty.
scene::Scene loadSceneArg(const std::string& path);

}  // namespace skelmorph::app
