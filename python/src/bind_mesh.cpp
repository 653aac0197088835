// skelmorph.Mesh (skin::Mesh, its arrays viewed without copies) and skelmorph.tube (libskin's
// generalized cylinder along a curve).
#include "bind_mesh.h"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "arrays.h"
#include "binding.h"
#include "skelmorph/io/error.h"
#include "skelmorph/morph/closure.h"
#include "skelmorph/morph/frames.h"
#include "skelmorph/skin/mesh.h"
#include "skelmorph/skin/mesh_io.h"
#include "skelmorph/skin/profile.h"
#include "skelmorph/skin/tube.h"
#include "work.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace skelmorph::python {
namespace {

// A read-only view of one of a mesh's arrays, `columns` values of T a row, kept alive by it.
template <class T, class V>
py::array meshView(py::handle self, const std::vector<V>& rows, std::size_t columns) {
  return viewOf(rows.empty() ? nullptr : rows[0].data(), rows.size(), columns, sizeof(V), self);
}

// The read-only property viewing the Mesh's `rows` (meshView), refusing an uninitialised self.
template <class T, class M>
auto meshArray(M skin::Mesh::*rows, std::size_t columns) {
  return [rows, columns](py::handle self) {
    return meshView<T>(self, initialised<skin::Mesh>(self, "Mesh").*rows, columns);
  };
}

// profile: None (the circle of `sides`), a shape's name or a file's, or a (k, 2) array.
skin::ProfileChoice profileArg(const py::handle& profile, int sides) {
  skin::ProfileChoice c;
  c.sides = sides;
  if (profile.is_none()) return c;
  if (py::isinstance<py::str>(profile)) {
    c.name = pathArg(profile.cast<std::string>(), "profile");
    return c;
  }
  const char* expected = "'circle', 'square', a file name or a (k, 2) array";
  const py::array_t<double> a = realArray(profile, "profile", expected, 2);
  if (a.shape(1) != 2)
    throw io::InputError(std::string("profile: expected ") + expected + ", got " +
                         std::to_string(a.shape(1)) + " columns");
  const auto r = a.unchecked<2>();
  c.polygon.emplace();
  for (py::ssize_t i = 0; i < r.shape(0); ++i)
    c.polygon->emplace_back(r(i, 0), r(i, 1));
  return c;
}

skin::Mesh tube(const py::handle& curve, const py::handle& radius, int sides,
                const std::string& caps, const py::handle& profile, int capRings,
                const std::string& uv, bool limitRadius, std::optional<bool> closed) {
  skin::TubeOptions o = tubeOptionsArg(radius, sides, caps, profile, capRings, uv, limitRadius);
  std::vector<morph::Vec3> points = pointsArg(curve, "curve");
  morph::validatePolyline(points, "curve");
  o.closed = closedArg(closed, points);
  skin::Mesh mesh;
  runReleased([&](PythonInterrupter& stop) {
    o.interrupter = &stop;
    const morph::Curve c{points, morph::polylineFrames(points, morph::FrameType::Rpaf, o.closed)};
    mesh = skin::buildTube(c, o);
    skin::checkMeshValues(mesh, "tube");  // what the writers refuse (a UV beyond a float)
  });
  return mesh;
}

}  // namespace

skin::TubeOptions tubeOptionsArg(const py::handle& radius, int sides, const std::string& caps,
                                 const py::handle& profile, int capRings, const std::string& uv,
                                 bool limitRadius, double rotation) {
  skin::TubeOptions o;
  skin::ProfileChoice choice = profileArg(profile, sides);
  choice.rotation = rotation;
  o.profile = skin::resolveProfile(choice);
  o.radius = fieldArg(radius, "radius", true, morph::ScalarField::Interp::Linear);
  o.caps = choiceArg(skin::kCapsNames, caps, "caps");
  o.uvUnits = choiceArg(skin::kUvUnitsNames, uv, "uv");
  skin::requireCapRings(capRings, "cap_rings");
  o.capRings = capRings;
  o.limitRadius = limitRadius;
  return o;
}

bool closedArg(std::optional<bool> closed, const std::vector<morph::Vec3>& points) {
  const bool c = closed ? *closed : morph::isClosed(points);
  if (c && !morph::isClosed(points))
    throw io::InputError("closed=True needs a closed curve (the last point equal to the first)");
  return c;
}

void bindMesh(py::module_& m) {
  using skin::Mesh;
  static_assert(sizeof(std::array<int, 3>) == 12, "packed faces");
  py::class_<Mesh>(m, "Mesh",
                   "A triangle mesh. Arrays are read-only views of its memory (no "
                   "copies): vertices (V, 3) float64, faces (F, 3) int32 (counter-"
                   "clockwise seen from outside), normals (V, 3) float32 (unit, "
                   "outward), uv (V, 2) float32 ((0, 2) when the mesh has none).")
      .def_property_readonly("vertices", meshArray<double>(&Mesh::positions, 3))
      .def_property_readonly("faces", meshArray<int>(&Mesh::triangles, 3))
      .def_property_readonly("normals", meshArray<float>(&Mesh::normals, 3))
      .def_property_readonly("uv", meshArray<float>(&Mesh::uv, 2))
      .def("volume", method(&skin::signedVolume, "Mesh"),
           "Signed enclosed volume (> 0: outward faces).")
      .def("area", method(&skin::surfaceArea, "Mesh"), "Total area of the triangles.")
      .def("__repr__", guarded<Mesh>(
                           [](const Mesh& mesh) {
                             return "<skelmorph.Mesh " + std::to_string(mesh.vertexCount()) +
                                    " vertices, " + std::to_string(mesh.triangleCount()) +
                                    " triangles>";
                           },
                           "Mesh"));
  const skin::TubeOptions d;
  m.def(
      "tube", &tube, "curve"_a, "radius"_a, py::kw_only(), "sides"_a = skin::ProfileChoice{}.sides,
      "caps"_a = std::string(io::nameOf(skin::kCapsNames, d.caps)), "profile"_a = py::none(),
      "cap_rings"_a = d.capRings, "uv"_a = std::string(io::nameOf(skin::kUvUnitsNames, d.uvUnits)),
      "limit_radius"_a = d.limitRadius, "closed"_a = py::none(),
      R"(A generalized cylinder swept along `curve` (an (n, 3) float array), as `skelmorph tube`.

radius: world units, a number or a (k, 2) array of (normalised arc length, radius) rows.
sides: sides of the circle profile. profile: None (circle), "circle", "square", the path
    of a profile file ('y z' lines), or a (k, 2) array of a closed polygon.
caps: "flat", "round" or "none". uv: "world" or "normalized" texture units.
closed: None makes a closed curve (last point = first) a tube closed on itself.
Returns a Mesh (vertices, faces, normals, uv as numpy arrays).)");
}

}  // namespace skelmorph::python
