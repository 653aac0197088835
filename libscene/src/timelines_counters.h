// A count for the tests (libscene/src: not installed, not the API).
#pragma once

#include <cstddef>

namespace skelmorph::scene::detail {

/// How many blend-shape mixers (morph::Mixer of a skeleton's key and shapes) libscene has
/// built in this process: one per skeleton with shapes when a scene's Timelines are built
/// (and per "avoid" choice tried), none per evaluated frame (test_scene.cpp holds it).
std::size_t mixersBuilt();

}  // namespace skelmorph::scene::detail
