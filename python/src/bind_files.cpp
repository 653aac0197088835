// The names of a run's files, for the Blender add-on (docs/dcc.md) and other importers: the
// frame files' naming of the writers (scene/frame_files.h: NAME.####.EXT, NAME.-0003.EXT for
// negative frames), the files one frame of a scene writes (scene::frameOutputs, the list
// that drives writing), its point caches (scene::sequenceOutputs), and the closed-curve rule
// (morph::isClosed), so that an importer reads what was written without copying a rule; and
// the readers and writers an importer needs (point caches: skin/point_cache.h; curves:
// morph/curve_io.h; OFF and other meshes: skin/user_mesh.h) and the names of the scene
// options (the libraries' io::NameTable tables), so that a DCC add-on offers what a scene takes.
#include "bind_files.h"

#include <pybind11/stl.h>

#include <algorithm>

#include <climits>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "arrays.h"
#include "skelmorph/io/error.h"
#include "skelmorph/io/format.h"
#include "skelmorph/io/names.h"
#include "skelmorph/io/text.h"
#include "skelmorph/morph/blend.h"
#include "skelmorph/morph/curve.h"
#include "skelmorph/morph/curve_io.h"
#include "skelmorph/morph/frames.h"
#include "skelmorph/morph/timeline.h"
#include "skelmorph/scene/caches.h"
#include "skelmorph/scene/frame_files.h"
#include "skelmorph/scene/scene.h"
#include "skelmorph/skin/point_cache.h"
#include "skelmorph/skin/profile.h"
#include "skelmorph/skin/tube.h"
#include "skelmorph/skin/user_mesh.h"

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
  for (const scene::CacheOutput& c : scene::sequenceOutputs(s, dir)) {
    // c.tube indexes the deforms for a deformed mesh's cache
    const bool deform = c.kind == scene::Output::Kind::DeformMesh;
    const std::string& name = deform ? s.deforms[c.tube].name : s.tubes[c.tube].name;
    // a deformed mesh's own mesh file (and OBJ object): the topology its cache's points are
    // of, for a reader of a cache without frame files (formats = ["pc2"])
    const scene::Deform* d = deform ? &s.deforms[c.tube] : nullptr;
    out.append(py::dict(
        "kind"_a = io::nameOf(scene::kOutputKindNames, c.kind), "name"_a = name,
        "tube"_a = deform ? py::object(py::none()) : py::str(name),
        "format"_a = io::extension(c.format), "path"_a = c.path,
        "mesh"_a = d ? py::object(py::str(d->meshPath)) : py::object(py::none()),
        "object"_a = d && d->object ? py::object(py::str(*d->object)) : py::object(py::none())));
  }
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

py::object namespaceOf(py::kwargs fields) {
  return py::module_::import("types").attr("SimpleNamespace")(**fields);
}

// A point cache read whole: samples (S, n, 3) float32, the first frame and fps.
py::object readCache(const py::handle& path) {
  const std::string p = textArg(path, "path");
  skin::PointCache c;
  {
    py::gil_scoped_release release;
    c = skin::readPointCache(p);
  }
  py::array_t<float> samples(
      {py::ssize_t(c.info.frames), py::ssize_t(c.info.points), py::ssize_t(3)});
  std::copy(c.xyz.begin(), c.xyz.end(), samples.mutable_data());
  py::kwargs f;
  f["samples"] = samples;
  f["first"] = c.info.first;
  f["fps"] = c.info.fps;
  return namespaceOf(f);
}

