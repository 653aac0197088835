// skelmorph.Scene and skelmorph.Frame (libscene): a scene file parsed and checked, one frame
// evaluated in memory, a run writing what `skelmorph run` writes.
#include "bind_scene.h"

#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <climits>
#include <cmath>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "arrays.h"
#include "binding.h"
#include "skelmorph/io/error.h"
#include "skelmorph/io/names.h"
#include "skelmorph/morph/frames.h"
#include "skelmorph/scene/clearance.h"
#include "skelmorph/scene/edit.h"
#include "skelmorph/scene/run.h"
#include "skelmorph/scene/scene.h"
#include "skelmorph/skin/mesh.h"
#include "work.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace skelmorph::python {
namespace {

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
  py::object frame;                   ///< the frame asked for: an int when whole, else a float
  py::dict curves;                    ///< name -> (n, 3) float64
  py::dict curveFrames;               ///< name -> (n - 1, 3, 3) float64, columns T, N, B
  py::dict tubes, convolutionMeshes;  ///< name -> Mesh
  py::dict deforms;                   ///< name -> {"positions": (V, 3), "normals": (K, 3)} float64
  std::vector<std::string> tightTubes;
};

// frame: a whole or fractional frame number (12, 12.5: sub-frames for motion blur), within
// the scene's frames (scene::requireFrame, the library's rule and message).
PyFrame frameOf(const PyScene& s, const py::handle& frame) {
  if (py::isinstance<py::bool_>(frame))
    throw io::InputError("frame: expected a frame number, got a bool");
  const double f = numberArg(frame, "frame", "a frame number");
  scene::requireFrame(*s.scene, f);
  const std::shared_ptr<const scene::PreparedScene> p = s.prepare();
  scene::FrameResult r;
  runReleased([&](PythonInterrupter& stop) { r = scene::evaluateFrame(*p, f, &stop); });
  PyFrame out;
  if (f == std::floor(f))
    out.frame = py::int_(static_cast<long long>(f));
  else
    out.frame = py::float_(f);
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
  if (memoryGiB) o.memory = scene::memoryBytes(*memoryGiB, "memory");
  PythonInterrupter* stop = nullptr;
  CallbackProgress p(progress, stop);
  scene::RunReport report;
  runReleased([&](PythonInterrupter& interrupter) {
    stop = &interrupter;
    report = scene::run(*s.scene, o, &p, &interrupter);
  });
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

// A new scene: `s` with one key's points replaced (scene::withKeyPoints, the parser's checks),
// sharing what did not change: the other skeletons' timelines, the bindings of the meshes
// that do not follow the skeleton, when `s` was prepared (scene::reprepare); else prepared
// in full when a frame is asked for.
PyScene withKeyPoints(const PyScene& s, const std::string& skeleton, const py::handle& key,
                      const py::handle& points) {
  const scene::Scene& sc = *s.scene;
  std::size_t i = 0;
  while (i < sc.skeletons.size() && sc.skeletons[i].name != skeleton)
    ++i;
  if (i == sc.skeletons.size()) {
    std::string names;
    for (const scene::Skeleton& sk : sc.skeletons)
      names += (names.empty() ? "'" : ", '") + sk.name + "'";
    throw io::InputError("skeleton: the scene has no skeleton '" + skeleton + "' (it has " + names +
                         ")");
  }
  const scene::Skeleton& sk = sc.skeletons[i];
  const std::string w = "skeleton '" + sk.name + "'";
  if (py::isinstance<py::bool_>(key))
    throw io::InputError("key_index: expected a key index of " + w + ", got a bool");
  const std::size_t k = std::size_t(
      integerArg(key, "key_index (" + w + " has " + std::to_string(sk.keys.size()) + " keys)", 0,
                 static_cast<long long>(sk.keys.size()) - 1));
  std::vector<morph::Vec3> pts = pointsArg(points, w + " key " + std::to_string(k) + " points");
  std::shared_ptr<const scene::PreparedScene> before;
  PyScene out;
  runReleased([&](PythonInterrupter& stop) {
    {
      std::lock_guard<std::mutex> hold(s.prepared->lock);
      before = s.prepared->value;
    }
    scene::Scene edited = scene::withKeyPoints(sc, i, k, std::move(pts));
    if (before)
      out.prepared->value =
          std::make_shared<const scene::PreparedScene>(scene::reprepare(*before, edited, i, &stop));
    out.scene = std::make_shared<scene::Scene>(std::move(edited));
  });
  return out;
}

template <class T>
std::vector<std::string> namesOf(const std::vector<T>& items) {
  std::vector<std::string> out;
  for (const T& t : items)
    out.push_back(t.name);
  return out;
}

}  // namespace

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
           "That frame's curves and meshes in memory (no files are written); a fractional frame\n"
           "(12.5) lies between its whole frames.")
      .def("run", method(&runScene, "Scene"), "out"_a = py::none(), py::kw_only(),
           "threads"_a = py::none(), "chunk"_a = py::none(), "frames"_a = py::none(),
           "skip_existing"_a = false, "progress"_a = py::none(), "memory"_a = py::none(),
           "Writes what `skelmorph run` writes, byte for byte; returns the run's report.")
      .def("with_key_points", method(&withKeyPoints, "Scene"), "skeleton"_a, "key_index"_a,
           "points"_a,
           "A new Scene: this one with key `key_index` of `skeleton` holding `points` ((n, 3),\n"
           "checked as a scene file's key points are); what did not change is shared, and once\n"
           "this scene was prepared (a frame asked for) only that skeleton is prepared again.")
      .def("contacts", method(&contactsOf, "Scene"),
           "Where a skin passes through itself, over every frame: one line per contact.");
}

}  // namespace skelmorph::python
