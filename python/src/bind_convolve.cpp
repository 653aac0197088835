// skelmorph.convolve: libvdb's convolution surface of curves, meshed, and its .vdb on request.
#include "bind_convolve.h"

#include <pybind11/stl.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "arrays.h"
#include "skelmorph/io/atomic_file.h"
#include "skelmorph/io/error.h"
#include "skelmorph/io/format.h"
#include "skelmorph/io/text.h"
#include "skelmorph/morph/closure.h"
#include "skelmorph/skin/mesh.h"
#include "skelmorph/vdb/convolution.h"
#include "skelmorph/vdb/vdb_io.h"
#include "skelmorph/vdb/velocity.h"
#include "work.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace skelmorph::python {
namespace {

// One (n, 3) array (or nested lists numpy reads as one), or a sequence of them.
std::vector<vdb::ConvolutionCurve> convolutionCurves(const py::handle& curves,
                                                     const morph::ScalarField& radius) {
  py::list items;
  const py::array a = py::isinstance<py::str>(curves) ? noArray() : arrayOf(curves);
  if (a && a.ndim() == 2) {
    items.append(curves);
  } else {
    for (const py::handle& c :
         sequenceArg(curves, "curves", "an (n, 3) float array or a sequence of them"))
      items.append(c);
  }
  if (items.empty()) throw io::InputError("curves: no curve given");
  std::vector<vdb::ConvolutionCurve> cs;
  for (std::size_t k = 0; k < items.size(); ++k) {
    const std::string what = "curves[" + std::to_string(k) + "]";
    std::vector<morph::Vec3> p = pointsArg(items[k], what);
    morph::validatePolyline(p, what.c_str());
    cs.push_back({std::move(p), radius, 1.0});
  }
  return cs;
}

// The .vdb to write, checked as `convolve -o` checks it (a .vdb name, a writable place) and
// more (no NUL byte, not empty); std::nullopt for none.
std::optional<std::string> vdbArg(const std::optional<std::string>& vdb) {
  if (!vdb) return vdb;
  pathArg(*vdb, "vdb");
  if (vdb->empty()) throw io::InputError("vdb: an empty path; give a .vdb file, or None for none");
  try {
    io::requireFormat(*vdb, {io::Format::Vdb}, "grid");
  } catch (const io::InputError& e) {
    throw io::InputError(std::string("vdb: ") + e.what());
  }
  io::requireWritableOutput(*vdb);
  return vdb;
}

// The budget of active voxels (ConvolutionOptions::maxActiveVoxels): a number in (0, the
// library's own limit, 4e8]: a budget lowers the guard (a preview's), never lifts it (NaN,
// infinity and anything above the limit refused).
double maxVoxelsArg(const py::handle& value) {
  const double v = numberArg(value, "max_voxels", "a number > 0");
  const double limit = vdb::ConvolutionOptions{}.maxActiveVoxels;
  if (!(v > 0 && v <= limit))
    throw io::InputError("max_voxels must be a number > 0 and at most the library's limit " +
                         io::exact(limit) + ", got " + py::repr(value).cast<std::string>());
  return v;
}

skin::Mesh convolve(const py::handle& curves, const py::handle& radius, double voxel, double lambda,
                    double adaptivity, const std::optional<std::string>& vdbPath,
                    const std::string& velocity, int frame, const py::handle& maxVoxels) {
  const morph::ScalarField r = fieldArg(radius, "radius", true, morph::ScalarField::Interp::Linear);
  const std::vector<vdb::ConvolutionCurve> cs = convolutionCurves(curves, r);
  vdb::requireAdaptivity(adaptivity, "adaptivity");
  vdb::requireVelocityName(velocity, "velocity");
  const std::optional<std::string> vdb = vdbArg(vdbPath);
  vdb::ConvolutionOptions o;
  o.voxelSize = voxel;
  o.lambda = lambda;
  o.frame = frame;
  o.maxActiveVoxels = maxVoxelsArg(maxVoxels);
  skin::Mesh mesh;
  runReleased([&](PythonInterrupter& stop) {
    o.interrupter = &stop;
    const vdb::ConvolutionGrids grids = vdb::convolve(cs, o);
    // The mesh first, then the .vdb: a stop while meshing leaves no file at all (the .vdb
    // written first stayed), and the .vdb's write removes its temporary when stopped.
    mesh = vdb::meshLevelSet(*grids.surface, adaptivity, 0.0, &stop);
    if (vdb) {
      vdb::VelocityOptions vo;
      vo.name = velocity;
      vo.frame = frame;
      vo.interrupter = &stop;
      vdb::writeConvolution(*vdb, grids, {}, vo, morph::UpAxis::Z, &stop);
    }
  });
  return mesh;
}

}  // namespace

void bindConvolve(py::module_& m) {
  const vdb::ConvolutionOptions d;
  m.def("convolve", &convolve, "curves"_a, "radius"_a, "voxel"_a, py::kw_only(),
        "lambda_"_a = d.lambda, "adaptivity"_a = 0.0, "vdb"_a = py::none(),
        "velocity"_a = vdb::VelocityOptions{}.name, "frame"_a = d.frame,
        "max_voxels"_a = d.maxActiveVoxels,
        R"(The convolution surface of one or more curves, meshed, as `skelmorph convolve`.

curves: an (n, 3) float array or a sequence of them; they blend into one surface.
radius: the surface's radius around each curve (world units, a number or a field).
voxel: voxel size (world units). lambda_: kernel support over radius (> 1).
vdb: if given (a path ending in .vdb), also writes the .vdb file (grids 'surface',
    'density' and a zero velocity grid named `velocity`: letters, digits and '_', not
    'surface' or 'density') exactly as `skelmorph convolve -o VDB` does, once the mesh
    is made. adaptivity: in [0, 1].
max_voxels: refuse (before any work, InputError "voxel size V would need about N active
    voxels ...: use a larger voxel") when the surface would need more active voxels than
    this (a frame peaks at about 14 bytes a voxel): a budget for a preview that must stay
    interactive; the default is the library's.
Returns the level set's Mesh.)");
}

}  // namespace skelmorph::python
