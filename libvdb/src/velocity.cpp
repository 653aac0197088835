#include "skelmorph/vdb/velocity.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <tbb/parallel_for.h>

#include "skelmorph/vdb/error.h"

namespace skelmorph::vdb {
namespace {

using morph::Vec3;

struct Segment {
  Vec3 a, e;    // start, edge
  Vec3 va, vb;  // velocities at the ends
};

// Squared distance from p to the segment and the parameter of the nearest point.
double nearest(const Segment& s, const Vec3& p, double& t) {
  const double ee = s.e.squaredNorm();
  t = ee > 0 ? std::clamp((p - s.a).dot(s.e) / ee, 0.0, 1.0) : 0.0;
  return (s.a + t * s.e - p).squaredNorm();
}

}  // namespace

std::string velocityNameError(const std::string& name, const std::string& what) {
  static constexpr char kAllowed[] =
      "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_";
  if (!name.empty() && name.find_first_not_of(kAllowed) == std::string::npos &&
      name != kSurfaceGridName && name != kDensityGridName)
    return "";
  std::string shown;
  for (const char c : name) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u != 0x7f) {
      shown += c;
      continue;
    }
    static constexpr char kHex[] = "0123456789abcdef";
    shown += std::string("\\x") + kHex[u >> 4] + kHex[u & 15];
  }
  return what + " is '" + shown +
         "'; expected a grid name of letters, digits and '_' other than '" + kSurfaceGridName +
         "' and '" + kDensityGridName + "' (Blender reads 'velocity', Houdini 'vel')";
}

void requireVelocityName(const std::string& name, const std::string& what) {
  const std::string error = velocityNameError(name, what);
  if (!error.empty()) throw InvalidOptions(error);
}

std::vector<Vec3> centralDifference(const std::vector<Vec3>& before, const std::vector<Vec3>& after,
                                    double fps) {
  if (before.size() != after.size())
    throw InvalidOptions("centralDifference: " + std::to_string(before.size()) +
                         " points before and " + std::to_string(after.size()) + " after");
  std::vector<Vec3> v(before.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    v[i] = (after[i] - before[i]) * fps;
  return v;
}

openvdb::Vec3SGrid::Ptr velocityGrid(const openvdb::FloatGrid& density,
                                     const std::vector<MovingCurve>& curves,
                                     const VelocityOptions& o) {
  requireVelocityName(o.name, "the velocity grid's name");
  std::vector<Segment> segments;
  for (const MovingCurve& c : curves) {
    if (c.velocity.size() != c.points.size())
      throw InvalidOptions("velocityGrid: a curve of " + std::to_string(c.points.size()) +
                           " points has " + std::to_string(c.velocity.size()) + " velocities");
    for (std::size_t i = 0; i + 1 < c.points.size(); ++i)
      segments.push_back(
          {c.points[i], c.points[i + 1] - c.points[i], c.velocity[i], c.velocity[i + 1]});
    if (c.points.size() == 1)
      segments.push_back({c.points[0], Vec3::Zero(), c.velocity[0], c.velocity[0]});
  }
  const Eigen::Matrix3d A = morph::upAxisRotation(o.up);
  openvdb::Vec3SGrid::Ptr grid = openvdb::Vec3SGrid::create(openvdb::Vec3s(0, 0, 0));
  grid->setTransform(density.transform().copy());
  // The band's voxels only: the inside's tiles (uniform density, where a velocity moves
  // nothing in a render) stay inactive. Voxelised, they took memory as the volume: 24 GB for
  // an arc of radius 2 at lambda 30, radius 0.15, voxel 0.05, where the band needs 60 MB.
  // No curves: no band at all, the background's zero everywhere.
  if (!segments.empty()) grid->tree().topologyUnion(density.tree());
  for (auto it = grid->tree().beginValueOn(); it; ++it)
    if (!it.isVoxelValue()) it.setActiveState(false);
  std::vector<openvdb::Vec3STree::LeafNodeType*> leaves;
  grid->tree().getNodes(leaves);
  const openvdb::math::Transform& xf = density.transform();
  tbb::parallel_for(std::size_t(0), leaves.size(), [&](std::size_t k) {
    if (o.interrupter && o.interrupter->stopRequested()) return;  // thrown below
    auto* leaf = leaves[k];
    // The segments that can hold the nearest point of some voxel of this leaf: those whose
    // distance to the leaf's centre, less the leaf's half diagonal, is within the smallest
    // distance plus half diagonal.
    const openvdb::CoordBBox box = leaf->getNodeBoundingBox();
    const openvdb::Vec3d lo = xf.indexToWorld(box.min()), hi = xf.indexToWorld(box.max());
    const Vec3 c = 0.5 * Vec3(lo.x() + hi.x(), lo.y() + hi.y(), lo.z() + hi.z());
    const double r = 0.5 * (Vec3(hi.x(), hi.y(), hi.z()) - Vec3(lo.x(), lo.y(), lo.z())).norm();
    std::vector<double> d(segments.size());
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t s = 0; s < segments.size(); ++s) {
      double t = 0;
      d[s] = std::sqrt(nearest(segments[s], c, t));
      best = std::min(best, d[s] + r);
    }
    std::vector<int> candidates;
    for (std::size_t s = 0; s < segments.size(); ++s)
      if (d[s] - r <= best) candidates.push_back(int(s));
    for (auto it = leaf->beginValueOn(); it; ++it) {
      const openvdb::Vec3d w = xf.indexToWorld(it.getCoord());
      const Vec3 p(w.x(), w.y(), w.z());
      double dmin = std::numeric_limits<double>::infinity(), tmin = 0;
      int smin = -1;
      for (int s : candidates) {
        double t = 0;
        const double dd = nearest(segments[s], p, t);
        if (dd < dmin) dmin = dd, tmin = t, smin = s;
      }
      Vec3 v = Vec3::Zero();
      if (smin >= 0) v = A * ((1 - tmin) * segments[smin].va + tmin * segments[smin].vb);
      it.setValue(openvdb::Vec3s(float(v.x()), float(v.y()), float(v.z())));
    }
  });
  io::checkInterrupt(o.interrupter);
  grid->setName(o.name);
  grid->setGridClass(openvdb::GRID_UNKNOWN);
  grid->setVectorType(openvdb::VEC_INVARIANT);  // world-space values
  grid->insertMeta("creator", openvdb::StringMetadata("skelmorph"));
  grid->insertMeta("frame", openvdb::Int32Metadata(o.frame));
  grid->insertMeta("units", openvdb::StringMetadata("world units per second"));
  return grid;
}

openvdb::GridBase::Ptr withUpAxis(const openvdb::GridBase::Ptr& grid, morph::UpAxis up) {
  if (up == morph::UpAxis::Z) return grid;
  openvdb::math::Transform::Ptr xf = grid->transform().copy();
  // OpenVDB maps row vectors (world = index * M): post-multiplying by A^T applies A after
  // the grid's own map.
  const Eigen::Matrix3d A = morph::upAxisRotation(up);
  openvdb::Mat4d M = openvdb::Mat4d::identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      M(r, c) = A(c, r);
  xf->postMult(M);
  // Written only: the shared tree is not changed through the copy.
  return std::const_pointer_cast<openvdb::GridBase>(grid->copyGridReplacingTransform(xf));
}

}  // namespace skelmorph::vdb