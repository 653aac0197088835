// skelmorph.AxialBinding: a mesh's vertices bound to a rest curve (skin::AxialBinding,
// docs/deform.md), deformed by curves of the same point count into new float64 arrays, or
// into the caller's kept (V, 3) float64 / float32 array (`out=`: no positions allocated per
// frame, what a live deform needs; the normals, when bound, are a new array each call). The numbers
// are the C++ call's, bit for bit: the same function writes into the array (float32: each double
// rounded to nearest, as numpy's astype does).
#include "bind_axial.h"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

#include "arrays.h"
#include "skelmorph/io/error.h"
#include "skelmorph/io/text.h"
#include "skelmorph/morph/curve.h"
#include "skelmorph/skin/axial.h"
#include "work.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace skelmorph::python {

namespace {

using morph::Quat;
using morph::Vec3;

constexpr std::size_t kMaxVertices = std::numeric_limits<std::uint32_t>::max();

std::string shapeOf(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t k = 0; k < a.ndim(); ++k)
    s += (k ? ", " : "") + std::to_string(a.shape(k));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// `value` as a float64 array of ndim dimensions whose shape ends in `tail` (any float dtype and
// strides), or io::InputError naming `what` and `expected`.
py::array_t<double> floatArray(const py::handle& value, const std::string& what, int ndim,
                               const std::vector<py::ssize_t>& tail, const char* expected) {
  py::array a;
  try {
    a = py::array::ensure(value);
  } catch (const py::error_already_set&) {
  }
  if (!a)
    throw io::InputError(what + ": expected " + expected + ", got a " +
                         std::string(py::str(value.get_type().attr("__name__"))));
  if (a.dtype().kind() != 'f')
    throw io::InputError(what + ": expected " + expected + ", got dtype " +
                         std::string(py::str(a.dtype())) +
                         " (pass numpy.asarray(x, dtype=float) for integers)");
  bool ok = a.ndim() == ndim;
  for (std::size_t k = 0; ok && k < tail.size(); ++k)
    ok = a.shape(ndim - static_cast<py::ssize_t>(tail.size()) + k) == tail[k];
  if (!ok) throw io::InputError(what + ": expected " + expected + ", got shape " + shapeOf(a));
  return py::array_t<double>::ensure(a);
}

// A 1-D float array of `count` finite values (checked further by the library).
std::vector<double> valuesArg(const py::handle& value, const std::string& what, std::size_t count) {
  const auto a = floatArray(value, what, 1, {}, "a 1-D float array");
  const auto r = a.unchecked<1>();
  if (static_cast<std::size_t>(r.shape(0)) != count)
    throw io::InputError(what + ": " + std::to_string(r.shape(0)) + " values for " +
                         std::to_string(count) + (what == "weights" ? " vertices" : " points"));
  std::vector<double> out(count);
  for (std::size_t k = 0; k < count; ++k)
    out[k] = r(k);
  return out;
}

}  // namespace

// (m, 3, 3) rotation matrices (columns T, N, B, as Blender.evaluate returns them) as frames.
std::vector<Quat> framesArg(const py::handle& value, const std::string& what, std::size_t edges) {
  const auto a = floatArray(value, what, 3, {3, 3}, "an (n - 1, 3, 3) float array of rotations");
  const auto r = a.unchecked<3>();
  if (static_cast<std::size_t>(r.shape(0)) != edges)
    throw io::InputError(what + ": " + std::to_string(r.shape(0)) + " frames for " +
                         std::to_string(edges) + " edges");
  // Each frame alone, in parallel (a live tube's 1e4 on every build); the first bad one named.
  std::vector<Quat> out(edges);
  std::atomic<std::size_t> bad{edges};
  tbb::task_group_context own(tbb::task_group_context::isolated);  // never cut short
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, edges, 1024),
      [&](const auto& range) {
        for (std::size_t i = range.begin(); i < range.end(); ++i) {
          Eigen::Matrix3d R;
          for (int row = 0; row < 3; ++row)
            for (int col = 0; col < 3; ++col)
              R(row, col) = r(i, row, col);
          if (!R.allFinite() || (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
              R.determinant() < 0) {
            std::size_t first = bad.load();
            while (i < first && !bad.compare_exchange_weak(first, i)) {
            }
            return;
          }
          out[i] = Quat(R);
        }
      },
      own);
  if (bad < edges)
    throw io::InputError(what + ": frame " + std::to_string(bad.load()) +
                         " is not a rotation matrix");
  return out;
}

