// Bindings of python/src/bind_live.cpp (live objects in a DCC: buffers kept frame to frame):
// registered by the module's one call (module.cpp).
#pragma once

#include <pybind11/pybind11.h>

#include "skelmorph/skin/profile.h"

namespace skelmorph::python {

/// The rule of the tube's `profile` and `sides` arguments (a name, a file, a (k, 2) array),
/// kept where skelmorph.tube's is and passed in so that both follow the one rule.
using ProfileArg = skin::Profile (*)(const pybind11::handle& profile, int sides);

/// Adds the class TubeBuilder to module `m`.
void bindLive(pybind11::module_& m, ProfileArg profileArg);

}  // namespace skelmorph::python
