// Bindings of python/src/bind_mesh.cpp: registered by the module's one call (module.cpp).
#pragma once

#include <pybind11/pybind11.h>

#include <optional>
#include <string>
#include <vector>

#include "skelmorph/morph/curve.h"
#include "skelmorph/skin/tube.h"

namespace skelmorph::python {

/// skelmorph.tube's options from its arguments, the one rule of tube() and TubeBuilder (in
/// this order: profile, radius, caps, uv, cap rings); `closed` is the curve's (closedArg).
/// `rotation` (radians about the tangent) turns the profile as a scene's [[tube]] rotation.
skin::TubeOptions tubeOptionsArg(const pybind11::handle& radius, int sides, const std::string& caps,
                                 const pybind11::handle& profile, int capRings,
                                 const std::string& uv, bool limitRadius, double rotation = 0.0);

/// Whether the tube of `points` is closed: `closed` when given, else whether the curve closes
/// (last point = first); closed=True on an open curve is refused.
bool closedArg(std::optional<bool> closed, const std::vector<morph::Vec3>& points);

/// Adds the class Mesh and the function tube to module `m`.
void bindMesh(pybind11::module_& m);

}  // namespace skelmorph::python