namespace {

// The pose and the float64 scratch of `out=` float32 are kept between calls (one call at a
// time: `lock`), so that deforming into a kept array allocates nothing after the first.
struct Kept {
  std::mutex lock;
  skin::AxialPose pose;
  std::vector<Vec3> scratch;
};

struct PyAxial {
  std::shared_ptr<const skin::AxialBinding> binding;
  std::shared_ptr<Kept> kept = std::make_shared<Kept>();
};

PyAxial makeAxial(const py::handle& vertices, const py::handle& rest, const py::handle& restFrames,
                  const py::handle& normals, const py::handle& weights, double zone,
                  const py::handle& falloff, double ambiguity) {
  const std::vector<Vec3> v = pointsArg(vertices, "vertices", kMaxVertices);
  morph::Curve c{pointsArg(rest, "rest"), {}};
  if (c.points.size() < 2)
    throw io::InputError("rest: " + std::to_string(c.points.size()) +
                         " point(s); at least 2 are needed");
  if (!restFrames.is_none()) c.frames = framesArg(restFrames, "rest_frames", c.points.size() - 1);
  std::optional<std::vector<Vec3>> n;
  if (!normals.is_none()) n = pointsArg(normals, "normals", kMaxVertices);
  std::optional<std::vector<double>> w;
  if (!weights.is_none()) w = valuesArg(weights, "weights", v.size());
  skin::AxialOptions o;
  o.zone = zone, o.ambiguity = ambiguity;
  // A distance (a number, world units) or a percentage of the zone ("20%"): libskin's rule.
  if (py::isinstance<py::str>(falloff)) {
    skin::parseFalloff(falloff.cast<std::string>(), o, "falloff");
  } else {
    try {
      o.falloff = falloff.cast<double>();
    } catch (const py::cast_error&) {
      throw io::InputError(
          "falloff: give a number (world units) or a percentage of the zone "
          "(\"20%\"), not a " +
          std::string(py::str(falloff.get_type().attr("__name__"))));
    }
  }
  std::shared_ptr<const skin::AxialBinding> b;
  runReleased([&](PythonInterrupter& stop) {
    b = std::make_shared<const skin::AxialBinding>(v, c, o, n ? &*n : nullptr, w ? &*w : nullptr,
                                                   &stop);
  });
  return PyAxial{std::move(b)};
}

// The deform options from keyword arguments (scale of the binding's point count).
std::optional<std::vector<double>> scaleArg(const PyAxial& a, const py::handle& scale) {
  if (scale.is_none()) return std::nullopt;
  return valuesArg(scale, "scale", static_cast<std::size_t>(a.binding->pointCount()));
}

// `out`: a writable C-contiguous (V, 3) float64 or float32 array, or io::InputError naming it.
py::array outArg(const py::handle& out, std::size_t V) {
  if (!py::isinstance<py::array>(out))
    throw io::InputError("out: expected a (V, 3) float32 or float64 array, got a " +
                         std::string(py::str(out.get_type().attr("__name__"))));
  py::array a = py::reinterpret_borrow<py::array>(out);
  if (!py::isinstance<py::array_t<double>>(a) && !py::isinstance<py::array_t<float>>(a))
    throw io::InputError("out: expected dtype float32 or float64, got " +
                         std::string(py::str(a.dtype())));
  if (a.ndim() != 2 || static_cast<std::size_t>(a.shape(0)) != V || a.shape(1) != 3)
    throw io::InputError("out: expected shape (" + std::to_string(V) + ", 3), got " + shapeOf(a));
  if (!(a.flags() & py::array::c_style) || !a.writeable())
    throw io::InputError("out: must be C-contiguous and writable");
  return a;
}

py::object deformOne(const PyAxial& a, const py::handle& curve, const py::handle& frames,
                     const py::handle& scale, bool returnFolds, const py::handle& out) {
  const skin::AxialBinding& b = *a.binding;
  morph::Curve c{pointsArg(curve, "curve"), {}};
  if (!frames.is_none() && c.points.size() >= 2)
    c.frames = framesArg(frames, "frames", c.points.size() - 1);
  const std::optional<std::vector<double>> s = scaleArg(a, scale);
  const std::size_t V = b.vertexCount();
  py::array points = out.is_none() ? py::array_t<double>({V, std::size_t(3)}) : outArg(out, V);
  const bool f32 = py::isinstance<py::array_t<float>>(points);
  py::array_t<double> normals({b.hasNormals() ? V : 0, std::size_t(3)});
  std::vector<std::uint32_t> folds;
  {
    py::gil_scoped_release release;
    Kept& k = *a.kept;
    const std::lock_guard<std::mutex> hold(k.lock);
    b.pose(c, k.pose);
    skin::AxialDeformOptions o;
    o.scale = s ? &*s : nullptr;
    o.folds = returnFolds ? &folds : nullptr;
    if (f32) k.scratch.resize(V);
    Vec3* p = f32 ? k.scratch.data() : reinterpret_cast<Vec3*>(points.mutable_data());
    b.deform(k.pose, p, b.hasNormals() ? reinterpret_cast<Vec3*>(normals.mutable_data()) : nullptr,
             o);
    if (f32) {
      // float32 holds what every file and cache of positions holds: a position beyond it is
      // refused, as the writers refuse it, before `out` is touched
      const double top = std::numeric_limits<float>::max();
      for (std::size_t v = 0; v < V; ++v)
        if (!(std::abs(p[v].x()) <= top && std::abs(p[v].y()) <= top && std::abs(p[v].z()) <= top))
          throw io::InputError("out: vertex " + std::to_string(v) + " deformed to (" +
                               io::exact(p[v].x()) + ", " + io::exact(p[v].y()) + ", " +
                               io::exact(p[v].z()) +
                               "), beyond single precision (a float32 out); out is unchanged");
      float* q = static_cast<float*>(points.mutable_data());
      for (std::size_t v = 0; v < V; ++v)
        for (int j = 0; j < 3; ++j)
          q[3 * v + j] = static_cast<float>(p[v][j]);
    }
  }
  py::list result;
  result.append(points);
  if (b.hasNormals()) result.append(normals);
  if (returnFolds) result.append(py::array_t<std::uint32_t>(folds.size(), folds.data()));
  if (result.size() == 1) return std::move(points);
  return py::tuple(result);
}

// (T, n, 3) curves (and (T, n - 1, 3, 3) frames): (T, V, 3) points (and normals).
py::object deformMany(const PyAxial& a, const py::handle& curves, const py::handle& frames,
                      const py::handle& scale) {
  const skin::AxialBinding& b = *a.binding;
  const auto ca = floatArray(curves, "curves", 3, {3}, "a (T, n, 3) float array");
  const auto cr = ca.unchecked<3>();
  const std::size_t T = cr.shape(0), n = cr.shape(1), V = b.vertexCount();
  if (n != static_cast<std::size_t>(b.pointCount()))
    throw io::InputError("curves: " + std::to_string(n) + " points a curve; the rest has " +
                         std::to_string(b.pointCount()));
  std::vector<morph::Curve> c(T);
  for (std::size_t t = 0; t < T; ++t)
    for (std::size_t i = 0; i < n; ++i) {
      c[t].points.emplace_back(cr(t, i, 0), cr(t, i, 1), cr(t, i, 2));
      if (!c[t].points.back().allFinite())
        throw io::InputError("curves: curve " + std::to_string(t) + ", point " + std::to_string(i) +
                             " is not finite");
    }
  if (!frames.is_none()) {
    const auto fa = floatArray(frames, "frames", 4, {3, 3}, "a (T, n - 1, 3, 3) float array");
    if (static_cast<std::size_t>(fa.shape(0)) != T)
      throw io::InputError("frames: " + std::to_string(fa.shape(0)) + " frame sets for " +
                           std::to_string(T) + " curves");
    for (std::size_t t = 0; t < T; ++t)
      c[t].frames = framesArg(fa[py::int_(t)], "frames[" + std::to_string(t) + "]", n - 1);
  }
  const std::optional<std::vector<double>> s = scaleArg(a, scale);
  py::array_t<double> points({T, V, std::size_t(3)});
  py::array_t<double> normals({b.hasNormals() ? T : 0, V, std::size_t(3)});
  double* pout = points.mutable_data();
  double* nout = normals.mutable_data();
  runReleased([&](PythonInterrupter& stop) {
    skin::AxialPose pose;
    skin::AxialDeformOptions o;
    o.scale = s ? &*s : nullptr;
    o.interrupter = &stop;
    for (std::size_t t = 0; t < T; ++t) {
      io::checkInterrupt(&stop);
      b.pose(c[t], pose);
      b.deform(pose, reinterpret_cast<Vec3*>(pout + 3 * V * t),
               b.hasNormals() ? reinterpret_cast<Vec3*>(nout + 3 * V * t) : nullptr, o);
    }
  });
  if (!b.hasNormals()) return std::move(points);
  return py::make_tuple(points, normals);
}

py::dict summaryOf(const PyAxial& a) {
  const skin::AxialSummary& s = a.binding->summary();
  const auto places = [](const std::vector<skin::AxialPlace>& p) {
    py::list l;
    for (const skin::AxialPlace& x : p)
      l.append(py::make_tuple(x.vertex, x.arc, x.distance, x.other));
    return l;
  };
  return py::dict("vertices"_a = s.vertices, "before_start"_a = s.beforeStart,
                  "after_end"_a = s.afterEnd, "off_plane"_a = s.offPlane, "still"_a = s.still,
                  "partial"_a = s.partial, "ambiguous"_a = s.ambiguous,
                  "ambiguous_first"_a = places(s.ambiguousFirst), "folded"_a = s.folded,
                  "folded_first"_a = places(s.foldedFirst), "max_distance"_a = s.maxDistance);
}

}  // namespace

