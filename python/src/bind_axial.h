// skelmorph.AxialBinding (python/src/bind_axial.cpp): registered by the module's one call.
#pragma once

#include <pybind11/pybind11.h>

#include <cstddef>
#include <string>
#include <vector>

#include "skelmorph/morph/frames.h"

namespace skelmorph::python {

/// `value` as `edges` frames: an (edges, 3, 3) float array of rotation matrices (columns T, N,
/// B: Blender.evaluate's and Scene.frame's curve_frames), each a rotation to 1e-6, or
/// io::InputError naming `what` (the shape, or the first frame that is no rotation).
std::vector<morph::Quat> framesArg(const pybind11::handle& value, const std::string& what,
                                   std::size_t edges);

/// Adds the class AxialBinding to module `m`.
void bindAxial(pybind11::module_& m);

}  // namespace skelmorph::python
