// The Python module skelmorph._skelmorph: blends, tubes, convolution surfaces and scenes on
// numpy arrays. The package's __init__.py re-exports it; docs/python.md is the reference.
// Arrays in: any float dtype, any strides, (n, 3) (python/src/arrays.h). Arrays out: float64
// points, int32 faces, float32 normals and UVs, owned by the array or by the Mesh they view.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <optional>

#include "arrays.h"
#include "bind_axial.h"
#include "skelmorph/io/atomic_file.h"
#include "skelmorph/io/error.h"
#include "skelmorph/io/names.h"
#include "skelmorph/morph/blend.h"
#include "skelmorph/morph/closure.h"
#include "skelmorph/morph/frames.h"
#include "skelmorph/morph/mix.h"
#include "skelmorph/scene/clearance.h"
#include "skelmorph/scene/run.h"
#include "skelmorph/scene/scene.h"
#include "skelmorph/skin/mesh.h"
#include "skelmorph/skin/profile.h"
#include "skelmorph/skin/tube.h"
#include "skelmorph/vdb/convolution.h"
#include "skelmorph/vdb/vdb_io.h"
#include "work.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace skelmorph::python {
namespace {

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
  if (!(t >= 0 && t <= 1)) throw io::InputError("t must be in [0, 1], got " + std::to_string(t));
  return t;
}

// One curve at t: points, and frames on request.
py::object evaluateOne(const PyBlender& b, double t, bool returnFrames) {
  morph::Curve c;
  {
    py::gil_scoped_release release;
    b.blender.evaluate(timeArg(t), c);
  }
  py::array points = pointsArray(std::move(c.points));
  if (!returnFrames) return points;
  return py::make_tuple(points, framesArray(c.frames));
}