void bindAxial(py::module_& m) {
  py::class_<PyAxial>(m, "AxialBinding",
                      "A mesh's vertices bound to a rest curve, deformed by curves of the same "
                      "point count (docs/deform.md).")
      .def(py::init(&makeAxial), "vertices"_a, "rest"_a, py::kw_only(),
           "rest_frames"_a = py::none(), "normals"_a = py::none(), "weights"_a = py::none(),
           "zone"_a = std::numeric_limits<double>::infinity(), "falloff"_a = 0.0,
           "ambiguity"_a = 1e-6)
      .def("deform", &deformOne, "curve"_a, py::kw_only(), "frames"_a = py::none(),
           "scale"_a = py::none(), "return_folds"_a = false, "out"_a = py::none(),
           "(V, 3) float64 positions; with normals bound, (positions, normals); with "
           "return_folds, the uint32 indices of the vertices that fold last. out: a kept "
           "C-contiguous (V, 3) float64 or float32 array the positions are written into "
           "(and returned in their place; float32: the float64 positions rounded; a position "
           "beyond float32 is an InputError, out unchanged), so that a frame allocates no "
           "positions (normals, when bound, are a new array each call).")
      .def("deform_many", &deformMany, "curves"_a, py::kw_only(), "frames"_a = py::none(),
           "scale"_a = py::none(),
           "(T, V, 3) positions of T curves (T, n, 3); with normals bound, (positions, normals).")
      .def_property_readonly("vertices", [](const PyAxial& a) { return a.binding->vertexCount(); })
      .def_property_readonly("points", [](const PyAxial& a) { return a.binding->pointCount(); })
      .def_property_readonly("closed", [](const PyAxial& a) { return a.binding->closed(); })
      .def_property_readonly("has_normals",
                             [](const PyAxial& a) { return a.binding->hasNormals(); })
      .def_property_readonly("summary", &summaryOf)
      .def(
          "place",
          [](const PyAxial& a, std::size_t v) {
            const skin::AxialBinding::Place p = a.binding->place(v);
            return py::dict("edge"_a = p.edge, "u"_a = p.u, "arc"_a = p.arc, "weight"_a = p.weight,
                            "end"_a = p.end);
          },
          "vertex"_a, "Where a vertex is bound: edge, u, arc length, weight, end.");
}

}  // namespace skelmorph::python
