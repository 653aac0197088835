// skelmorph.AxialBinding (python/src/bind_axial.cpp): registered by the module's one call.
#pragma once

#include <pybind11/pybind11.h>

namespace skelmorph::python {

/// Adds the class AxialBinding to module `m`.
void bindAxial(pybind11::module_& m);

}  // namespace skelmorph::python
