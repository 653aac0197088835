// Bindings of python/src/bind_scene.cpp: registered by the module's one call (module.cpp).
#pragma once

#include <pybind11/pybind11.h>

namespace skelmorph::python {

/// Adds the classes Scene and Frame (after bindMesh: a Frame holds Meshes) to module `m`.
void bindScene(pybind11::module_& m);

}  // namespace skelmorph::python