// samples (S, n, 3) of real numbers, all finite, written as a .pc2 or .mdd (by extension).
void writeCache(const py::handle& path, const py::handle& samples, const py::handle& first,
                const py::handle& fps) {
  const std::string p = textArg(path, "path");
  const auto a = realArray(samples, "samples", "an (S, n, 3) float array", 3);
  const auto r = a.unchecked<3>();
  if (r.shape(0) < 1 || r.shape(1) < 1 || r.shape(2) != 3 || r.shape(1) > INT_MAX ||
      r.shape(0) > INT_MAX)
    throw io::InputError("samples: expected an (S, n, 3) float array with S, n >= 1, got shape (" +
                         std::to_string(r.shape(0)) + ", " + std::to_string(r.shape(1)) + ", " +
                         std::to_string(r.shape(2)) + ")");
  skin::PointCacheInfo info;
  info.frames = int(r.shape(0));
  info.points = int(r.shape(1));
  info.first = frameArg(first, "first", -(1 << 24), 1 << 24);  // exact in a PC2's float32
  info.fps = numberArg(fps, "fps");
  if (!(info.fps > 0) || !std::isfinite(info.fps))
    throw io::InputError("fps: expected a positive number, got " + io::number(info.fps));
  std::vector<morph::Vec3> xyz(std::size_t(r.shape(0)) * std::size_t(r.shape(1)));
  for (py::ssize_t s = 0; s < r.shape(0); ++s)
    for (py::ssize_t i = 0; i < r.shape(1); ++i) {
      morph::Vec3& v = xyz[std::size_t(s) * std::size_t(r.shape(1)) + std::size_t(i)];
      v = morph::Vec3(r(s, i, 0), r(s, i, 1), r(s, i, 2));
      if (!v.allFinite())
        throw io::InputError("samples: sample " + std::to_string(s) + " point " +
                             std::to_string(i) + " is not finite");
    }
  py::gil_scoped_release release;
  const std::size_t n = std::size_t(info.points);
  skin::writePointCache(p, info, [&](int k, std::vector<morph::Vec3>& out) {
    out.assign(xyz.begin() + std::ptrdiff_t(std::size_t(k) * n),
               xyz.begin() + std::ptrdiff_t(std::size_t(k + 1) * n));
  });
}

py::array readCurve(const py::handle& path, const py::handle& object) {
  const std::string p = textArg(path, "path");
  std::optional<std::string> o;
  if (!object.is_none()) o = textArg(object, "object");
  std::vector<morph::Vec3> points;
  {
    py::gil_scoped_release release;
    points = morph::readPolyline(p, o);
  }
  return pointsArray(std::move(points));
}

void writeCurve(const py::handle& path, const py::handle& points) {
  const std::string p = textArg(path, "path");
  const std::vector<morph::Vec3> pts = pointsArg(points, "points");
  if (pts.size() < 2) throw io::InputError("points: a curve has at least 2 points");
  py::gil_scoped_release release;
  morph::writePolyline(p, pts);
}

// A mesh file's vertices (V, 3) float64 and its polygons as face_offsets (F + 1) and
// face_vertices, the arrays Blender's Mesh.polygons / loops foreach_set take.
py::object readMesh(const py::handle& path, const py::handle& object) {
  const std::string p = textArg(path, "path");
  std::optional<std::string> name;
  if (!object.is_none()) name = textArg(object, "object");
  skin::UserMesh m;
  {
    py::gil_scoped_release release;
    m = skin::readUserMesh(p, name);
  }
  // (C, 2) float64 texture coordinates of the corners, when every corner has one
  py::object uv = py::none();
  const bool everyCorner =
      !m.cornerUvs.empty() &&
      std::none_of(m.cornerUvs.begin(), m.cornerUvs.end(), [](int i) { return i < 0; });
  if (everyCorner) {
    py::array_t<double> a({py::ssize_t(m.cornerUvs.size()), py::ssize_t(2)});
    double* out = a.mutable_data();
    for (std::size_t c = 0; c < m.cornerUvs.size(); ++c) {
      out[2 * c] = m.uvs[m.cornerUvs[c]][0];
      out[2 * c + 1] = m.uvs[m.cornerUvs[c]][1];
    }
    uv = a;
  }
  py::array_t<std::int64_t> offsets(py::ssize_t(m.faceOffsets.size()));
  std::copy(m.faceOffsets.begin(), m.faceOffsets.end(), offsets.mutable_data());
  py::array_t<std::int32_t> corners(py::ssize_t(m.faceVertices.size()));
  std::copy(m.faceVertices.begin(), m.faceVertices.end(), corners.mutable_data());
  py::kwargs f;
  f["vertices"] = pointsArray(std::move(m.positions));
  f["face_offsets"] = offsets;
  f["face_vertices"] = corners;
  f["uv"] = uv;
  return namespaceOf(f);
}

