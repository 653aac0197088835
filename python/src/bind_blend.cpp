// skelmorph.Blender and skelmorph.Mixer (libmorph's morph::Blender and morph::Mixer): two key
// curves blended at times, K keys mixed by weights, on numpy arrays.
#include "bind_blend.h"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "arrays.h"
#include "binding.h"
#include "skelmorph/io/error.h"
#include "skelmorph/io/names.h"
#include "skelmorph/morph/blend.h"
#include "skelmorph/morph/closure.h"
#include "skelmorph/morph/frames.h"
#include "skelmorph/morph/mix.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace skelmorph::python {
namespace {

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

// The keyword arguments Blender and Mixer share, their defaults morph::BlendOptions'.
struct BlendDefaults {
  morph::BlendOptions o;
  std::string method{io::nameOf(morph::kMethodNames, o.method)};
  std::string frame{io::nameOf(morph::kFrameTypeNames, o.frame)};
  std::string roll{io::nameOf(morph::kRollNames, o.roll)};
  std::string twistMode{io::nameOf(morph::kTwistModeNames, o.twistMode)};
};

constexpr const char* kBlenderDoc =
    R"(Two key curves encoded once (the paper's intrinsic form), evaluated at any time.

key0, key1: (n, 3) float arrays, the curves at t = 0 and t = 1. They need the same point
    count unless `samples` resamples both by arc length to that many points.
method: "q" (slerp of the frame progressions: linear angular velocity) or "a" (lerp of
    the turning and binormal angles: curvature and torsion).
frame: "rpaf" (rotation-minimising) or "frenet", the adapted frame of both keys.
roll: "frenet" (both keys start with the Frenet frame at their first bend, the paper) or
    "minimal" (the second key rolled to minimise the deformation).
twist_mode: "separate" (twist apart, geometry unchanged) or "global".
closed: None blends loops when both keys are closed (last point equal to the first);
    True requires it; False blends them as open curves.
twist: a twist (radians) of the second key's frames about the tangent: a number or a
    (k, 2) array of (normalised arc length, angle) rows.

The numbers are those of `skelmorph blend` for the same keys and options, bit for bit.)";

constexpr const char* kBlenderEvaluateDoc =
    R"(The in-between at time t in [0, 1]: an (m, 3) float64 array of points.

t may be a 1-D array of times: a (T, m, 3) stack. With return_frames=True, a tuple
(points, frames), frames (m - 1, 3, 3) (or (T, m - 1, 3, 3)) rotation matrices whose
columns are the tangent, normal and binormal of each edge.)";

constexpr const char* kMixerDoc =
    R"(K >= 1 key curves encoded once, mixed by weights in intrinsic space (blend shapes).

keys: a sequence of K (n, 3) float arrays of one point count (or any counts with
    `samples`, which resamples each by arc length), all open or all closed (last point =
    first): loops mix as loops, closed with the least change (docs/blend-shapes.md).
Edge lengths and method A's angles are mixed as weighted sums, method Q's frame
progressions and the first frame as a weighted geodesic mean about the keys' Karcher
mean: two keys with weights (1 - t, t) give Blender(...).evaluate(t) within 1e-12 of
the length. roll="minimal" rolls every key to the first key's frames.
twists: None, or K entries (None or a twist field as in Blender) for each key's frames.
See docs/blend-shapes.md.)";

constexpr const char* kMixerEvaluateDoc = R"(The mix: an (m, 3) float64 array of points.

weights: K numbers summing to 1 (a weight may be negative or above 1: extrapolation;
    refused where an edge would not stay positive), or a (T, K) array (a (T, m, 3)
    stack back), or K entries of which some are (k, 2) arrays of (u, weight) rows:
    masks, weights varying along the first key's normalised arc length u (with
    interp "linear" or "smooth"), summing to 1 at every u.
With return_frames=True, (points, frames) as Blender.evaluate.)";

}  // namespace

void bindBlend(py::module_& m) {
  const BlendDefaults d;
  py::class_<PyBlender> blender(m, "Blender", kBlenderDoc);
  blender
      .def(py::init(&makeBlender), "key0"_a, "key1"_a, py::kw_only(), "method"_a = d.method,
           "frame"_a = d.frame, "roll"_a = d.roll, "twist_mode"_a = d.twistMode,
           "samples"_a = py::none(), "closed"_a = py::none(), "twist"_a = py::none())
      .def("evaluate", method(&evaluateAt, "Blender"), "t"_a, py::kw_only(),
           "return_frames"_a = false, kBlenderEvaluateDoc)
      .def("_time_cpp", method(&timeCpp, "Blender"), "t"_a, "repeats"_a,
           "Seconds of each of `repeats` C++ Blender::evaluate calls at t into a reused curve, "
           "for bench/python_blend.py (the module's overhead against the C++ call).")
      .def_property_readonly(
          "points", guarded<PyBlender>([](const PyBlender& b) { return b.points; }, "Blender"),
          "the point count of every in-between")
      .def_property_readonly(
          "closed", guarded<PyBlender>([](const PyBlender& b) { return b.closed; }, "Blender"),
          "the keys blend as loops");
  refuseSecondInit(blender, "Blender");
  py::class_<PyMixer> mixer(m, "Mixer", kMixerDoc);
  mixer
      .def(py::init(&makeMixer), "keys"_a, py::kw_only(), "method"_a = d.method,
           "frame"_a = d.frame, "roll"_a = d.roll, "twist_mode"_a = d.twistMode,
           "samples"_a = py::none(), "twists"_a = py::none())
      .def("evaluate", method(&evaluateMix, "Mixer"), "weights"_a, py::kw_only(),
           "return_frames"_a = false, "interp"_a = "linear", kMixerEvaluateDoc)
      .def_property_readonly("points",
                             guarded<PyMixer>([](const PyMixer& x) { return x.points; }, "Mixer"),
                             "the point count of every mix")
      .def_property_readonly(
          "keys", guarded<PyMixer>([](const PyMixer& x) { return x.mixer.keyCount(); }, "Mixer"),
          "K, the number of keys");
  refuseSecondInit(mixer, "Mixer");
}

}  // namespace skelmorph::python
