#include "vdb/convolution.h"

#include "vdb/segment_index.h"

#include <atomic>
#include <cmath>
#include <mutex>
#include <unordered_map>
#include <unordered_set>

#include <openvdb/tools/GridOperators.h>
#include <openvdb/tools/LevelSetUtil.h>
#include <openvdb/tools/SignedFloodFill.h>
#include <openvdb/tools/VolumeToMesh.h>
#include <tbb/parallel_for.h>

#include "morph/error.h"
#include "morph/quadrature.h"
#include "skin/error.h"

namespace vdb {
namespace {

using openvdb::Coord;
using detail::key;
using detail::kLeafDim;

// (1 - x)^(7/2) for x = d^2 / R^2 in [0, 1).
double pow35(double oneMinusX) {
  return oneMinusX * oneMinusX * oneMinusX * std::sqrt(oneMinusX);
}

}  // namespace

ConvolutionField::ConvolutionField(const std::vector<ConvolutionCurve>& curves, double lambda)
    : lambda_(lambda) {
  if (!(lambda > 1.0) || !std::isfinite(lambda))
    throw InvalidOptions("kernel support lambda must be > 1, got " + std::to_string(lambda));
  if (curves.empty()) throw InvalidOptions("a convolution surface needs at least one curve");
  iso_ = 32.0 / 35.0 * lambda * pow35(1.0 - 1.0 / (lambda * lambda));
  std::vector<std::vector<double>> radii(curves.size());
  for (std::size_t c = 0; c < curves.size(); ++c) {
    const std::string name = "convolution curve " + std::to_string(c);
    const ConvolutionCurve& cv = curves[c];
    morph::validatePolyline(cv.points, name.c_str());
    cv.radius.validate((name + " radius").c_str());
    if (cv.radius.empty()) throw InvalidOptions(name + ": radius field is empty");
    for (double r : cv.radius.value)
      if (!(r > 0)) throw InvalidOptions(name + ": radius " + std::to_string(r) + " must be > 0");
    if (!(cv.weight > 0) || !std::isfinite(cv.weight))
      throw InvalidOptions(name + ": weight must be > 0");
    const double L = morph::polylineLength(cv.points);
    double s = 0;
    for (std::size_t i = 0; i < cv.points.size(); ++i) {
      if (i > 0) s += (cv.points[i] - cv.points[i - 1]).norm();
      radii[c].push_back(cv.radius(s / L));
    }
    for (std::size_t i = 0; i + 1 < cv.points.size(); ++i)
      segments_.push_back({cv.points[i], cv.points[i + 1] - cv.points[i], radii[c][i],
                           radii[c][i + 1] - radii[c][i], cv.weight});
  }
  // Free ends: an end that lies on another curve is a branch point and gets no cap.
  for (std::size_t c = 0; c < curves.size(); ++c) {
    const std::vector<Vec3>& pts = curves[c].points;
    for (int end = 0; end < 2; ++end) {
      const std::size_t i = end == 0 ? 0 : pts.size() - 1;
      const Vec3 p = pts[i];
      const double tol = 1e-6 * radii[c][i];
      bool attached = false;
      for (std::size_t o = 0; o < curves.size() && !attached; ++o) {
        if (o == c) continue;
        const std::vector<Vec3>& q = curves[o].points;
        for (std::size_t k = 0; k + 1 < q.size() && !attached; ++k) {
          const Vec3 e = q[k + 1] - q[k];
          const double t = std::clamp((p - q[k]).dot(e) / e.squaredNorm(), 0.0, 1.0);
          attached = (p - q[k] - t * e).norm() <= tol;
        }
      }
      if (!attached) caps_.push_back({p, radii[c][i], curves[c].weight});
    }
  }
}

double ConvolutionField::segmentField(const Segment& s, const Vec3& p) const {
  const Vec3 d = p - s.a;
  const double l2 = s.e.squaredNorm(), len = std::sqrt(l2), lam2 = lambda_ * lambda_;
  // Support: |d - t e|^2 < lambda^2 (ra + t dr)^2, i.e. A t^2 + B t + C < 0.
  const double A = l2 - lam2 * s.dr * s.dr;
  const double B = -2.0 * (s.e.dot(d) + lam2 * s.ra * s.dr);
  const double C = d.squaredNorm() - lam2 * s.ra * s.ra;
  auto integrand = [&](double t) {
    const double r = s.ra + t * s.dr;
    const double x = (d - t * s.e).squaredNorm() / (lam2 * r * r);
    if (x >= 1.0) return 0.0;
    const double k = 1.0 - x;
    return k * k * k / r;
  };
  double total = 0;
  auto add = [&](double t0, double t1) {
    t0 = std::max(t0, 0.0);
    t1 = std::min(t1, 1.0);
    if (!(t1 > t0)) return;
    // A radius that changes fast over the interval makes the integrand less polynomial:
    // split it so that r varies by under 25 percent on each piece.
    const double rmin = std::min(s.ra + t0 * s.dr, s.ra + t1 * s.dr);
    const int pieces = std::clamp(int(std::ceil(4.0 * std::abs(s.dr) * (t1 - t0) / rmin)), 1, 16);
    for (int k = 0; k < pieces; ++k)
      total += morph::gaussLegendre8(integrand, t0 + (t1 - t0) * k / pieces,
                                     t0 + (t1 - t0) * (k + 1) / pieces);
  };
  if (std::abs(A) > 1e-12 * l2) {
    const double disc = B * B - 4 * A * C;
    if (disc <= 0) {
      if (A < 0) add(0.0, 1.0);  // inside the support everywhere
    } else {
      const double q = -0.5 * (B + std::copysign(std::sqrt(disc), B));
      double r1 = q / A, r2 = C / q;
      if (r1 > r2) std::swap(r1, r2);
      if (A > 0) {
        add(r1, r2);
      } else {
        add(0.0, r1);
        add(r2, 1.0);
      }
    }
  } else if (B != 0) {
    const double root = -C / B;
    if (B > 0)
      add(0.0, root);
    else
      add(root, 1.0);
  } else if (C < 0) {
    add(0.0, 1.0);
  }
  return s.weight * len * total;
}

double ConvolutionField::segmentFieldReference(const Segment& s, const Vec3& p, int pieces) const {
  const Vec3 d = p - s.a;
  const double lam2 = lambda_ * lambda_;
  double total = 0;
  for (int k = 0; k < pieces; ++k)
    total += morph::gaussLegendre8(
        [&](double t) {
          const double r = s.ra + t * s.dr;
          const double x = (d - t * s.e).squaredNorm() / (lam2 * r * r);
          return x >= 1.0 ? 0.0 : (1 - x) * (1 - x) * (1 - x) / r;
        },
        double(k) / pieces, double(k + 1) / pieces);
  return s.weight * s.e.norm() * total;
}

double ConvolutionField::capField(const Cap& c, const Vec3& p) const {
  const double x = (p - c.c).squaredNorm() / (lambda_ * lambda_ * c.r * c.r);
  return x >= 1.0 ? 0.0 : c.weight * 16.0 / 35.0 * lambda_ * pow35(1.0 - x);
}

double ConvolutionField::operator()(const Vec3& p) const {
  double f = 0;
  for (const Segment& s : segments_)
    f += segmentField(s, p);
  for (const Cap& c : caps_)
    f += capField(c, p);
  return f;
}

// The sparse sampler: leaves found by a breadth-first walk, segments found through a grid of
// cells of 4^3 leaves.

namespace {

void checkVoxelSize(const ConvolutionOptions& o) {
  if (!(o.voxelSize > 0) || !std::isfinite(o.voxelSize))
    throw InvalidOptions("voxel size must be > 0 (world units), got " +
                         std::to_string(o.voxelSize));
}

// Estimate before allocating: a shell of leaves around a tube of the curves' area.
double shellEstimate(const ConvolutionField& field, double h) {
  double area = 0;
  for (const auto& s : field.segments())
    area += 2 * M_PI * (s.ra + 0.5 * s.dr) * s.e.norm();
  for (const auto& c : field.caps())
    area += 2 * M_PI * c.r * c.r;
  const double leafWorld = kLeafDim * h;
  return 3.0 * area / (leafWorld * leafWorld) * 512.0 * 1.5;
}

}  // namespace

double estimateActiveVoxels(const std::vector<ConvolutionCurve>& curves,
                            const ConvolutionOptions& o) {
  checkVoxelSize(o);
  return shellEstimate(ConvolutionField(curves, o.lambda), o.voxelSize);
}

ConvolutionGrids convolve(const std::vector<ConvolutionCurve>& curves,
                          const ConvolutionOptions& o) {
  openvdb::initialize();
  checkVoxelSize(o);
  if (!(o.halfWidth >= 2)) throw InvalidOptions("narrow-band half width must be >= 2 voxels");
  const ConvolutionField field(curves, o.lambda);
  const double h = o.voxelSize;
  const double estimate = shellEstimate(field, h);
  if (estimate > o.maxActiveVoxels)
    throw InvalidOptions("voxel size " + std::to_string(h) + " would need about " +
                         std::to_string(static_cast<long long>(estimate)) + " active voxels (" +
                         std::to_string(estimate * kBytesPerEstimatedVoxel / double(1 << 30)) +
                         " GiB); the limit is " +
                         std::to_string(static_cast<long long>(o.maxActiveVoxels)));
  SegmentIndex builder(field, h);
  const float bw = static_cast<float>(o.halfWidth * h);
  const double keepBand = (o.halfWidth + 1.0) * h;

  // Seeds on the ideal tube around every segment and cap.
  auto leafOf = [&](const Vec3& p) {
    return Coord(int(std::floor(p.x() / h + 0.5)), int(std::floor(p.y() / h + 0.5)),
                 int(std::floor(p.z() / h + 0.5))) &
           ~(kLeafDim - 1);
  };
  std::unordered_set<std::uint64_t> visited;
  std::vector<Coord> wave;
  auto visit = [&](const Coord& c) {
    if (visited.insert(key(c)).second) wave.push_back(c);
  };
  for (const auto& s : field.segments()) {
    const Vec3 t = s.e.normalized();
    Vec3 u = t.unitOrthogonal(), v = t.cross(u);
    const int steps = std::max(1, int(std::ceil(s.e.norm() / (2 * h))));
    for (int k = 0; k <= steps; ++k) {
      const double f = double(k) / steps, r = s.ra + f * s.dr;
      const Vec3 c = s.a + f * s.e;
      for (const Vec3& dir : {u, Vec3(-u), v, Vec3(-v)})
        visit(leafOf(c + r * dir));
    }
  }
  for (const auto& c : field.caps())
    for (int axis = 0; axis < 3; ++axis)
      for (double sign : {-1.0, 1.0})
        visit(leafOf(c.c + sign * 0.7 * c.r * Vec3::Unit(axis)));

  openvdb::FloatGrid::Ptr phi = openvdb::FloatGrid::create(bw);
  phi->setTransform(openvdb::math::Transform::createLinearTransform(h));
  phi->setGridClass(openvdb::GRID_LEVEL_SET);
  auto acc = phi->getAccessor();
  std::size_t evaluated = 0;
  struct LeafResult {
    std::array<float, 512> phi;
    bool keep = false;
  };
  while (!wave.empty()) {
    std::vector<LeafResult> results(wave.size());
    tbb::parallel_for(std::size_t(0), wave.size(), [&](std::size_t w) {
      thread_local std::vector<int> ids;
      double rLocal = 0;
      builder.candidates(wave[w], ids, rLocal);
      LeafResult& out = results[w];
      if (ids.empty()) {
        out.phi.fill(bw);
        return;
      }
      const Coord& o0 = wave[w];
      int n = 0;
      for (int x = 0; x < kLeafDim; ++x)
        for (int y = 0; y < kLeafDim; ++y)
          for (int z = 0; z < kLeafDim; ++z, ++n) {
            const Vec3 p = Vec3(o0.x() + x, o0.y() + y, o0.z() + z) * h;
            const double F = builder.value(ids, p);
            const double d = F > 0 ? builder.lineDistance(F, rLocal) : builder.tubeDistance(ids, p);
            if (std::abs(d) < keepBand) out.keep = true;
            out.phi[n] = static_cast<float>(d);
          }
    });
    evaluated += wave.size();
    std::vector<Coord> next;
    for (std::size_t w = 0; w < wave.size(); ++w) {
      if (!results[w].keep) continue;
      openvdb::FloatTree::LeafNodeType* leaf = acc.touchLeaf(wave[w]);
      for (int n = 0; n < 512; ++n)
        leaf->setValueOn(n, results[w].phi[n]);
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            const Coord c = wave[w].offsetBy(dx * kLeafDim, dy * kLeafDim, dz * kLeafDim);
            if (visited.insert(key(c)).second) next.push_back(c);
          }
    }
    wave.swap(next);
    io::reportProgress(o.interrupter, std::min(0.9, evaluated / std::max(1.0, estimate / 512.0)));
    io::checkInterrupt(o.interrupter);
  }
  // phi is a monotone function of F, zero exactly on the surface, and a distance around
  // straight tubes; elsewhere its slope drifts from 1 (curvature, joints, ends). Dividing by
  // the length of its gradient (central differences) makes it a distance to first order
  // without moving the zero set; then the band is trimmed to halfWidth voxels.
  const openvdb::VectorGrid::Ptr grad = openvdb::tools::gradient(*phi);
  openvdb::FloatGrid::Ptr sdf = phi;
  {
    auto gacc = grad->getConstAccessor();
    std::vector<openvdb::FloatTree::LeafNodeType*> leaves;
    sdf->tree().getNodes(leaves);
    tbb::parallel_for(std::size_t(0), leaves.size(), [&](std::size_t k) {
      auto ga = gacc;  // one accessor per task
      auto* leaf = leaves[k];
      for (openvdb::Index n = 0; n < openvdb::FloatTree::LeafNodeType::SIZE; ++n) {
        if (!leaf->isValueOn(n)) continue;
        const double g = ga.getValue(leaf->offsetToGlobalCoord(n)).length();
        const float d = float(leaf->getValue(n) / std::clamp(g, 0.5, 2.0));
        if (std::abs(d) < bw)
          leaf->setValueOnly(n, d);
        else
          leaf->setValueOff(n, d < 0 ? -bw : bw);
      }
    });
  }
  sdf->setGridClass(openvdb::GRID_LEVEL_SET);
  sdf->tree().root().setBackground(bw, true);
  openvdb::tools::signedFloodFill(sdf->tree());
  sdf->tree().prune();

