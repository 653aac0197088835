// Bindings of python/src/bind_convolve.cpp: registered by the module's one call (module.cpp).
#pragma once

#include <pybind11/pybind11.h>

namespace skelmorph::python {

/// Adds the function convolve (after bindMesh: it returns a Mesh) to module `m`.
void bindConvolve(pybind11::module_& m);

}  // namespace skelmorph::python
