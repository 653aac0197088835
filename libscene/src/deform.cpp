#include "skelmorph/scene/deform.h"

#include <array>
#include <sstream>

#include "skelmorph/scene/evaluate.h"

namespace skelmorph::scene {

namespace {

using morph::Vec3;

[[noreturn]] void refuse(const Scene& s, const Deform& d, const std::string& what) {
  throw SceneError(s.path, d.line, d.column, "deform '" + d.name + "': " + what);
}

std::shared_ptr<const DeformBinding> bindOne(const Scene& s, const Deform& d,
                                             const Timelines& timelines,
                                             const io::Interrupter* interrupter) {
  try {
    return std::make_shared<DeformBinding>(DeformBinding{skin::UserMeshBinding(
        *d.mesh, restCurve(s, d, timelines), d.options, nullptr, interrupter)});
  } catch (const io::Interrupted&) {
    throw;
  } catch (const morph::Error& e) {
    refuse(s, d, std::string("binding mesh ") + d.meshPath + ": " + e.what());
  }
}

}  // namespace

morph::Curve restCurve(const Scene& s, const Deform& d, const Timelines& timelines) {
  if (!d.restPoints.empty()) return morph::Curve{d.restPoints, {}};
  const double frame = s.skeletons[d.skeleton].keys[std::size_t(d.restKey)].frame;
  return std::move(evaluate(s, timelines, frame)[std::size_t(d.skeleton)]);
}

DeformBindings bindDeforms(const Scene& s, const Timelines& timelines,
                           const io::Interrupter* interrupter) {
  DeformBindings out;
  for (const Deform& d : s.deforms)
    out.push_back(bindOne(s, d, timelines, interrupter));
  return out;
}

DeformBindings rebindDeforms(const Scene& s, const Timelines& timelines,
                             const DeformBindings& bound, const std::vector<bool>& moved,
                             const io::Interrupter* interrupter) {
  DeformBindings out;
  for (std::size_t i = 0; i < s.deforms.size(); ++i) {
    const Deform& d = s.deforms[i];
    const bool again = d.restPoints.empty() && moved.at(std::size_t(d.skeleton));
    out.push_back(again ? bindOne(s, d, timelines, interrupter) : bound.at(i));
  }
  return out;
}

DeformedMesh deformMesh(const Scene& s, const Deform& d, const DeformBinding& b,
                        const morph::Curve& curve, const io::Interrupter* interrupter) {
  DeformedMesh out{d.mesh, {}, {}};
  try {
    skin::AxialDeformOptions o;
    o.interrupter = interrupter;
    b.binding.deform(curve, out.positions, out.normals, o);  // the rest itself: the input
  } catch (const io::Interrupted&) {
    throw;
  } catch (const morph::Error& e) {
    refuse(s, d, e.what());
  }
  return out;
}

std::vector<std::string> describeBinding(const Scene& s, const Deform& d, const DeformBinding& b) {
  const skin::AxialSummary& m = b.binding.vertices().summary();
  std::ostringstream o;
  o << "deform " << d.name << " on " << s.skeletons[d.skeleton].name << ": " << d.meshPath
    << (d.object ? " object '" + *d.object + "'" : "") << ", " << m.vertices << " vertices, "
    << d.mesh->faceCount() << " faces, rest ";
  if (d.restPoints.empty())
    o << "key " << d.restKey << " (frame " << s.skeletons[d.skeleton].keys[d.restKey].frame << ")";
  else
    o << d.restFile;
  o << ", zone " << d.options.zone << ", falloff " << d.options.falloff << "; farthest moving "
    << m.maxDistance << ", " << m.still << " still, " << m.partial << " partly moved";
  std::vector<std::string> lines{o.str()};
  auto list = [&](const char* what, std::size_t count, const std::vector<skin::AxialPlace>& first,
                  const char* other) {
    std::ostringstream l;
    l << "  " << count << " " << what;
    for (std::size_t i = 0; i < first.size(); ++i)
      l << (i ? "; " : ": ") << "vertex " << first[i].vertex << " at arc " << first[i].arc
        << " (distance " << first[i].distance << ", " << other << " " << first[i].other << ")";
    if (count > first.size()) l << "; ...";
    lines.push_back(l.str());
  };
  list("ambiguous (bound to the smaller arc)", m.ambiguous, m.ambiguousFirst, "as near at arc");
  list("folded on the rest (fold ratio >= 1)", m.folded, m.foldedFirst, "fold ratio");
  std::ostringstream ends;
  ends << "  " << m.beforeStart << " before the start, " << m.afterEnd
       << " after the end (following the end frames), " << m.offPlane << " off every plane";
  lines.push_back(ends.str());
  return lines;
}

skin::Mesh triangulated(const DeformedMesh& m) {
  const skin::UserMesh& u = *m.mesh;
  skin::Mesh t;
  t.positions = m.positions;
  std::vector<Vec3> normals(m.positions.size(), Vec3::Zero());
  for (std::size_t f = 0; f < u.faceCount(); ++f) {
    const std::size_t a = u.faceOffsets[f], n = u.faceOffsets[f + 1] - a;
    for (std::size_t k = 1; k + 1 < n; ++k) {
      const std::array<int, 3> tri{u.faceVertices[a], u.faceVertices[a + k],
                                   u.faceVertices[a + k + 1]};
      const Vec3 area =
          (t.positions[std::size_t(tri[1])] - t.positions[std::size_t(tri[0])])
              .cross(t.positions[std::size_t(tri[2])] - t.positions[std::size_t(tri[0])]);
      for (int v : tri)
        normals[std::size_t(v)] += area;
      t.triangles.push_back(tri);
    }
  }
  t.normals.reserve(normals.size());
  for (const Vec3& n : normals) {
    const double len = n.norm();
    t.normals.push_back(len > 0 ? (n / len).cast<float>() : Eigen::Vector3f(0, 0, 1));
  }
  return t;
}

}  // namespace skelmorph::scene
