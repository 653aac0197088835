// The names of a run's files, for the Blender add-on (docs/dcc.md) and other importers: the
// frame files' naming of the writers (scene/frame_files.h: NAME.####.EXT, NAME.-0003.EXT for
// negative frames), the files one frame of a scene writes (scene::frameOutputs, the list
// that drives writing), its point caches (scene::sequenceOutputs), and the closed-curve rule
// (morph::isClosed), so that an importer reads what was written without copying a rule.
#include "bind_files.h"

#include <pybind11/stl.h>

#include <climits>
#include <memory>
#include <string>

#include "arrays.h"
#include "skelmorph/io/error.h"
#include "skelmorph/io/format.h"
#include "skelmorph/io/names.h"
#include "skelmorph/morph/curve.h"
#include "skelmorph/scene/caches.h"
#include "skelmorph/scene/frame_files.h"
#include "skelmorph/scene/scene.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace skelmorph::python {
namespace {

std::string typeName(const py::handle& v) {
  return py::str(v.get_type().attr("__name__")).cast<std::string>();
}

// A str or os.PathLike of a str, without NUL bytes (the C++ side would cut the name there).
std::string textArg(const py::handle& value, const char* what) {
  py::object v = py::reinterpret_borrow<py::object>(value);
  if (!py::isinstance<py::str>(v) && py::hasattr(v, "__fspath__"))
    v = py::module_::import("os").attr("fspath")(v);
  if (!py::isinstance<py::str>(v))
    throw io::InputError(std::string(what) + ": expected a str, got a " + typeName(v));
  std::string s = v.cast<std::string>();
  if (s.find('\0') != std::string::npos)
    throw io::InputError(std::string(what) + ": contains a NUL byte");
  return s;
}

// A whole number (int, numpy integer: anything with __index__ but bool) within [lo, hi].
int frameArg(const py::handle& value, const char* what, long long lo, long long hi) {
  if (PyBool_Check(value.ptr()) || !PyIndex_Check(value.ptr()))
    throw io::InputError(std::string(what) + ": expected a whole number, got a " + typeName(value));
  const py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(value.ptr()));
  if (!index) throw py::error_already_set();
  int overflow = 0;
  const long long f = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
  if (f == -1 && PyErr_Occurred()) throw py::error_already_set();
  if (overflow || f < lo || f > hi)
    throw io::InputError(std::string(what) + ": " + py::str(index).cast<std::string>() +
                         " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<int>(f);
}

// The files one frame of `s` writes into `dir`: dicts of kind, name, ext and path.
py::list frameFiles(const scene::Scene& s, const std::string& dir, const py::handle& frame) {
  const int f = frameArg(frame, "frame", s.first, s.last);
  py::list out;
  for (const scene::Output& o : scene::frameOutputs(s, dir, f))
    out.append(py::dict("kind"_a = io::nameOf(scene::kOutputKindNames, o.kind), "name"_a = o.name,
                        "ext"_a = o.ext, "path"_a = o.path));
  return out;
}

py::list cacheFiles(const scene::Scene& s, const std::string& dir) {
  py::list out;
  for (const scene::CacheOutput& c : scene::sequenceOutputs(s, dir))
    out.append(py::dict("tube"_a = s.tubes[c.tube].name, "format"_a = io::extension(c.format),
                        "path"_a = c.path));
  return out;
}

// A namespace of the scene's files in `out` (no instance of a bound class: nothing to leave
// uninitialised), its frame(f) a function holding the scene.
py::object sceneFiles(const py::handle& path, const py::handle& out) {
  const std::string p = textArg(path, "path"), dir = textArg(out, "out");
  std::shared_ptr<const scene::Scene> s;
  {
    py::gil_scoped_release release;
    s = std::make_shared<const scene::Scene>(scene::load(p));
  }
  py::cpp_function frame([s, dir](const py::handle& f) { return frameFiles(*s, dir, f); },
                         py::name("frame"), "frame"_a,
                         "The files the run writes for a frame in [first, last], in the order "
                         "it writes them.");
  return py::module_::import("types").attr("SimpleNamespace")(
      "path"_a = s->path, "out"_a = dir, "first"_a = s->first, "last"_a = s->last,
      "velocity"_a = s->velocity, "caches"_a = cacheFiles(*s, dir), "frame"_a = frame);
}

}  // namespace

void bindFiles(py::module_& m) {
  m.def(
      "frame_path",
      [](const py::handle& folder, const py::handle& name, const py::handle& frame,
         const py::handle& ext) {
        return scene::frameName(textArg(folder, "folder"), textArg(name, "name"),
                                frameArg(frame, "frame", INT_MIN, INT_MAX), textArg(ext, "ext"));
      },
      "folder"_a, "name"_a, "frame"_a, "ext"_a,
      "folder/NAME.####.EXT, the name skelmorph's writers give a frame's file (4 digits, more "
      "when needed; frame -3 is NAME.-0003.EXT).");
  m.def(
      "is_closed",
      [](const py::handle& points) { return morph::isClosed(pointsArg(points, "points")); },
      "points"_a,
      "Whether an (n, 3) curve is a closed loop as files and scenes spell it (at least 3 "
      "distinct points, the first repeated at the end).");
  m.def("scene_files", &sceneFiles, "path"_a, "out"_a,
        "The files a run of the scene at `path` writes into the folder `out`, the scene read "
        "and checked as Scene.load does (InputError names file:line:column): a namespace of "
        "path, out, first, last, velocity (the .vdb files' vec3s grid), caches (dicts of tube, "
        "format 'pc2' or 'mdd', path) and frame(f) (dicts of kind 'curve', 'tube', 'vdb', "
        "'convolution_mesh', 'preview_exr', 'preview_passes' or 'preview_png', name, ext and "
        "path, in the order written).");
}

}  // namespace skelmorph::python
