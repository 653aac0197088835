// Bindings of python/src/bind_mesh.cpp: registered by the module's one call (module.cpp).
#pragma once

#include <pybind11/pybind11.h>

namespace skelmorph::python {

/// Adds the class Mesh and the function tube to module `m`.
void bindMesh(pybind11::module_& m);

}  // namespace skelmorph::python