  ConvolutionGrids grids;
  grids.leavesEvaluated = evaluated;
  grids.surface = sdf;
  grids.surface->setName("surface");
  grids.surface->setGridClass(openvdb::GRID_LEVEL_SET);
  grids.density = grids.surface->deepCopy();
  openvdb::tools::sdfToFogVolume(*grids.density);
  grids.density->setName("density");
  for (const auto& g : {grids.surface, grids.density}) {
    g->insertMeta("creator", openvdb::StringMetadata("skelmorph"));
    g->insertMeta("frame", openvdb::Int32Metadata(o.frame));
  }
  io::reportProgress(o.interrupter, 1.0);
  return grids;
}

Mesh meshLevelSet(const openvdb::FloatGrid& surface, double adaptivity, double isovalue) {
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> tris;
  std::vector<openvdb::Vec4I> quads;
  openvdb::tools::volumeToMesh(surface, points, tris, quads, isovalue, adaptivity);
  Mesh m;
  m.positions.reserve(points.size());
  for (const auto& p : points)
    m.positions.push_back(Vec3(p.x(), p.y(), p.z()));
  for (const auto& t : tris)
    m.triangles.push_back({int(t[0]), int(t[1]), int(t[2])});
  for (const auto& q : quads) {
    m.triangles.push_back({int(q[0]), int(q[1]), int(q[2])});
    m.triangles.push_back({int(q[0]), int(q[2]), int(q[3])});
  }
  // volumeToMesh's winding depends on whether inside is below or above the isovalue: fix
  // it by the sign of the enclosed volume.
  if (signedVolume(m) < 0)
    for (auto& t : m.triangles)
      std::swap(t[1], t[2]);
  std::vector<Vec3> n(m.positions.size(), Vec3::Zero());
  for (const auto& t : m.triangles) {
    const Vec3 fn =
        (m.positions[t[1]] - m.positions[t[0]]).cross(m.positions[t[2]] - m.positions[t[0]]);
    for (int k = 0; k < 3; ++k)
      n[t[k]] += fn;  // area weighted
  }
  m.normals.resize(n.size());
  for (std::size_t v = 0; v < n.size(); ++v)
    m.normals[v] = (n[v].norm() > 0 ? Vec3(n[v].normalized()) : Vec3::UnitZ()).cast<float>();
  m.uv.assign(m.positions.size(), Eigen::Vector2f::Zero());
  m.seamU.assign(m.positions.size(), 0.0f);
  m.seamCorners.assign(m.triangles.size(), 0);
  return m;
}

}  // namespace vdb