// A stack of curves at the times of a 1-D array: (T, m, 3), and (T, m - 1, 3, 3) frames.
py::object evaluateMany(const PyBlender& b, const py::array_t<double>& ts, bool returnFrames) {
  if (ts.ndim() != 1) throw io::InputError("t must be a number or a 1-D array of times");
  const auto tr = ts.unchecked<1>();
  const std::size_t T = tr.shape(0), m = b.points, edges = m - 1;
  for (std::size_t k = 0; k < T; ++k)
    timeArg(tr(k));
  py::array_t<double> points({T, m, std::size_t(3)});
  py::array_t<double> frames({returnFrames ? T : 0, edges, std::size_t(3), std::size_t(3)});
  double* out = points.mutable_data();
  double* fout = frames.mutable_data();
  {
    py::gil_scoped_release release;
    morph::Curve c;
    for (std::size_t k = 0; k < T; ++k) {
      b.blender.evaluate(tr(k), c);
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
  if (py::isinstance<py::float_>(t) || py::isinstance<py::int_>(t))
    return evaluateOne(b, t.cast<double>(), returnFrames);
  return evaluateMany(b, py::array_t<double>::ensure(t), returnFrames);
}

std::vector<double> timeCpp(const PyBlender& b, double t, int repeats) {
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
    const py::sequence t = twists.cast<py::sequence>();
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

bool isNumber(const py::handle& h) {
  return py::isinstance<py::float_>(h) || py::isinstance<py::int_>(h) ||
         (py::isinstance<py::array>(h) && py::array::ensure(h).ndim() == 0);
}

// weights: K numbers (one curve), a (T, K) array (a stack of T curves), or K entries of which
// some are (k, 2) arrays of (u, weight) rows (masks along the first key's arc length).
py::object evaluateMix(const PyMixer& m, const py::object& weights, bool returnFrames,
                       const std::string& interp) {
  const std::size_t K = m.mixer.keyCount();
  const auto fieldInterp = choiceArg(morph::kFieldInterpNames, interp, "interp");
  if (py::isinstance<py::array>(weights) && py::array::ensure(weights).ndim() == 2) {
    const py::array_t<double> w = py::array_t<double, py::array::forcecast>::ensure(weights);
    if (!w || w.shape(1) != static_cast<py::ssize_t>(K))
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
  const py::sequence entries = weights.cast<py::sequence>();
  if (py::len(entries) != K)
    throw io::InputError("weights: " + std::to_string(py::len(entries)) + " for " +
                         std::to_string(K) + " keys");
  bool constant = true;
  for (std::size_t k = 0; k < K; ++k)
    constant = constant && isNumber(entries[k]);
  morph::Curve c;
  if (constant) {
    std::vector<double> w(K);
    for (std::size_t k = 0; k < K; ++k)
      w[k] = entries[k].cast<double>();
    py::gil_scoped_release release;
    m.mixer.evaluate(w, c);
  } else {
    std::vector<morph::ScalarField> w;
    for (std::size_t k = 0; k < K; ++k)
      w.push_back(fieldArg(entries[k], "weights[" + std::to_string(k) + "]", false, fieldInterp));
    py::gil_scoped_release release;
    m.mixer.evaluate(w, c);
  }
  return curveResult(std::move(c), returnFrames);
}

// ---- meshes -------------------------------------------------------------------------------

void bindMesh(py::module_& m) {
  py::class_<skin::Mesh>(m, "Mesh",
                         "A triangle mesh. Arrays are read-only views of its memory (no "
                         "copies): vertices (V, 3) float64, faces (F, 3) int32 (counter-"
                         "clockwise seen from outside), normals (V, 3) float32 (unit, "
                         "outward), uv (V, 2) float32 ((0, 2) when the mesh has none).")
      .def_property_readonly("vertices",
                             [](py::object self) {
                               const auto& mesh = self.cast<const skin::Mesh&>();
                               return viewOf(
                                   mesh.positions.empty() ? nullptr : mesh.positions[0].data(),
                                   mesh.positions.size(), 3, sizeof(morph::Vec3), self);
                             })
      .def_property_readonly("faces",
                             [](py::object self) {
                               const auto& mesh = self.cast<const skin::Mesh&>();
                               static_assert(sizeof(std::array<int, 3>) == 12, "packed faces");
                               return viewOf(
                                   mesh.triangles.empty() ? nullptr : mesh.triangles[0].data(),
                                   mesh.triangles.size(), 3, 12, self);
                             })
      .def_property_readonly("normals",
                             [](py::object self) {
                               const auto& mesh = self.cast<const skin::Mesh&>();
                               return viewOf(
                                   mesh.normals.empty() ? nullptr : mesh.normals[0].data(),
                                   mesh.normals.size(), 3, sizeof(Eigen::Vector3f), self);
                             })
      .def_property_readonly("uv",
                             [](py::object self) {
                               const auto& mesh = self.cast<const skin::Mesh&>();
                               return viewOf(mesh.uv.empty() ? nullptr : mesh.uv[0].data(),
                                             mesh.uv.size(), 2, sizeof(Eigen::Vector2f), self);
                             })
      .def("volume", &skin::signedVolume, "Signed enclosed volume (> 0: outward faces).")
      .def("area", &skin::surfaceArea, "Total area of the triangles.")
      .def("__repr__", [](const skin::Mesh& mesh) {
        return "<skelmorph.Mesh " + std::to_string(mesh.vertexCount()) + " vertices, " +
               std::to_string(mesh.triangleCount()) + " triangles>";
      });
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
    return skin::Profile::fromFile(name);
  }
  py::array_t<double> a = py::array_t<double>::ensure(profile);
  if (!a || a.ndim() != 2 || a.shape(1) != 2)
    throw io::InputError("profile: expected 'circle', 'square', a file name or a (k, 2) array");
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
  });
  return mesh;
}

// ---- convolution ------------------------------------------------------------------------------

skin::Mesh convolve(const py::handle& curves, const py::handle& radius, double voxel, double lambda,
                    double adaptivity, const std::optional<std::string>& vdb,
                    const std::string& velocity, int frame) {
  std::vector<vdb::ConvolutionCurve> cs;
  // One (n, 3) array, or a sequence of them.
  py::list items;
  if (py::isinstance<py::array>(curves) &&
      py::array(py::reinterpret_borrow<py::array>(curves)).ndim() == 2)
    items.append(curves);
  else
    for (const py::handle& c : curves)
      items.append(c);
  const morph::ScalarField r = fieldArg(radius, "radius", true, morph::ScalarField::Interp::Linear);
  for (std::size_t k = 0; k < items.size(); ++k) {
    const std::string what = "curves[" + std::to_string(k) + "]";
    std::vector<morph::Vec3> p = pointsArg(items[k], what);
    morph::validatePolyline(p, what.c_str());
    cs.push_back({std::move(p), r, 1.0});
  }
  if (vdb && !vdb->empty()) io::requireWritableOutput(*vdb);
  vdb::ConvolutionOptions o;
  o.voxelSize = voxel;
  o.lambda = lambda;
  o.frame = frame;
  skin::Mesh mesh;
  runReleased([&](PythonInterrupter& stop) {
    o.interrupter = &stop;
    const vdb::ConvolutionGrids grids = vdb::convolve(cs, o);
    if (vdb && !vdb->empty()) {
      vdb::VelocityOptions vo;
      vo.name = velocity;
      vo.frame = frame;
      vo.interrupter = &stop;
      vdb::writeConvolution(*vdb, grids, {}, vo, morph::UpAxis::Z, &stop);
    }
    io::checkInterrupt(&stop);
    mesh = vdb::meshLevelSet(*grids.surface, adaptivity);
  });
  return mesh;
}

// ---- scenes ---------------------------------------------------------------------------------

// A scene and, once asked for, its prepared form (timelines encoded, "avoid" choices made).
struct PyScene {
  std::shared_ptr<scene::Scene> scene;
  mutable std::shared_ptr<scene::PreparedScene> prepared;
  const scene::PreparedScene& prepare() const {
    if (!prepared) {
      py::gil_scoped_release release;
      prepared = std::make_shared<scene::PreparedScene>(scene::prepare(*scene));
    }
    return *prepared;
  }
};

struct PyFrame {
  int frame = 0;
  py::dict curves;                    ///< name -> (n, 3) float64
  py::dict tubes, convolutionMeshes;  ///< name -> Mesh
  std::vector<std::string> tightTubes;
};

PyFrame frameOf(const PyScene& s, int f) {
  if (f < s.scene->first || f > s.scene->last)
    throw io::InputError("frame " + std::to_string(f) + " is outside the scene's frames " +
                         std::to_string(s.scene->first) + "-" + std::to_string(s.scene->last));
  const scene::PreparedScene& p = s.prepare();
  scene::FrameResult r;
  runReleased([&](PythonInterrupter& stop) { r = scene::evaluateFrame(p, f, &stop); });
  PyFrame out;
  out.frame = f;
  for (auto& [name, curve] : r.curves)
    out.curves[py::str(name)] = pointsArray(std::move(curve.points));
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

scene::FrameRange framesArg(const py::handle& frames) {
  std::vector<int> v;
  if (py::isinstance<py::int_>(frames)) return {frames.cast<int>(), frames.cast<int>(), 1};
  if (py::isinstance(frames, py::module_::import("builtins").attr("range"))) {
    const int start = frames.attr("start").cast<int>(), stop = frames.attr("stop").cast<int>(),
              step = frames.attr("step").cast<int>();
    if (step < 1 || stop <= start) throw io::InputError("frames: an empty or descending range");
    return {start, start + (stop - 1 - start) / step * step, step};
  }
  try {
    v = frames.cast<std::vector<int>>();
  } catch (const py::cast_error&) {
  }
  if (v.size() < 2 || v.size() > 3)
    throw io::InputError("frames: expected a frame, a range or (first, last[, step])");
  return {v[0], v[1], v.size() == 3 ? v[2] : 1};
}

py::dict runScene(const PyScene& s, const std::optional<std::string>& out,
                  std::optional<int> threads, const py::object& chunk, const py::object& frames,
                  bool skipExisting, const py::object& progress, std::optional<double> memoryGiB) {
  scene::RunOptions o;
  if (out) o.out = *out;
  if (!frames.is_none()) o.frames = framesArg(frames);
  if (!chunk.is_none()) {
    const auto c = chunk.cast<std::pair<long long, long long>>();
    o.chunk = scene::Chunk{c.first, c.second};
  }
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
  const scene::PreparedScene& p = s.prepare();
  std::vector<std::string> out;
  std::vector<scene::SkinContact> found;
  runReleased([&](PythonInterrupter&) {
    found = scene::rangeContacts(p.scene, p.timelines, p.scene.first, p.scene.last);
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
      .def_readonly("frame", &PyFrame::frame)
      .def_readonly("curves", &PyFrame::curves, "skeleton name -> (n, 3) float64 points")
      .def_readonly("tubes", &PyFrame::tubes, "tube name -> Mesh")
      .def_readonly("convolution_meshes", &PyFrame::convolutionMeshes,
                    "convolution name -> Mesh (those whose mesh is on)")
      .def_readonly("tight_tubes", &PyFrame::tightTubes,
                    "tubes that fold in a tight bend on this frame");
  py::class_<PyScene>(m, "Scene", "A scene file (docs/scene-format.md), parsed and checked.")
      .def_static(
          "load",
          [](const std::string& path) {
            py::gil_scoped_release release;
            return PyScene{std::make_shared<scene::Scene>(scene::load(path)), nullptr};
          },
          "path"_a, "Reads and checks a scene file (InputError names file:line:column).")
      .def_static(
          "from_toml",
          [](const std::string& text, const std::string& name, const std::string& base) {
            return PyScene{std::make_shared<scene::Scene>(scene::parse(text, name, base)), nullptr};
          },
          "text"_a, "name"_a = "<string>", "base_dir"_a = ".",
          "Parses scene text; `name` is used in messages, `base_dir` resolves key files.")
      .def_static(
          "demo",
          [] {
            return PyScene{std::make_shared<scene::Scene>(
                               scene::parse(scene::demoScene(), "<embedded demo>", ".")),
                           nullptr};
          },
          "The embedded demo scene (what `skelmorph run` runs without a scene).")
      .def_property_readonly("path", [](const PyScene& s) { return s.scene->path; })
      .def_property_readonly("first", [](const PyScene& s) { return s.scene->first; })
      .def_property_readonly("last", [](const PyScene& s) { return s.scene->last; })
      .def_property_readonly("fps", [](const PyScene& s) { return s.scene->fps; })
      .def_property_readonly("folder", [](const PyScene& s) { return s.scene->folder; })
      .def_property_readonly(
          "up_axis", [](const PyScene& s) { return io::nameOf(morph::kUpAxisNames, s.scene->up); })
      .def_property_readonly("skeletons",
                             [](const PyScene& s) { return namesOf(s.scene->skeletons); })
      .def_property_readonly("tubes", [](const PyScene& s) { return namesOf(s.scene->tubes); })
      .def_property_readonly("convolutions",
                             [](const PyScene& s) { return namesOf(s.scene->convolutions); })
      .def("frame", &frameOf, "frame"_a,
           "That frame's curves and meshes in memory (no files are written).")
      .def("run", &runScene, "out"_a = py::none(), py::kw_only(), "threads"_a = py::none(),
           "chunk"_a = py::none(), "frames"_a = py::none(), "skip_existing"_a = false,
           "progress"_a = py::none(), "memory"_a = py::none(),
           "Writes what `skelmorph run` writes, byte for byte; returns the run's report.")
      .def("contacts", &contactsOf,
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
  py::class_<PyBlender>(m, "Blender")
      .def(py::init(&makeBlender), "key0"_a, "key1"_a, py::kw_only(), "method"_a = "q",
           "frame"_a = "rpaf", "roll"_a = "frenet", "twist_mode"_a = "separate",
           "samples"_a = py::none(), "closed"_a = py::none(), "twist"_a = py::none())
      .def("evaluate", &evaluateAt, "t"_a, py::kw_only(), "return_frames"_a = false)
      .def("_time_cpp", &timeCpp, "t"_a, "repeats"_a,
           "Seconds of each of `repeats` C++ Blender::evaluate calls at t into a reused curve, "
           "for bench/python_blend.py (the module's overhead against the C++ call).")
      .def_readonly("points", &PyBlender::points)
      .def_readonly("closed", &PyBlender::closed);
  py::class_<PyMixer>(m, "Mixer")
      .def(py::init(&makeMixer), "keys"_a, py::kw_only(), "method"_a = "q", "frame"_a = "rpaf",
           "roll"_a = "frenet", "twist_mode"_a = "separate", "samples"_a = py::none(),
           "twists"_a = py::none())
      .def("evaluate", &evaluateMix, "weights"_a, py::kw_only(), "return_frames"_a = false,
           "interp"_a = "linear")
      .def_readonly("points", &PyMixer::points)
      .def_property_readonly("keys", [](const PyMixer& m) { return m.mixer.keyCount(); });
  bindMesh(m);
  m.def("tube", &tube, "curve"_a, "radius"_a, py::kw_only(), "sides"_a = 16, "caps"_a = "flat",
        "profile"_a = py::none(), "cap_rings"_a = 8, "uv"_a = "world", "limit_radius"_a = false,
        "closed"_a = py::none());
  m.def("convolve", &convolve, "curves"_a, "radius"_a, "voxel"_a, py::kw_only(), "lambda_"_a = 1.2,
        "adaptivity"_a = 0.0, "vdb"_a = py::none(), "velocity"_a = "velocity", "frame"_a = 0);
  bindScene(m);
  bindAxial(m);
}
