// The Python module skelmorph._skelmorph: blends, tubes, convolution surfaces and scenes on
// numpy arrays. The package's __init__.py re-exports it; docs/python.md is the reference.
// Arrays in: any float dtype, any strides, (n, 3) (python/src/arrays.h). Arrays out: float64
// points, int32 faces, float32 normals and UVs, owned by the array or by the Mesh they view.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <mutex>
#include <optional>

#include "arrays.h"
#include "bind_axial.h"
#include "bind_files.h"
#include "bind_live.h"
#include "skelmorph/io/atomic_file.h"
#include "skelmorph/io/error.h"
#include "skelmorph/io/format.h"
#include "skelmorph/io/names.h"
#include "skelmorph/io/text.h"
#include "skelmorph/morph/blend.h"
#include "skelmorph/morph/closure.h"
#include "skelmorph/morph/frames.h"
#include "skelmorph/morph/mix.h"
#include "skelmorph/scene/clearance.h"
#include "skelmorph/scene/run.h"
#include "skelmorph/scene/scene.h"
#include "skelmorph/skin/mesh.h"
#include "skelmorph/skin/mesh_io.h"
#include "skelmorph/skin/profile.h"
#include "skelmorph/skin/tube.h"
#include "skelmorph/vdb/convolution.h"
#include "skelmorph/vdb/vdb_io.h"
#include "skelmorph/vdb/velocity.h"
#include "work.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace skelmorph::python {
namespace {

// `v` in the fewest significant digits (at least 6) that read back to it: 1.00000001 is not
// "1", and 1e300 is not 301 digits.
std::string exact(double v) {
  for (int digits = 6;; ++digits) {
    const std::string s = io::number(v, digits);
    if (digits >= 17 || std::strtod(s.c_str(), nullptr) == v || std::isnan(v)) return s;
  }
}

// The C++ object of `self`, an instance of T; TypeError when it is none (an instance made
// by T.__new__ without __init__ holds no T: its memory is whatever it was) or not a T.
template <class T>
T& initialised(const py::handle& self, const char* name) {
  static const py::detail::type_info* info = py::detail::get_type_info(typeid(T));
  if (!info || !PyObject_TypeCheck(self.ptr(), info->type))
    throw py::type_error(std::string("expected a skelmorph.") + name + ", got " + typeName(self));
  const py::detail::value_and_holder vh =
      reinterpret_cast<py::detail::instance*>(self.ptr())->get_value_and_holder(info, false);
  if (!vh || !vh.holder_constructed())
    throw py::type_error(std::string("this skelmorph.") + name +
                         " was never initialised (made by __new__ without __init__); make "
                         "one with skelmorph's functions or its constructor");
  return *vh.value_ptr<T>();
}

// A method f(const T&, args...) bound so that it refuses an uninitialised self (initialised).
template <class T, class R, class... A>
auto method(R (*f)(const T&, A...), const char* name) {
  return [f, name](py::handle self, A... a) -> R {
    return f(initialised<T>(self, name), std::forward<A>(a)...);
  };
}

// A read-only property `get(const T&)` that refuses an uninitialised self.
template <class T, class F>
auto guarded(F get, const char* name) {
  return [get, name](py::handle self) { return get(initialised<T>(self, name)); };
}

// pybind11 ignores a second __init__ of an instance already made (its dispatcher returns
// None: the object stays what the first made it): refuse it instead.
template <class T>
void refuseSecondInit(py::class_<T>& cls, const char* name) {
  py::object init = cls.attr("__init__");
  cls.attr("__init__") = py::cpp_function(
      [init, name](py::handle self, py::args args, py::kwargs kwargs) {
        static const py::detail::type_info* info = py::detail::get_type_info(typeid(T));
        if (PyObject_TypeCheck(self.ptr(), info->type) &&
            reinterpret_cast<py::detail::instance*>(self.ptr())
                ->get_value_and_holder(info, false)
                .holder_constructed())
          throw py::type_error(std::string(name) +
                               ".__init__: this one is already made; make a new " + name);
        init(self, *args, **kwargs);
      },
      // Not named __init__: pybind11 would take it for a constructor and ignore it likewise.
      py::name("init"), py::is_method(cls));
}

// The value named `name` in `table`, or io::InputError listing the names.
template <class E, std::size_t N>
E choiceArg(const io::NameTable<E, N>& table, const std::string& name, const char* what) {
  if (const auto v = io::valueOf(table, name)) return *v;
  std::string names;
  for (std::size_t k = 0; k < N; ++k)
    names += std::string(k ? (k + 1 == N ? " or " : ", ") : "") + "'" + table[k].name + "'";
  throw io::InputError(std::string(what) + " must be " + names + ", got '" + name + "'");
}

// ---- blend ------------------------------------------------------------------------------

// The options Blender and Mixer share, from their keyword arguments (samples checked only).
morph::BlendOptions blendOptionsArg(const std::string& method, const std::string& frame,
                                    const std::string& roll, const std::string& twistMode,
                                    std::optional<int> samples) {
  morph::BlendOptions o;
  o.method = choiceArg(morph::kMethodNames, method, "method");
  o.frame = choiceArg(morph::kFrameTypeNames, frame, "frame");
  o.roll = choiceArg(morph::kRollNames, roll, "roll");
  o.twistMode = choiceArg(morph::kTwistModeNames, twistMode, "twist_mode");
  if (samples && (*samples < 2 || *samples > morph::kMaxCurvePoints))
    throw io::InputError("samples must be in [2, " + std::to_string(morph::kMaxCurvePoints) +
                         "], got " + std::to_string(*samples));
  return o;
}

struct PyBlender {
  morph::Blender blender;
  int points;
  bool closed;
};

PyBlender makeBlender(const py::handle& key0, const py::handle& key1, const std::string& method,
                      const std::string& frame, const std::string& roll,
                      const std::string& twistMode, std::optional<int> samples,
                      std::optional<bool> closed, const py::handle& twist) {
  morph::BlendOptions o = blendOptionsArg(method, frame, roll, twistMode, samples);
  std::vector<morph::Vec3> p0 = pointsArg(key0, "key0"), p1 = pointsArg(key1, "key1");
  morph::validatePolyline(p0, "key0");
  morph::validatePolyline(p1, "key1");
  morph::KeyPair keys = morph::matchKeys(std::move(p0), std::move(p1), samples.value_or(0), "key0",
                                         "key1", "samples=N");
  if (!twist.is_none())
    keys.key1.twist = fieldArg(twist, "twist", false, morph::ScalarField::Interp::Linear);
  if (closed && *closed && !keys.closed)
    throw io::InputError("closed=True needs two closed keys (the last point equal to the first)");
  o.closed = closed ? *closed : keys.closed;
  py::gil_scoped_release release;
  const int n = static_cast<int>(keys.key0.points.size());
  return PyBlender{morph::Blender(keys.key0, keys.key1, o), n, o.closed};
}

double timeArg(double t) {
  if (!(t >= 0 && t <= 1)) throw io::InputError("t must be in [0, 1], got " + exact(t));
  return t;
}

// One curve at t: points, and frames on request.
py::object evaluateOne(const PyBlender& b, double t, bool returnFrames) {
  morph::Curve c;
  timeArg(t);
  {
    py::gil_scoped_release release;
    b.blender.evaluate(t, c);
  }
  py::array points = pointsArray(std::move(c.points));
  if (!returnFrames) return points;
  return py::make_tuple(points, framesArray(c.frames));
}

// A stack of curves at the times of a 1-D array: (T, m, 3), and (T, m - 1, 3, 3) frames. The
// times are a copy (read with the GIL released: another thread could change the array).
py::object evaluateMany(const PyBlender& b, const std::vector<double>& tr, bool returnFrames) {
  const std::size_t T = tr.size(), m = b.points, edges = m - 1;
  for (std::size_t k = 0; k < T; ++k)
    timeArg(tr[k]);
  py::array_t<double> points({T, m, std::size_t(3)});
  py::array_t<double> frames({returnFrames ? T : 0, edges, std::size_t(3), std::size_t(3)});
  double* out = points.mutable_data();
  double* fout = frames.mutable_data();
  {
    py::gil_scoped_release release;
    morph::Curve c;
    for (std::size_t k = 0; k < T; ++k) {
      b.blender.evaluate(tr[k], c);
      std::copy(c.points.front().data(), c.points.front().data() + 3 * m, out + 3 * m * k);
      if (!returnFrames) continue;
      for (std::size_t i = 0; i < edges; ++i) {
        const Eigen::Matrix3d R = c.frames[i].toRotationMatrix();
        double* f = fout + 9 * (edges * k + i);
        for (int r = 0; r < 3; ++r)
          for (int col = 0; col < 3; ++col)
            f[3 * r + col] = R(r, col);
      }
    }
  }
  if (!returnFrames) return std::move(points);
  return py::make_tuple(points, frames);
}

py::object evaluateAt(const PyBlender& b, const py::object& t, bool returnFrames) {
  if (const std::optional<double> v = numberOf(t)) return evaluateOne(b, *v, returnFrames);
  return evaluateMany(b, numbersArg(t, "t", "a number or a 1-D array of times in [0, 1]"),
                      returnFrames);
}

std::vector<double> timeCpp(const PyBlender& b, double t, int repeats) {
  timeArg(t);
  std::vector<double> seconds;
  morph::Curve c;
  py::gil_scoped_release release;
  for (int k = 0; k < repeats; ++k) {
    const auto start = std::chrono::steady_clock::now();
    b.blender.evaluate(t, c);
    seconds.push_back(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  return seconds;
}

// ---- blend shapes -----------------------------------------------------------------------

struct PyMixer {
  morph::Mixer mixer;
  int points;
};

PyMixer makeMixer(const py::sequence& keyArrays, const std::string& method,
                  const std::string& frame, const std::string& roll, const std::string& twistMode,
                  std::optional<int> samples, const py::object& twists) {
  morph::BlendOptions o = blendOptionsArg(method, frame, roll, twistMode, samples);
  const std::size_t K = py::len(keyArrays);
  if (K == 0) throw io::InputError("keys: a mix needs at least one key");
  std::vector<std::vector<morph::Vec3>> points;
  std::vector<std::string> names;
  for (std::size_t k = 0; k < K; ++k) {
    names.push_back("keys[" + std::to_string(k) + "]");
    points.push_back(pointsArg(keyArrays[k], names.back()));
    morph::validatePolyline(points.back(), names.back().c_str());
  }
  o.closed = morph::mixOfLoops(points, names, samples.value_or(0), "samples");  // loops as loops
  std::vector<morph::Key> keys =
      morph::matchKeyList(std::move(points), samples.value_or(0), names, "samples=N");
  if (!twists.is_none()) {
    const py::sequence t = sequenceArg(twists, "twists", "None or K entries (None or a field)");
    if (py::len(t) != K)
      throw io::InputError("twists: " + std::to_string(py::len(t)) + " entries for " +
                           std::to_string(K) + " keys (None where a key has no twist)");
    for (std::size_t k = 0; k < K; ++k)
      if (!t[k].is_none())
        keys[k].twist = fieldArg(t[k], "twists[" + std::to_string(k) + "]", false,
                                 morph::ScalarField::Interp::Linear);
  }
  py::gil_scoped_release release;
  const int n = static_cast<int>(keys.front().points.size());
  return PyMixer{morph::Mixer(keys, o), n};
}

// One curve's points (and frames) from a mix already evaluated into `c`.
py::object curveResult(morph::Curve&& c, bool returnFrames) {
  py::array frames = returnFrames ? framesArray(c.frames) : py::array();
  py::array points = pointsArray(std::move(c.points));
  if (!returnFrames) return points;
  return py::make_tuple(points, frames);
}

// weights: K numbers (one curve), a (T, K) array (a stack of T curves), or K entries of which
// some are (k, 2) arrays of (u, weight) rows (masks along the first key's arc length).
py::object evaluateMix(const PyMixer& m, const py::object& weights, bool returnFrames,
                       const std::string& interp) {
  const std::size_t K = m.mixer.keyCount();
  const auto fieldInterp = choiceArg(morph::kFieldInterpNames, interp, "interp");
  if (py::isinstance<py::array>(weights) && py::array::ensure(weights).ndim() == 2) {
    const py::array_t<double> w = realArray(weights, "weights", "a (T, K) array of numbers", 2);
    if (w.shape(1) != static_cast<py::ssize_t>(K))
      throw io::InputError("weights: a (T, " + std::to_string(K) + ") array for " +
                           std::to_string(K) + " keys");
    const auto r = w.unchecked<2>();
    const std::size_t T = r.shape(0), n = m.points;
    if (returnFrames) throw io::InputError("return_frames takes one row of weights");
    py::array_t<double> out({T, n, std::size_t(3)});
    double* dst = out.mutable_data();
    std::vector<std::vector<double>> rows(T, std::vector<double>(K));
    for (std::size_t i = 0; i < T; ++i)
      for (std::size_t k = 0; k < K; ++k)
        rows[i][k] = r(i, k);
    py::gil_scoped_release release;
    morph::Curve c;
    for (std::size_t i = 0; i < T; ++i) {
      m.mixer.evaluate(rows[i], c);
      std::copy(c.points.front().data(), c.points.front().data() + 3 * n, dst + 3 * n * i);
    }
    return std::move(out);
  }
  const py::sequence entries = sequenceArg(
      weights, "weights", "K numbers, a (T, K) array or K fields ((k, 2) arrays of (u, weight))");
  if (py::len(entries) != K)
    throw io::InputError("weights: " + std::to_string(py::len(entries)) + " for " +
                         std::to_string(K) + " keys");
  std::vector<double> w;
  for (std::size_t k = 0; k < K; ++k)
    if (const std::optional<double> v = numberOf(entries[k])) w.push_back(*v);
  morph::Curve c;
  if (w.size() == K) {
    py::gil_scoped_release release;
    m.mixer.evaluate(w, c);
  } else {
    std::vector<morph::ScalarField> fields;
    for (std::size_t k = 0; k < K; ++k)
      fields.push_back(
          fieldArg(entries[k], "weights[" + std::to_string(k) + "]", false, fieldInterp));
    py::gil_scoped_release release;
    m.mixer.evaluate(fields, c);
  }
  return curveResult(std::move(c), returnFrames);
}

// ---- meshes -------------------------------------------------------------------------------

// A read-only view of one of a mesh's arrays, `columns` values of T a row, kept alive by it.
template <class T, class V>
py::array meshView(py::handle self, const std::vector<V>& rows, std::size_t columns) {
  return viewOf(rows.empty() ? nullptr : rows[0].data(), rows.size(), columns, sizeof(V), self);
}

void bindMesh(py::module_& m) {
  using skin::Mesh;
  static_assert(sizeof(std::array<int, 3>) == 12, "packed faces");
  py::class_<Mesh>(m, "Mesh",
                   "A triangle mesh. Arrays are read-only views of its memory (no "
                   "copies): vertices (V, 3) float64, faces (F, 3) int32 (counter-"
                   "clockwise seen from outside), normals (V, 3) float32 (unit, "
                   "outward), uv (V, 2) float32 ((0, 2) when the mesh has none).")
      .def_property_readonly("vertices",
                             [](py::handle self) {
                               const Mesh& mesh = initialised<Mesh>(self, "Mesh");
                               return meshView<double>(self, mesh.positions, 3);
                             })
      .def_property_readonly("faces",
                             [](py::handle self) {
                               const Mesh& mesh = initialised<Mesh>(self, "Mesh");
                               return meshView<int>(self, mesh.triangles, 3);
                             })
      .def_property_readonly("normals",
                             [](py::handle self) {
                               const Mesh& mesh = initialised<Mesh>(self, "Mesh");
                               return meshView<float>(self, mesh.normals, 3);
                             })
      .def_property_readonly("uv",
                             [](py::handle self) {
                               const Mesh& mesh = initialised<Mesh>(self, "Mesh");
                               return meshView<float>(self, mesh.uv, 2);
                             })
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
}

skin::Profile profileArg(const py::handle& profile, int sides) {
  if (sides < 3 || sides > skin::kMaxProfilePoints)
    throw io::InputError("sides must be in [3, " + std::to_string(skin::kMaxProfilePoints) +
                         "], got " + std::to_string(sides));
  if (profile.is_none()) return skin::Profile::circle(sides);
  if (py::isinstance<py::str>(profile)) {
    const std::string name = profile.cast<std::string>();
    if (const auto shape = io::valueOf(skin::kProfileShapeNames, name)) {
      skin::Profile p = skin::Profile::named(*shape, sides);
      return *shape == skin::ProfileShape::Square ? skin::Profile::polygon(p.points()) : p;
    }
    return skin::Profile::fromFile(pathArg(name, "profile"));
  }
  const char* expected = "'circle', 'square', a file name or a (k, 2) array";
  const py::array_t<double> a = realArray(profile, "profile", expected, 2);
  if (a.shape(1) != 2)
    throw io::InputError(std::string("profile: expected ") + expected + ", got " +
                         std::to_string(a.shape(1)) + " columns");
  const auto r = a.unchecked<2>();
  std::vector<Eigen::Vector2d> points;
  for (py::ssize_t i = 0; i < r.shape(0); ++i)
    points.emplace_back(r(i, 0), r(i, 1));
  return skin::Profile::polygon(points);
}

skin::Mesh tube(const py::handle& curve, const py::handle& radius, int sides,
                const std::string& caps, const py::handle& profile, int capRings,
                const std::string& uv, bool limitRadius, std::optional<bool> closed) {
  skin::TubeOptions o;
  o.profile = profileArg(profile, sides);
  o.radius = fieldArg(radius, "radius", true, morph::ScalarField::Interp::Linear);
  o.caps = choiceArg(skin::kCapsNames, caps, "caps");
  o.uvUnits = choiceArg(skin::kUvUnitsNames, uv, "uv");
  if (capRings < 1 || capRings > 10000)
    throw io::InputError("cap_rings must be in [1, 10000], got " + std::to_string(capRings));
  o.capRings = capRings;
  o.limitRadius = limitRadius;
  std::vector<morph::Vec3> points = pointsArg(curve, "curve");
  morph::validatePolyline(points, "curve");
  o.closed = closed ? *closed : morph::isClosed(points);
  if (o.closed && !morph::isClosed(points))
    throw io::InputError("closed=True needs a closed curve (the last point equal to the first)");
  skin::Mesh mesh;
  runReleased([&](PythonInterrupter& stop) {
    o.interrupter = &stop;
    const morph::Curve c{points, o.closed ? morph::closedFrames(points, morph::FrameType::Rpaf)
                                          : morph::computeFrames(points, morph::FrameType::Rpaf)};
    mesh = skin::buildTube(c, o);
    skin::checkMeshValues(mesh, "tube");  // what the writers refuse (a UV beyond a float)
  });
  return mesh;
}

// ---- convolution ------------------------------------------------------------------------------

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

skin::Mesh convolve(const py::handle& curves, const py::handle& radius, double voxel, double lambda,
                    double adaptivity, const std::optional<std::string>& vdbPath,
                    const std::string& velocity, int frame) {
  const morph::ScalarField r = fieldArg(radius, "radius", true, morph::ScalarField::Interp::Linear);
  const std::vector<vdb::ConvolutionCurve> cs = convolutionCurves(curves, r);
  vdb::requireAdaptivity(adaptivity, "adaptivity");
  vdb::requireVelocityName(velocity, "velocity");
  const std::optional<std::string> vdb = vdbArg(vdbPath);
  vdb::ConvolutionOptions o;
  o.voxelSize = voxel;
  o.lambda = lambda;
  o.frame = frame;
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

// ---- scenes ---------------------------------------------------------------------------------

// A scene's prepared form once asked for, shared by the threads that ask: made once, under
// its lock (threads calling frame() on a fresh scene replaced it under each other's feet).
struct Prepared {
  std::mutex lock;
  std::shared_ptr<const scene::PreparedScene> value;
};

// A scene and, once asked for, its prepared form (timelines encoded, "avoid" choices made).
struct PyScene {
  std::shared_ptr<scene::Scene> scene;
  std::shared_ptr<Prepared> prepared = std::make_shared<Prepared>();
  // Prepared once with the GIL released (so the lock is never held waiting for the GIL).
  std::shared_ptr<const scene::PreparedScene> prepare() const {
    py::gil_scoped_release release;
    std::lock_guard<std::mutex> hold(prepared->lock);
    if (!prepared->value)
      prepared->value = std::make_shared<const scene::PreparedScene>(scene::prepare(*scene));
    return prepared->value;
  }
};

PyScene sceneOf(scene::Scene&& s) {
  return PyScene{std::make_shared<scene::Scene>(std::move(s))};
}

struct PyFrame {
  int frame = 0;
  py::dict curves;                    ///< name -> (n, 3) float64
  py::dict curveFrames;               ///< name -> (n - 1, 3, 3) float64, columns T, N, B
  py::dict tubes, convolutionMeshes;  ///< name -> Mesh
  py::dict deforms;                   ///< name -> {"positions": (V, 3), "normals": (K, 3)} float64
  std::vector<std::string> tightTubes;
};

PyFrame frameOf(const PyScene& s, int f) {
  if (f < s.scene->first || f > s.scene->last)
    throw io::InputError("frame " + std::to_string(f) + " is outside the scene's frames " +
                         std::to_string(s.scene->first) + "-" + std::to_string(s.scene->last));
  const std::shared_ptr<const scene::PreparedScene> p = s.prepare();
  scene::FrameResult r;
  runReleased([&](PythonInterrupter& stop) { r = scene::evaluateFrame(*p, f, &stop); });
  PyFrame out;
  out.frame = f;
  for (auto& [name, curve] : r.curves) {
    out.curveFrames[py::str(name)] = framesArray(curve.frames);
    out.curves[py::str(name)] = pointsArray(std::move(curve.points));
  }
  for (auto& [name, mesh] : r.deforms) {
    py::dict d;
    d["positions"] = pointsArray(std::move(mesh.positions));
    d["normals"] = pointsArray(std::move(mesh.normals));
    out.deforms[py::str(name)] = d;
  }
  for (auto& [name, mesh] : r.tubes)
    out.tubes[py::str(name)] = py::cast(std::move(mesh));
  for (auto& [name, mesh] : r.convolutionMeshes)
    out.convolutionMeshes[py::str(name)] = py::cast(std::move(mesh));
  out.tightTubes = r.tightTubes;
  return out;
}

// Progress of a run for a Python callable progress(frame, done, total), called with the GIL
// from the frames' threads; an exception it raises stops the run and is raised by run().
class CallbackProgress final : public scene::Progress {
 public:
  CallbackProgress(py::object callback, PythonInterrupter*& stop)
      : callback_(std::move(callback)), stop_(stop) {}
  void frameDone(int frame, std::size_t done, std::size_t total, double) override {
    if (callback_.is_none()) return;
    py::gil_scoped_acquire acquire;
    if (error_) return;
    try {
      callback_(frame, done, total);
    } catch (py::error_already_set& e) {
      error_ = std::make_unique<py::error_already_set>(std::move(e));
      if (stop_) stop_->requestStop();
    }
  }
  void warning(const std::string& line) override {
    py::gil_scoped_acquire acquire;
    warnings.push_back(line);
  }
  void note(const std::string& line) override {
    py::gil_scoped_acquire acquire;
    notes.push_back(line);
  }
  std::unique_ptr<py::error_already_set> error_;
  std::vector<std::string> warnings, notes;

 private:
  py::object callback_;
  PythonInterrupter*& stop_;
};

// frames: a frame, a range, or (first, last[, step]), of frame numbers that are ints.
scene::FrameRange framesArg(const py::handle& frames) {
  auto frameArg = [](const py::handle& h, const std::string& what) {
    return integerArg(h, what, INT_MIN, INT_MAX);
  };
  const std::string expected = "a frame, a range or (first, last[, step])";
  if (numberOf(frames)) {  // a float is refused as not an integer
    const int f = int(frameArg(frames, "frames"));
    return {f, f, 1};
  }
  if (py::isinstance(frames, py::module_::import("builtins").attr("range"))) {
    const long long start = frameArg(frames.attr("start"), "frames.start"),
                    stop = frameArg(frames.attr("stop"), "frames.stop"),
                    step = frameArg(frames.attr("step"), "frames.step");
    if (step < 1 || stop <= start) throw io::InputError("frames: an empty or descending range");
    return {int(start), int(start + (stop - 1 - start) / step * step), int(step)};
  }
  const py::sequence v = sequenceArg(frames, "frames", expected);
  if (py::len(v) < 2 || py::len(v) > 3)
    throw io::InputError("frames: expected " + expected + ", got " + std::to_string(py::len(v)) +
                         " entries");
  std::vector<int> f;
  for (std::size_t k = 0; k < py::len(v); ++k)
    f.push_back(int(frameArg(v[k], "frames[" + std::to_string(k) + "]")));
  return {f[0], f[1], f.size() == 3 ? f[2] : 1};
}

// chunk: (index, count), the command line's --chunk I/N.
scene::Chunk chunkArg(const py::handle& chunk) {
  const char* expected = "(index, count), as the command line's --chunk I/N";
  const py::sequence c = sequenceArg(chunk, "chunk", expected);
  if (py::len(c) != 2)
    throw io::InputError(std::string("chunk: expected ") + expected + ", got " +
                         std::to_string(py::len(c)) + " entries");
  return scene::Chunk{integerArg(c[0], "chunk[0]", LLONG_MIN, LLONG_MAX),
                      integerArg(c[1], "chunk[1]", LLONG_MIN, LLONG_MAX)};
}

py::dict runScene(const PyScene& s, const std::optional<std::string>& out,
                  std::optional<int> threads, const py::object& chunk, const py::object& frames,
                  bool skipExisting, const py::object& progress, std::optional<double> memoryGiB) {
  scene::RunOptions o;
  if (out) o.out = pathArg(*out, "out");
  if (!frames.is_none()) o.frames = framesArg(frames);
  if (!chunk.is_none()) o.chunk = chunkArg(chunk);
  if (!progress.is_none() && !PyCallable_Check(progress.ptr()))
    throw io::InputError(
        "progress: expected None or a callable progress(frame, done, total), "
        "got " +
        typeName(progress));
  o.skipExisting = skipExisting;
  if (threads) {
    if (*threads < 0) throw io::InputError("threads must be >= 0 (0: all cores)");
    o.threads = *threads;
  }
  if (memoryGiB) {
    if (!(*memoryGiB > 0) || !std::isfinite(*memoryGiB))
      throw io::InputError("memory must be a positive number of GiB");
    o.memory = *memoryGiB * double(1 << 30);
  }
  PythonInterrupter* stop = nullptr;
  CallbackProgress p(progress, stop);
  scene::RunReport report;
  try {
    runReleased([&](PythonInterrupter& interrupter) {
      stop = &interrupter;
      report = scene::run(*s.scene, o, &p, &interrupter);
    });
  } catch (const scene::FrameSelectionError& e) {
    const bool f = e.option() == scene::FrameSelectionError::Option::Frames;
    throw io::InputError(std::string(f ? "frames" : "chunk") + ": " + e.reason());
  }
  if (p.error_) throw std::move(*p.error_);
  if (report.error) std::rethrow_exception(report.error);
  if (report.interrupted)
    throw io::Interrupted(2, "interrupted: " + scene::describeComplete(report));
  py::dict r;
  r["frames"] = report.frames;
  r["complete"] = report.complete;
  r["folder"] = report.folder;
  r["written"] = report.written;
  r["kept"] = report.kept;
  r["stale"] = report.stale;
  r["bytes"] = report.bytes;
  r["seconds"] = report.seconds;
  r["warnings"] = p.warnings;
  r["notes"] = p.notes;
  return r;
}

std::vector<std::string> contactsOf(const PyScene& s) {
  const std::shared_ptr<const scene::PreparedScene> prepared = s.prepare();
  const scene::PreparedScene& p = *prepared;
  std::vector<std::string> out;
  std::vector<scene::SkinContact> found;
  runReleased([&](PythonInterrupter& stop) {
    found = scene::rangeContacts(p.scene, p.timelines, p.scene.first, p.scene.last, &stop);
  });
  for (const scene::SkinContact& c : found)
    out.push_back(scene::describe(c));
  return out;
}

template <class T>
std::vector<std::string> namesOf(const std::vector<T>& items) {
  std::vector<std::string> out;
  for (const T& t : items)
    out.push_back(t.name);
  return out;
}

void bindScene(py::module_& m) {
  py::class_<PyFrame>(m, "Frame", "One frame of a scene in memory (Scene.frame).")
      .def_property_readonly("frame",
                             guarded<PyFrame>([](const PyFrame& f) { return f.frame; }, "Frame"))
      .def_property_readonly("curves",
                             guarded<PyFrame>([](const PyFrame& f) { return f.curves; }, "Frame"),
                             "skeleton name -> (n, 3) float64 points")
      .def_property_readonly(
          "curve_frames", guarded<PyFrame>([](const PyFrame& f) { return f.curveFrames; }, "Frame"),
          "skeleton name -> (n - 1, 3, 3) float64 frames, one an edge (columns T, N, B)")
      .def_property_readonly(
          "deforms", guarded<PyFrame>([](const PyFrame& f) { return f.deforms; }, "Frame"),
          "[[deform]] name -> {'positions': (V, 3), 'normals': (K, 3)} float64, Z-up")
      .def_property_readonly("tubes",
                             guarded<PyFrame>([](const PyFrame& f) { return f.tubes; }, "Frame"),
                             "tube name -> Mesh")
      .def_property_readonly(
          "convolution_meshes",
          guarded<PyFrame>([](const PyFrame& f) { return f.convolutionMeshes; }, "Frame"),
          "convolution name -> Mesh (those whose mesh is on)")
      .def_property_readonly(
          "tight_tubes", guarded<PyFrame>([](const PyFrame& f) { return f.tightTubes; }, "Frame"),
          "tubes that fold in a tight bend on this frame");
  auto property = [](auto get) { return guarded<PyScene>(get, "Scene"); };
  py::class_<PyScene>(m, "Scene", "A scene file (docs/scene-format.md), parsed and checked.")
      .def_static(
          "load",
          [](const std::string& path) {
            pathArg(path, "path");
            py::gil_scoped_release release;
            return sceneOf(scene::load(path));
          },
          "path"_a, "Reads and checks a scene file (InputError names file:line:column).")
      .def_static(
          "from_toml",
          [](const std::string& text, const std::string& name, const std::string& base) {
            return sceneOf(scene::parse(text, name, pathArg(base, "base_dir")));
          },
          "text"_a, "name"_a = "<string>", "base_dir"_a = ".",
          "Parses scene text; `name` is used in messages, `base_dir` resolves key files.")
      .def_static(
          "demo", [] { return sceneOf(scene::parse(scene::demoScene(), "<embedded demo>", ".")); },
          "The embedded demo scene (what `skelmorph run` runs without a scene).")
      .def_property_readonly("path", property([](const PyScene& s) { return s.scene->path; }))
      .def_property_readonly("first", property([](const PyScene& s) { return s.scene->first; }))
      .def_property_readonly("last", property([](const PyScene& s) { return s.scene->last; }))
      .def_property_readonly("fps", property([](const PyScene& s) { return s.scene->fps; }))
      .def_property_readonly("folder", property([](const PyScene& s) { return s.scene->folder; }))
      .def_property_readonly("up_axis", property([](const PyScene& s) {
                               return std::string(io::nameOf(morph::kUpAxisNames, s.scene->up));
                             }))
      .def_property_readonly("skeletons",
                             property([](const PyScene& s) { return namesOf(s.scene->skeletons); }))
      .def_property_readonly("tubes",
                             property([](const PyScene& s) { return namesOf(s.scene->tubes); }))
      .def_property_readonly(
          "convolutions", property([](const PyScene& s) { return namesOf(s.scene->convolutions); }))
      .def("frame", method(&frameOf, "Scene"), "frame"_a,
           "That frame's curves and meshes in memory (no files are written).")
      .def("run", method(&runScene, "Scene"), "out"_a = py::none(), py::kw_only(),
           "threads"_a = py::none(), "chunk"_a = py::none(), "frames"_a = py::none(),
           "skip_existing"_a = false, "progress"_a = py::none(), "memory"_a = py::none(),
           "Writes what `skelmorph run` writes, byte for byte; returns the run's report.")
      .def("contacts", method(&contactsOf, "Scene"),
           "Where a skin passes through itself, over every frame: one line per contact.");
}

}  // namespace

void registerErrors(py::module_& m) {
  static py::exception<io::InputError> inputError(m, "InputError", PyExc_ValueError);
  static py::exception<io::OutputError> outputError(m, "OutputError", PyExc_OSError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const io::Interrupted& e) {
      PyErr_SetString(PyExc_KeyboardInterrupt, e.what());
    } catch (const io::InputError& e) {
      inputError(e.what());
    } catch (const io::OutputError& e) {
      outputError(e.what());
    }
  });
}

}  // namespace skelmorph::python

