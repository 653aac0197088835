// skelmorph.TubeBuilder: the tube of one curve after another (a live object's frames) into
// buffers kept between builds (skin::TubeBuilder), seen from numpy without copies; the faces
// are written (and reported) only when they change. docs/performance.md ("Live in Blender")
// says how a DCC uses it.
#include "bind_live.h"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

#include "arrays.h"
#include "bind_axial.h"
#include "bind_mesh.h"
#include "skelmorph/io/error.h"
#include "skelmorph/io/names.h"
#include "skelmorph/morph/closure.h"
#include "skelmorph/morph/frames.h"
#include "skelmorph/skin/mesh_io.h"
#include "skelmorph/skin/tube.h"
#include "skelmorph/skin/tube_builder.h"
#include "work.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace skelmorph::python {
namespace {

// One size of tube: what the views of it see. A build of another size while views of these
// are alive makes new buffers (the views keep these, unchanged); of the same size it writes
// into these (the views see the new values).
struct LiveBuffers {
  explicit LiveBuffers(skin::TubeParts parts) : builder({}, parts) {}
  skin::TubeBuilder builder;
  std::vector<Eigen::Vector3f> positions32;  ///< builder.mesh().positions rounded to float
};

class PyTubeBuilder {
 public:
  PyTubeBuilder(const py::handle& radius, int sides, const std::string& caps,
                const py::handle& profile, int capRings, const std::string& uv, bool limitRadius,
                std::optional<bool> closed, double rotation, bool positionsOnly)
      : closed_(closed),
        parts_(positionsOnly ? skin::TubeParts::Positions : skin::TubeParts::All),
        buffers_(std::make_shared<LiveBuffers>(parts_)) {
    buffers_->builder.options() =
        tubeOptionsArg(radius, sides, caps, profile, capRings, uv, limitRadius, rotation);
  }

  bool build(const py::handle& curve, const py::handle& frames) {
    std::unique_lock<std::mutex> lock(busy_, std::try_to_lock);
    if (!lock.owns_lock())
      throw py::value_error("TubeBuilder.build: this builder is building in another thread");
    std::vector<morph::Vec3> points = pointsArg(curve, "curve");
    morph::validatePolyline(points, "curve");
    const bool closed = closedArg(closed_, points);
    // The curve's own frames (a blend's, Scene.frame's curve_frames), else RPAF as tube's.
    const bool own = !frames.is_none();
    std::vector<morph::Quat> given;
    if (own) given = framesArg(frames, "frames", points.size() - 1);
    skin::TubeOptions o = buffers_->builder.options();
    o.closed = closed;
    const skin::TubeSize size = skin::tubeSize(points.size(), o);
    const skin::Mesh& now = buffers_->builder.mesh();
    if (buffers_.use_count() > 1 &&
        (size.vertices != now.vertexCount() || size.triangles != now.triangleCount() ||
         o.closed != buffers_->builder.options().closed)) {  // views alive: keep these as they are
      auto fresh = std::make_shared<LiveBuffers>(parts_);
      fresh->builder.options() = o;
      buffers_ = std::move(fresh);
    }
    // Until this build is done: after a failed one the caller has seen no faces, so the next
    // build reports them changed whatever the C++ builder kept.
    const bool seen = built_;
    built_ = false;
    LiveBuffers& b = *buffers_;
    runReleased([&](PythonInterrupter& stop) {
      b.builder.options().closed = closed;
      b.builder.options().interrupter = &stop;
      try {
        const morph::Curve c{points,
                             !own ? morph::polylineFrames(points, morph::FrameType::Rpaf, closed)
                                  : std::move(given)};
        b.builder.build(c);
      } catch (...) {
        b.builder.options().interrupter = nullptr;
        throw;
      }
      b.builder.options().interrupter = nullptr;
      const skin::Mesh& mesh = b.builder.mesh();
      skin::checkMeshValues(mesh, "tube");  // skelmorph.tube's refusal (a UV beyond a float)
      b.positions32.resize(mesh.positions.size());
      tbb::task_group_context own(tbb::task_group_context::isolated);  // never cut short
      tbb::parallel_for(
          tbb::blocked_range<std::size_t>(0, mesh.positions.size(), 1 << 14),
          [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t v = r.begin(); v < r.end(); ++v)
              b.positions32[v] = mesh.positions[v].cast<float>();
          },
          own);
    });
    built_ = true;
    facesChanged_ = b.builder.topologyChanged() || !seen;
    uvChanged_ = b.builder.uvChanged() || facesChanged_;
    return facesChanged_;
  }

  // A read-only view of `rows` that keeps the buffers alive.
  template <class T, class V>
  py::array view(const std::vector<V>& rows, std::size_t columns) const {
    // A view made while another thread builds could see buffers being reallocated.
    std::unique_lock<std::mutex> lock(busy_, std::try_to_lock);
    if (!lock.owns_lock())
      throw py::value_error("TubeBuilder: this builder is building in another thread");
    if (!built_)
      throw py::value_error(
          "TubeBuilder: no tube yet (build(curve) has not been called, or the last build "
          "failed)");
    auto* keep = new std::shared_ptr<LiveBuffers>(buffers_);
    py::capsule owner(keep, [](void* p) { delete static_cast<std::shared_ptr<LiveBuffers>*>(p); });
    return viewOf(rows.empty() ? nullptr : reinterpret_cast<const T*>(rows[0].data()), rows.size(),
                  columns, sizeof(V), owner);
  }
  const skin::Mesh& mesh() const { return buffers_->builder.mesh(); }
  // Normals and uv: refused by a builder of positions alone (it writes none).
  const skin::Mesh& attributes(const char* what) const {
    if (parts_ == skin::TubeParts::Positions)
      throw py::value_error(std::string("TubeBuilder.") + what +
                            ": this builder writes positions and faces alone "
                            "(positions_only=True)");
    return mesh();
  }
  const LiveBuffers& buffers() const { return *buffers_; }
  bool built() const { return built_; }
  bool facesChanged() const { return built_ && facesChanged_; }
  bool uvChanged() const { return built_ && uvChanged_; }

