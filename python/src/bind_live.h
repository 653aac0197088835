// Bindings of python/src/bind_live.cpp (live objects in a DCC: buffers kept frame to frame):
// registered by the module's one call (module.cpp).
#pragma once

#include <pybind11/pybind11.h>

namespace skelmorph::python {

/// Adds the class TubeBuilder to module `m`.
void bindLive(pybind11::module_& m);

}  // namespace skelmorph::python