template <class E, std::size_t N>
py::dict choice(const io::NameTable<E, N>& table, E byDefault) {
  py::list names;
  for (const auto& e : table)
    names.append(e.name);
  return py::dict("names"_a = py::tuple(names), "default"_a = io::nameOf(table, byDefault));
}

// The scene's choices of a [[skeleton]] and a [[tube]] (docs/scene-format.md), by their
// keys: the names in the tables' order and the default a scene takes when the key is absent.
py::dict optionNames() {
  const morph::TimelineOptions timeline;
  const scene::Skeleton skeleton;
  const skin::TubeOptions tube;
  py::dict d;
  d["method"] = choice(morph::kMethodNames, timeline.blend.method);
  d["frame"] = choice(morph::kFrameTypeNames, timeline.blend.frame);
  d["roll"] = choice(morph::kRollNames, timeline.blend.roll);
  d["interpolation"] = choice(morph::kTimelineInterpNames, timeline.interp);
  d["twist_mode"] = choice(morph::kTwistModeNames, timeline.blend.twistMode);
  d["self_intersection"] = choice(scene::kSelfIntersectionNames, skeleton.selfIntersection);
  // A [[tube]] without `profile` is a circle (libscene/src/parse.cpp).
  d["profile"] = choice(skin::kProfileShapeNames, skin::ProfileShape::Circle);
  d["caps"] = choice(skin::kCapsNames, tube.caps);
  d["uv"] = choice(skin::kUvUnitsNames, tube.uvUnits);
  return d;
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
        "path, out, first, last, velocity (the .vdb files' vec3s grid), caches (dicts of kind "
        "'tube' or 'deform', name, tube (the name, None for a deform), format 'pc2' or 'mdd', "
        "path) and frame(f) (dicts of kind 'curve', 'tube', 'vdb', "
        "'convolution_mesh', 'preview_exr', 'preview_passes' or 'preview_png', name, ext and "
        "path, in the order written).");
  m.def("read_point_cache", &readCache, "path"_a,
        "A .pc2 or .mdd point cache (by extension) read whole: a namespace of samples (S, n, "
        "3) float32, first (the first frame's number) and fps. InputError names the file when "
        "it is not one (truncated, a bad header, a size that does not match it).");
  m.def("write_point_cache", &writeCache, "path"_a, "samples"_a, py::kw_only(), "first"_a = 1,
        "fps"_a = 24.0,
        "Writes samples (S, n, 3), one a frame from frame `first`, as a .pc2 or .mdd point "
        "cache (by extension), atomically: on any failure no file is left (InputError for bad "
        "samples or a wrong extension, OutputError when it cannot be written).");
  m.def("read_curve", &readCurve, "path"_a, "object"_a = py::none(),
        "A polyline from an .xyz or .obj file as skelmorph's commands and scenes read it: (n, "
        "3) float64, a closed loop with its first point repeated at the end; `object` picks "
        "an OBJ object by its o name. InputError names file:line.");
  m.def("write_curve", &writeCurve, "path"_a, "points"_a,
        "Writes an (n, 3) polyline as .xyz or .obj (by extension), each coordinate in the "
        "shortest form that reads back to the same double, atomically.");
  m.def("read_mesh", &readMesh, "path"_a, "object"_a = py::none(),
        "A mesh file (.obj, .ply, .off) as skelmorph reads user meshes (object: an OBJ object "
        "picked by name, as a [[deform]]'s): a namespace of vertices (V, 3) float64, "
        "face_offsets (F + 1) int64, face_vertices int32 (face f's corners are "
        "face_vertices[face_offsets[f]:face_offsets[f + 1]]) and uv, the corners' (C, 2) "
        "float64 texture coordinates when every corner has one, else None.");
  m.def("option_names", &optionNames,
        "The choices of a scene's [[skeleton]] and [[tube]] keys method, frame, roll, "
        "interpolation, twist_mode, self_intersection, profile, caps and uv: a dict of key -> "
        "{'names': the accepted names in order, 'default': the name a scene takes without "
        "the key}.");
}

}  // namespace skelmorph::python
