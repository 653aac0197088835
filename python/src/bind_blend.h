// Bindings of python/src/bind_blend.cpp: registered by the module's one call (module.cpp).
#pragma once

#include <pybind11/pybind11.h>

namespace skelmorph::python {

/// Adds the classes Blender and Mixer to module `m`.
void bindBlend(pybind11::module_& m);

}  // namespace skelmorph::python