 private:
  std::optional<bool> closed_;
  skin::TubeParts parts_;
  std::shared_ptr<LiveBuffers> buffers_;
  mutable std::mutex busy_;  ///< held by build (the GIL is released meanwhile)
  bool built_ = false, facesChanged_ = false, uvChanged_ = false;
};

// The builder of `self`: TypeError when it is none or was never initialised (made by
// TubeBuilder.__new__ without __init__: its memory is whatever it was). module.cpp's
// initialised<T> is the same rule for the module's other classes.
PyTubeBuilder& builderOf(const py::handle& self) {
  static const py::detail::type_info* info = py::detail::get_type_info(typeid(PyTubeBuilder));
  if (!info || !PyObject_TypeCheck(self.ptr(), info->type))
    throw py::type_error("expected a skelmorph.TubeBuilder, got " + typeName(self));
  const py::detail::value_and_holder vh =
      reinterpret_cast<py::detail::instance*>(self.ptr())->get_value_and_holder(info, false);
  if (!vh || !vh.holder_constructed())
    throw py::type_error(
        "this skelmorph.TubeBuilder was never initialised (made by __new__ without "
        "__init__); make one with its constructor");
  return *vh.value_ptr<PyTubeBuilder>();
}

template <class F>
auto guarded(F get) {
  return [get](py::handle self) { return get(builderOf(self)); };
}

}  // namespace

void bindLive(py::module_& m) {
  static_assert(sizeof(std::array<int, 3>) == 12 && sizeof(Eigen::Vector3f) == 12, "packed rows");
  py::class_<PyTubeBuilder>(
      m, "TubeBuilder",
      "skelmorph.tube of one curve after another into buffers kept between builds: each "
      "build's arrays are skelmorph.tube(curve, **options)'s, bit for bit; the faces are "
      "written only when they change (build returns True). The arrays are read-only views of "
      "the builder's buffers: a build of the same size writes new values into them; after a "
      "build of another size the views taken before keep the old values (and their memory).")
      .def(py::init([](const py::handle& radius, int sides, const std::string& caps,
                       const py::handle& profile, int capRings, const std::string& uv,
                       bool limitRadius, std::optional<bool> closed, double rotation,
                       bool positionsOnly) {
             return std::make_unique<PyTubeBuilder>(radius, sides, caps, profile, capRings, uv,
                                                    limitRadius, closed, rotation, positionsOnly);
           }),
           "radius"_a, py::kw_only(), "sides"_a = 16, "caps"_a = "flat", "profile"_a = py::none(),
           "cap_rings"_a = 8, "uv"_a = "world", "limit_radius"_a = false, "closed"_a = py::none(),
           "rotation"_a = 0.0, "positions_only"_a = false,
           "The options of skelmorph.tube, checked as it checks them; `rotation` turns the "
           "profile about the tangent (radians, a scene's [[tube]] rotation). `positions_only`: "
           "each build writes the vertices and faces alone (skelmorph.tube's, bit for bit), no "
           "normals or uv (a preview its DCC shades itself, with no UV map: about 2.5 times "
           "faster); `normals` and `uv` are then refused.")
      .def(
          "build",
          [](py::handle self, const py::handle& curve, const py::handle& frames) {
            return builderOf(self).build(curve, frames);
          },
          "curve"_a, py::kw_only(), "frames"_a = py::none(),
          "Builds the tube of `curve` (n, 3), the GIL released; True when the faces were "
          "written (the first build, another point count, closed or not), False when they are "
          "the last build's and only the vertices changed. `frames`: the curve's own (n - 1, 3, "
          "3) edge frames (columns T, N, B: Scene.frame's curve_frames, Blender.evaluate's), "
          "swept along as a scene's tube sweeps its skeleton's; None: RPAF of the points, as "
          "skelmorph.tube.")
      .def_property_readonly("vertices", guarded([](const PyTubeBuilder& b) {
                               return b.view<double>(b.mesh().positions, 3);
                             }),
                             "(V, 3) float64 positions")
      .def_property_readonly(
          "vertices32",
          guarded([](const PyTubeBuilder& b) { return b.view<float>(b.buffers().positions32, 3); }),
          "(V, 3) float32: vertices rounded to float (what Blender's foreach_set('co') takes)")
      .def_property_readonly("normals", guarded([](const PyTubeBuilder& b) {
                               return b.view<float>(b.attributes("normals").normals, 3);
                             }),
                             "(V, 3) float32 unit outward normals")
      .def_property_readonly("faces", guarded([](const PyTubeBuilder& b) {
                               return b.view<int>(b.mesh().triangles, 3);
                             }),
                             "(F, 3) int32 triangles, counter-clockwise seen from outside")
      .def_property_readonly("uv", guarded([](const PyTubeBuilder& b) {
                               return b.view<float>(b.attributes("uv").uv, 2);
                             }),
                             "(V, 2) float32 texture coordinates")
      .def_property_readonly("topology_changed",
                             guarded([](const PyTubeBuilder& b) { return b.facesChanged(); }),
                             "the last build wrote the faces (what build returned)")
      .def_property_readonly(
          "uv_changed", guarded([](const PyTubeBuilder& b) { return b.uvChanged(); }),
          "the last build's uv differ from the build before's in a bit, or the faces changed "
          "(world-unit v is arc length: a curve that stretches moves it)");
}

}  // namespace skelmorph::python