PYBIND11_MODULE(_skelmorph, m) {
  using namespace skelmorph;
  using namespace skelmorph::python;
  m.doc() = "skelmorph's C++ core; use the skelmorph package.";
  registerErrors(m);
  py::class_<PyBlender> blender(m, "Blender");
  blender
      .def(py::init(&makeBlender), "key0"_a, "key1"_a, py::kw_only(), "method"_a = "q",
           "frame"_a = "rpaf", "roll"_a = "frenet", "twist_mode"_a = "separate",
           "samples"_a = py::none(), "closed"_a = py::none(), "twist"_a = py::none())
      .def("evaluate", method(&evaluateAt, "Blender"), "t"_a, py::kw_only(),
           "return_frames"_a = false)
      .def("_time_cpp", method(&timeCpp, "Blender"), "t"_a, "repeats"_a,
           "Seconds of each of `repeats` C++ Blender::evaluate calls at t into a reused curve, "
           "for bench/python_blend.py (the module's overhead against the C++ call).")
      .def_property_readonly(
          "points", guarded<PyBlender>([](const PyBlender& b) { return b.points; }, "Blender"))
      .def_property_readonly(
          "closed", guarded<PyBlender>([](const PyBlender& b) { return b.closed; }, "Blender"));
  refuseSecondInit(blender, "Blender");
  py::class_<PyMixer> mixer(m, "Mixer");
  mixer
      .def(py::init(&makeMixer), "keys"_a, py::kw_only(), "method"_a = "q", "frame"_a = "rpaf",
           "roll"_a = "frenet", "twist_mode"_a = "separate", "samples"_a = py::none(),
           "twists"_a = py::none())
      .def("evaluate", method(&evaluateMix, "Mixer"), "weights"_a, py::kw_only(),
           "return_frames"_a = false, "interp"_a = "linear")
      .def_property_readonly("points",
                             guarded<PyMixer>([](const PyMixer& x) { return x.points; }, "Mixer"))
      .def_property_readonly(
          "keys", guarded<PyMixer>([](const PyMixer& x) { return x.mixer.keyCount(); }, "Mixer"));
  refuseSecondInit(mixer, "Mixer");
  bindMesh(m);
  m.def("tube", &tube, "curve"_a, "radius"_a, py::kw_only(), "sides"_a = 16, "caps"_a = "flat",
        "profile"_a = py::none(), "cap_rings"_a = 8, "uv"_a = "world", "limit_radius"_a = false,
        "closed"_a = py::none());
  m.def("convolve", &convolve, "curves"_a, "radius"_a, "voxel"_a, py::kw_only(), "lambda_"_a = 1.2,
        "adaptivity"_a = 0.0, "vdb"_a = py::none(), "velocity"_a = "velocity", "frame"_a = 0);
  bindScene(m);
  bindFiles(m);
  bindAxial(m);
  bindLive(m, profileArg);
}
