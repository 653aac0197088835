#include "skelmorph/vdb/convolution.h"

#include <sys/mman.h>

#include "segment_index.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <iterator>
#include <memory>
#include <mutex>
#include <new>
#include <type_traits>

#include <openvdb/tools/LevelSetUtil.h>
#include <openvdb/tools/SignedFloodFill.h>
#include <openvdb/tools/VolumeToMesh.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include "skelmorph/io/text.h"
#include "skelmorph/morph/error.h"
#include "skelmorph/morph/quadrature.h"
#include "skelmorph/skin/error.h"
#include "skelmorph/vdb/velocity.h"

namespace skelmorph::vdb {

using io::number;
namespace {

using detail::key;
using detail::kLeafDim;
using openvdb::Coord;

// (1 - x)^(7/2) for x = d^2 / R^2 in [0, 1).
double pow35(double oneMinusX) {
  return oneMinusX * oneMinusX * oneMinusX * std::sqrt(oneMinusX);
}

// G(v) = int_0^v (c - y^2)^3 dy = c^3 v - c^2 v^3 + (3/5) c v^5 - v^7 / 7: the kernel
// integrated along a straight line at normalised distance c = 1 - rho^2 / (lambda r)^2 from it,
// v the arc length over lambda r. G(sqrt c) = (16/35) c^(7/2), half of F_line / lambda.
double chordIntegral(double c, double v) {
  const double v2 = v * v;
  return v * (c * c * c - v2 * (c * c - v2 * (0.6 * c - v2 / 7.0)));
}

// A constant-radius segment made ready for the closed form of segmentField at many points.
struct LineTerm {
  double ax, ay, az, ex, ey, ez;           // start, edge
  double l2, invL2, invR2, scale, weight;  // |e|^2, 1 / |e|^2, 1 / R^2, |e| / R, w lambda
};

constexpr int kBlockVoxels = 64;

// F += the closed form of every term at the 64 points (px, py, pz), written without branches
// so that it runs on vectors of points (two doubles with SSE2, four with AVX2: the same bits).
__attribute__((target_clones("avx2", "default"))) void addLineTerms(
    const std::vector<LineTerm>& terms, const double* __restrict px, const double* __restrict py,
    const double* __restrict pz, double* __restrict F) {
  for (const LineTerm& s : terms)
    for (int v = 0; v < kBlockVoxels; ++v) {
      const double dx = px[v] - s.ax, dy = py[v] - s.ay, dz = pz[v] - s.az;
      const double tc = (dx * s.ex + dy * s.ey + dz * s.ez) * s.invL2;
      const double c = 1.0 - (dx * dx + dy * dy + dz * dz - tc * tc * s.l2) * s.invR2;
      const double w = std::sqrt(c > 0.0 ? c : 0.0);
      const double lo = -tc * s.scale, hi = (1.0 - tc) * s.scale;
      const double v0 = lo > -w ? lo : -w, v1 = hi < w ? hi : w;
      const double g = chordIntegral(c, v1) - chordIntegral(c, v0);
      F[v] += s.weight * (v1 > v0 ? g : 0.0);
    }
}

}  // namespace

ConvolutionField::ConvolutionField(const std::vector<ConvolutionCurve>& curves, double lambda)
    : lambda_(lambda) {
  if (!(lambda > 1.0) || !(lambda <= kMaxLambda))
    throw InvalidOptions("kernel support lambda must be > 1 and at most " + number(kMaxLambda) +
                         ", got " + number(lambda));
  if (curves.empty()) throw InvalidOptions("a convolution surface needs at least one curve");
  iso_ = 32.0 / 35.0 * lambda * pow35(1.0 - 1.0 / (lambda * lambda));
  std::vector<std::vector<double>> radii(curves.size());
  std::vector<std::size_t> firstSegment(curves.size());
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
    firstSegment[c] = segments_.size();
    for (std::size_t i = 0; i + 1 < cv.points.size(); ++i)
      segments_.push_back({cv.points[i], cv.points[i + 1] - cv.points[i], radii[c][i],
                           radii[c][i + 1] - radii[c][i], cv.weight});
  }
  // Free ends: an end that lies on another curve (a branch point), or on its own curve away
  // from its own edge (a closed loop), is attached and gets no end term.
  for (std::size_t c = 0; c < curves.size(); ++c) {
    const std::vector<Vec3>& pts = curves[c].points;
    const std::size_t n = pts.size();
    for (int end = 0; end < 2; ++end) {
      const std::size_t i = end == 0 ? 0 : n - 1;
      const std::size_t ownEdge = firstSegment[c] + (end == 0 ? 0 : n - 2);
      const Vec3 p = pts[i];
      const double tol = 1e-6 * radii[c][i];
      bool attached = false;
      for (std::size_t k = 0; k < segments_.size() && !attached; ++k) {
        if (k == ownEdge) continue;
        const Segment& s = segments_[k];
        const double t = std::clamp((p - s.a).dot(s.e) / s.e.squaredNorm(), 0.0, 1.0);
        attached = (p - s.a - t * s.e).norm() <= tol;
      }
      if (attached) continue;
      const Vec3 outward = (end == 0 ? pts[0] - pts[1] : pts[n - 1] - pts[n - 2]).normalized();
      caps_.push_back({p, outward, radii[c][i], curves[c].weight});
    }
  }
}

namespace {
bool constantRadius(const ConvolutionField::Segment& s) {
  return std::abs(s.dr) <= 1e-9 * s.ra;
}
}  // namespace

double ConvolutionField::segmentField(const Segment& s, const Vec3& p) const {
  const Vec3 d = p - s.a;
  const double l2 = s.e.squaredNorm(), len = std::sqrt(l2), lam2 = lambda_ * lambda_;
  if (constantRadius(s)) {
    // Constant radius: with tc the parameter of the foot of p, rho its distance to the line
    // and c = 1 - rho^2 / R^2, the integrand is (c - v^2)^3 in v = (t - tc) |e| / R, so the
    // integral over the support |v| < sqrt(c) clipped to the segment is lambda (G(v1) - G(v0)).
    const double R = lambda_ * (s.ra + 0.5 * s.dr);
    const double tc = d.dot(s.e) / l2;
    const double c = 1.0 - std::max(d.squaredNorm() - tc * tc * l2, 0.0) / (R * R);
    if (c <= 0) return 0.0;
    const double w = std::sqrt(c), scale = len / R;
    const double v0 = std::max(-w, -tc * scale), v1 = std::min(w, (1.0 - tc) * scale);
    if (!(v1 > v0)) return 0.0;
    return s.weight * lambda_ * (chordIntegral(c, v1) - chordIntegral(c, v0));
  }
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

// The end term. With a the signed distance of p past the end plane (along the outward tangent
// t), rho its distance to the extended axis, R = lambda r and c = 1 - rho^2 / R^2:
//   behind the plane (a <= 0): C = lambda (G(sqrt c) - G(|a| / R)), the field of the half line
//     that would continue the edge beyond the end;
//   past it (a > 0): C = F_line(|p - P_end|) - lambda (G(sqrt c) - G(a / R)), the field of a
//     line through the end point at p's distance minus that of the half line behind the end.
// On a straight end the total is F_line(capsule distance), so the surface is the capsule of
// radius r; C is continuous and C^1 across the plane, >= 0, and vanishes beyond R of P_end.
double ConvolutionField::capField(const Cap& cap, const Vec3& p) const {
  const Vec3 d = p - cap.c;
  const double R2 = lambda_ * lambda_ * cap.r * cap.r, dist2 = d.squaredNorm();
  if (dist2 >= R2) return 0.0;
  const double a = d.dot(cap.t);
  const double c = 1.0 - (dist2 - a * a) / R2;
  const double tail =
      chordIntegral(c, std::sqrt(c)) - chordIntegral(c, std::abs(a) / std::sqrt(R2));
  const double C =
      a <= 0 ? lambda_ * tail : 32.0 / 35.0 * lambda_ * pow35(1.0 - dist2 / R2) - lambda_ * tail;
  return cap.weight * C;
}

double ConvolutionField::operator()(const Vec3& p) const {
  double f = 0;
  for (const Segment& s : segments_)
    f += segmentField(s, p);
  for (const Cap& c : caps_)
    f += capField(c, p);
  return f;
}

// The narrow-band sampler. Voxels are evaluated in blocks of 4^3, eight to a leaf; a block is
// evaluated when the ideal tubes and the field at its centre say the band may cross it, and
// then every block that a band voxel on a face of an evaluated block looks into (the closure),
// so the band is complete whatever the pre-tests missed.

namespace {

using LeafNode = openvdb::FloatTree::LeafNodeType;
constexpr int kBlockDim = 4;

void checkVoxelSize(const ConvolutionOptions& o) {
  if (!(o.voxelSize > 0) || !std::isfinite(o.voxelSize))
    throw InvalidOptions("voxel size must be > 0 (world units), got " + number(o.voxelSize));
  if (o.voxelSize < kMinVoxel)
    throw InvalidOptions("voxel size " + number(o.voxelSize) + " is below " + number(kMinVoxel) +
                         ", the smallest an OpenVDB transform holds (it refuses a scale whose "
                         "cube is under 3e-15): scale the scene up");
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

// What convolve() can do at this voxel size, checked before any allocation (check and run
// call the same): the grid must fit the index space and the estimated band the voxel limit.
// Index space: the segment index and the leaf tables key leaves by 21 bits an axis (2^23
// voxels either side of the origin) and meshes leave in single precision, whose step at
// 2^20 voxels from the origin is 1/8 voxel; so every voxel the supports reach must lie
// within 2^20 voxels of the origin on each axis.
double requireFits(const ConvolutionField& field, const ConvolutionOptions& o) {
  const double h = o.voxelSize;
  double far = 0;  // the largest |coordinate| any support reaches, world units
  auto reach = [&](const Vec3& p, double r) {
    far = std::max(far, p.cwiseAbs().maxCoeff() + field.lambda() * r + (o.halfWidth + 2) * h);
  };
  for (const auto& s : field.segments()) {
    reach(s.a, std::max(s.ra, s.ra + s.dr));
    reach(s.a + s.e, std::max(s.ra, s.ra + s.dr));
  }
  if (!(far <= kMaxWorld))
    throw InvalidOptions("the surface reaches " + number(far) +
                         " world units from the origin; at most " + number(kMaxWorld) +
                         " fit the grids' single-precision values and meshes");
  if (!(far / h < kMaxIndex))
    throw InvalidOptions("the surface reaches " + number(far) + " world units from the origin, " +
                         number(far / h) + " voxels of size " + number(h) + "; at most " +
                         number(kMaxIndex) +
                         " voxels are addressed (index range and single-precision meshes): use "
                         "a larger voxel or move the curves nearer the origin");
  const double estimate = shellEstimate(field, h);
  if (!(estimate <= o.maxActiveVoxels))
    throw InvalidOptions(
        "voxel size " + number(h) + " would need about " + number(estimate) + " active voxels (" +
        number(estimate * kBytesPerEstimatedVoxel / double(1 << 30)) + " GiB); the limit is " +
        number(o.maxActiveVoxels) + ": use a larger voxel");
  return estimate;
}

// A stop request seen by any task, polled per task from the worker threads (the interrupter
// is thread-safe and cheap); the loop's caller throws after the loop.
class StopFlag {
 public:
  explicit StopFlag(const io::Interrupter* interrupter) : interrupter_(interrupter) {}
  bool poll() {
    if (!interrupter_) return false;
    if (stop_.load(std::memory_order_relaxed)) return true;
    if (!interrupter_->stopRequested()) return false;
    stop_.store(true, std::memory_order_relaxed);
    return true;
  }
  void throwIfStopped() {
    if (stop_.load(std::memory_order_relaxed)) throw io::Interrupted(interrupter_->signal());
    io::checkInterrupt(interrupter_);
  }

 private:
  const io::Interrupter* interrupter_;
  std::atomic<bool> stop_{false};
};

// One leaf of the band while it is sampled: the raw distance phi (world units) of its
// evaluated blocks, block b = 4 bx + 2 by + bz holding voxels [4 bx, 4 bx + 4) x ...
struct LeafWork {
  Coord origin;
  std::uint8_t evaluated = 0;  // bit b: block b evaluated
  std::uint8_t checked = 0;    // bit b: block b's faces looked at by the closure
  std::array<float, 512> phi;
};

std::uint64_t leafKey(const Coord& origin) {
  return key(Coord(origin.x() >> 3, origin.y() >> 3, origin.z() >> 3));
}
int blockOf(int x, int y, int z) {
  return 4 * (x >> 2) + 2 * (y >> 2) + (z >> 2);
}
Coord blockCorner(int b) {
  return Coord(4 * (b >> 2), 4 * ((b >> 1) & 1), 4 * (b & 1));
}
int offsetOf(int x, int y, int z) {
  return (x << 6) | (y << 3) | z;
}

class Sampler {
 public:
  Sampler(const ConvolutionField& field, const SegmentIndex& index, const ConvolutionOptions& o)
      : field_(field), index_(index), h_(o.voxelSize), keepBand_(keepBandOf(o)) {}

  // The band the closure follows: a voxel beyond the narrow band's half width.
  static double keepBandOf(const ConvolutionOptions& o) {
    return (o.halfWidth + 1.0) * o.voxelSize;
  }

  double keepBand() const { return keepBand_; }

  // The leaf's candidates: segments and end terms whose support, grown by the band, reaches it.
  void leafCandidates(const Coord& origin, std::vector<int>& ids) const {
    double rLocal;
    index_.candidates(origin, ids, rLocal, keepBand_);
  }

  // The whole-leaf pre-test: may the band cross the leaf, from the ideal tubes?
  bool leafMayHoldBand(const Coord& origin, const std::vector<int>& ids) const {
    if (ids.empty()) return false;
    double r;
    const Vec3 center = world(origin) + Vec3::Constant(3.5 * h_);
    const double D = index_.tubeDistance(ids, center, &r);
    return std::abs(D) <= std::sqrt(3.0) * 3.5 * h_ + keepBand_ + deviation(r);
  }

  // Evaluates block b of the leaf (forced), or only when its pre-tests pass. ids: the leaf's
  // candidates; blockIds: scratch.
  void sampleBlock(LeafWork& leaf, int b, const std::vector<int>& ids, std::vector<int>& blockIds,
                   bool forced) {
    const Coord o = leaf.origin + blockCorner(b);
    const Vec3 center = world(o) + Vec3::Constant(1.5 * h_);
    const double halfDiag = std::sqrt(3.0) * 1.5 * h_;
    double r;
    const double D = blockCandidates(ids, center, halfDiag, blockIds, r);
    if (!forced) {
      if (blockIds.empty() || std::abs(D) > halfDiag + keepBand_ + deviation(r)) return;
      // Near the surface phi's slope is close to a distance's: 1.1 half diagonals cover what
      // the band can reach in the block, and what a steeper phi hides the closure finds.
      count(1, blockIds.size());
      if (std::abs(phi(blockIds, center, r)) > keepBand_ + 1.1 * halfDiag) return;
    }
    // The constant-radius segments by the vectorised closed form, the other terms one by one.
    thread_local std::vector<LineTerm> lines;
    lines.clear();
    double px[kBlockVoxels], py[kBlockVoxels], pz[kBlockVoxels], F[kBlockVoxels];
    for (int v = 0; v < kBlockVoxels; ++v) {
      px[v] = (o.x() + (v >> 4)) * h_;
      py[v] = (o.y() + ((v >> 2) & 3)) * h_;
      pz[v] = (o.z() + (v & 3)) * h_;
      F[v] = 0;
    }
    const double lam = field_.lambda();
    for (int id : blockIds) {
      if (id >= 0 && constantRadius(field_.segments()[id])) {
        const auto& sg = field_.segments()[id];
        const double R = lam * (sg.ra + 0.5 * sg.dr), l2 = sg.e.squaredNorm();
        lines.push_back({sg.a.x(), sg.a.y(), sg.a.z(), sg.e.x(), sg.e.y(), sg.e.z(), l2, 1.0 / l2,
                         1.0 / (R * R), std::sqrt(l2) / R, sg.weight * lam});
        continue;
      }
      for (int v = 0; v < kBlockVoxels; ++v) {
        const Vec3 p(px[v], py[v], pz[v]);
        F[v] += id >= 0 ? field_.segmentField(field_.segments()[id], p)
                        : field_.capField(field_.caps()[~id], p);
      }
    }
    addLineTerms(lines, px, py, pz, F);
    for (int v = 0; v < kBlockVoxels; ++v) {
      const int n =
          offsetOf((o.x() & 7) + (v >> 4), (o.y() & 7) + ((v >> 2) & 3), (o.z() & 7) + (v & 3));
      leaf.phi[n] = static_cast<float>(
          F[v] > 0 ? index_.lineDistance(F[v], r)
                   : std::min(index_.tubeDistance(blockIds, Vec3(px[v], py[v], pz[v])), 1e6));
    }
    count(kBlockDim * kBlockDim * kBlockDim, blockIds.size());
    leaf.evaluated |= std::uint8_t(1u << b);
  }

  std::size_t fieldEvaluations() const { return evaluations_.load(); }
  std::size_t segmentIntegrals() const { return integrals_.load(); }

 private:
  Vec3 world(const Coord& c) const { return Vec3(c.x(), c.y(), c.z()) * h_; }

  // How far the convolution surface may sit from the ideal tube of radius r for the pre-tests
  // (bends bulge by under 5 percent); the closure covers the rest.
  double deviation(double r) const { return 0.1 * r + h_; }

  // The candidates that reach a block (support grown by the band), and the tube distance of
  // its centre with the radius of the nearest tube.
  double blockCandidates(const std::vector<int>& ids, const Vec3& center, double halfDiag,
                         std::vector<int>& out, double& rNearest) const {
    out.clear();
    const double lam = field_.lambda(), reach = halfDiag + keepBand_;
    double best = INFINITY;
    rNearest = 0;
    for (int id : ids) {
      if (id >= 0) {
        const auto& s = field_.segments()[id];
        const double t = std::clamp((center - s.a).dot(s.e) / s.e.squaredNorm(), 0.0, 1.0);
        const double dist = (center - s.a - t * s.e).norm(), r = s.ra + t * s.dr;
        if (dist - r < best) best = dist - r, rNearest = r;
        if (dist > lam * std::max(s.ra, s.ra + s.dr) + reach) continue;
      } else {
        const auto& c = field_.caps()[~id];
        if ((center - c.c).norm() > lam * c.r + reach) continue;
      }
      out.push_back(id);
    }
    return best;
  }

  // The raw distance at p: the inverted line field where F > 0, the distance to the nearest
  // tube outside every support, where F = 0 says nothing.
  double phi(const std::vector<int>& ids, const Vec3& p, double r) const {
    const double F = index_.value(ids, p);
    if (F > 0) return index_.lineDistance(F, r);
    return std::min(index_.tubeDistance(ids, p), 1e6);
  }

  void count(std::size_t points, std::size_t terms) {
    evaluations_.fetch_add(points, std::memory_order_relaxed);
    integrals_.fetch_add(points * terms, std::memory_order_relaxed);
  }

  const ConvolutionField& field_;
  const SegmentIndex& index_;
  double h_, keepBand_;
  std::atomic<std::size_t> evaluations_{0}, integrals_{0};
};

// The sampler's leaves, in slabs of 2 MiB aligned to 2 MiB (a transparent huge page where
// the kernel offers them, as in its madvise mode): one page fault a slab instead of one
// every 4 KiB page and no allocator call a leaf (a leaf's malloc and its page faults were
// a fifth of `convolve`'s samples at h 0.002). Each thread takes leaves from a slab of its
// own; the pool frees them all at once.
class LeafPool {
 public:
  LeafPool() = default;
  LeafPool(const LeafPool&) = delete;
  LeafPool& operator=(const LeafPool&) = delete;
  ~LeafPool() {
    for (void* slab : slabs_)
      std::free(slab);
  }
  LeafWork* make(const Coord& origin) {
    Cursor& c = cursor_.local();
    if (c.next == c.end) {
      std::unique_ptr<void, void (*)(void*)> slab(std::aligned_alloc(kSlab, kSlab), std::free);
      if (!slab) throw std::bad_alloc();
      ::madvise(slab.get(), kSlab, MADV_HUGEPAGE);  // a hint: 4 KiB pages if refused
      {
        const std::lock_guard<std::mutex> lock(mutex_);
        slabs_.push_back(slab.get());
      }
      c.next = static_cast<LeafWork*>(slab.release());
      c.end = c.next + kSlab / sizeof(LeafWork);
    }
    LeafWork* leaf = new (c.next++) LeafWork();
    leaf->origin = origin;
    return leaf;
  }

 private:
  static_assert(std::is_trivially_destructible_v<LeafWork>, "slabs are freed, not destroyed");
  static constexpr std::size_t kSlab = std::size_t(2) << 20;
  struct Cursor {
    LeafWork* next = nullptr;
    LeafWork* end = nullptr;
  };
  tbb::enumerable_thread_specific<Cursor> cursor_;
  std::mutex mutex_;
  std::vector<void*> slabs_;
};

using LeafList = std::vector<LeafWork*>;  // in a LeafPool

// The leaves of the band sorted by key, for lookups from many threads.
class LeafTable {
 public:
  void rebuild(const LeafList& leaves) {
    keys_.resize(leaves.size());
    tbb::parallel_for(std::size_t(0), leaves.size(), [&](std::size_t k) {
      keys_[k] = {leafKey(leaves[k]->origin), leaves[k]};
    });
    tbb::parallel_sort(keys_.begin(), keys_.end(),
                       [](const auto& a, const auto& b) { return a.first < b.first; });
  }
  LeafWork* find(const Coord& origin) const {
    const std::uint64_t k = leafKey(origin);
    const auto it = std::lower_bound(keys_.begin(), keys_.end(), k,
                                     [](const auto& e, std::uint64_t v) { return e.first < v; });
    return it != keys_.end() && it->first == k ? it->second : nullptr;
  }

 private:
  std::vector<std::pair<std::uint64_t, LeafWork*>> keys_;
};

// A block that the closure asks for: leaf origin and block index.
struct BlockRequest {
  Coord origin;
  int block;
};

// The blocks that band voxels on the faces of the leaf's unchecked evaluated blocks look into
// and that are not evaluated yet.
void closureRequests(LeafWork& leaf, const LeafTable& table, double keepBand,
                     std::vector<BlockRequest>& out) {
  const std::uint8_t todo = leaf.evaluated & ~leaf.checked;
  leaf.checked |= todo;
  for (int b = 0; b < 8; ++b) {
    if (!(todo >> b & 1)) continue;
    const Coord corner = blockCorner(b);
    for (int axis = 0; axis < 3; ++axis)
      for (int side = 0; side < 2; ++side) {
        bool band = false;
        for (int u = 0; u < kBlockDim && !band; ++u)
          for (int v = 0; v < kBlockDim && !band; ++v) {
            Coord c = corner;
            c[axis] += side ? kBlockDim - 1 : 0;
            c[(axis + 1) % 3] += u;
            c[(axis + 2) % 3] += v;
            band = std::abs(leaf.phi[offsetOf(c.x(), c.y(), c.z())]) < keepBand;
          }
        if (!band) continue;
        Coord next = leaf.origin + corner;
        next[axis] += side ? kBlockDim : -1;
        const Coord origin = next & ~(kLeafDim - 1);
        const int nb = blockOf(next.x() & 7, next.y() & 7, next.z() & 7);
        const LeafWork* other = origin == leaf.origin ? &leaf : table.find(origin);
        if (!other || !(other->evaluated >> nb & 1)) out.push_back({origin, nb});
      }
  }
}

// Per-thread candidate lists of the sampling and the closure.
struct Scratch {
  tbb::enumerable_thread_specific<std::vector<int>> ids, block;
};

// 1. Every leaf of every cell of the index: the blocks the pre-tests let through, in chunks
// of cells so that progress is told now and then.
LeafList sampleCells(const SegmentIndex& index, Sampler& sampler, LeafPool& pool, StopFlag& stop,
                     Scratch& scratch, io::Interrupter* interrupter) {
  tbb::enumerable_thread_specific<LeafList> found;
  const std::vector<Coord>& cells = index.cellCoords;
  const std::size_t chunks = std::clamp<std::size_t>(cells.size() / 64, 1, 8);
  for (std::size_t chunk = 0; chunk < chunks; ++chunk) {
    tbb::parallel_for(
        cells.size() * chunk / chunks, cells.size() * (chunk + 1) / chunks, [&](std::size_t k) {
          if (stop.poll()) return;
          std::vector<int>& ids = scratch.ids.local();
          std::vector<int>& blockIds = scratch.block.local();
          const Coord first = index.cellOrigin(cells[k]);
          LeafWork* leaf = nullptr;  // taken from the pool when a leaf may hold the band
          for (int i = 0; i < detail::kCellLeaves * detail::kCellLeaves * detail::kCellLeaves;
               ++i) {
            const Coord origin =
                first.offsetBy(kLeafDim * (i >> 4), kLeafDim * ((i >> 2) & 3), kLeafDim * (i & 3));
            sampler.leafCandidates(origin, ids);
            if (!sampler.leafMayHoldBand(origin, ids)) continue;
            if (!leaf) leaf = pool.make(origin);
            leaf->origin = origin;
            for (int b = 0; b < 8; ++b)
              sampler.sampleBlock(*leaf, b, ids, blockIds, false);
            if (leaf->evaluated) {
              found.local().push_back(leaf);
              leaf = nullptr;
            }
          }
        });
    stop.throwIfStopped();
    io::reportProgress(interrupter, 0.6 * (chunk + 1) / chunks);
  }
  LeafList leaves;
  for (LeafList& l : found)
    std::move(l.begin(), l.end(), std::back_inserter(leaves));
  return leaves;
}

// 2. The closure: evaluate every block that a band voxel on a face of an evaluated block
// looks into, until there is none. New leaves are appended; `table` indexes them all.
void closeBand(LeafList& leaves, LeafTable& table, Sampler& sampler, LeafPool& pool, StopFlag& stop,
               Scratch& scratch) {
  const double keepBand = sampler.keepBand();
  table.rebuild(leaves);
  for (;;) {
    tbb::enumerable_thread_specific<std::vector<BlockRequest>> asked;
    tbb::parallel_for(std::size_t(0), leaves.size(), [&](std::size_t k) {
      if (stop.poll()) return;
      closureRequests(*leaves[k], table, keepBand, asked.local());
    });
    stop.throwIfStopped();
    std::vector<BlockRequest> requests;
    for (auto& a : asked)
      requests.insert(requests.end(), a.begin(), a.end());
    if (requests.empty()) break;
    std::sort(requests.begin(), requests.end(), [](const BlockRequest& a, const BlockRequest& b) {
      return leafKey(a.origin) < leafKey(b.origin) ||
             (leafKey(a.origin) == leafKey(b.origin) && a.block < b.block);
    });
    // One task per leaf asked for: the leaf (new ones appended) and the blocks it needs.
    std::vector<std::pair<LeafWork*, std::uint8_t>> tasks;
    const std::size_t before = leaves.size();
    for (std::size_t k = 0; k < requests.size(); ++k) {
      if (k == 0 || !(requests[k].origin == requests[k - 1].origin)) {
        LeafWork* leaf = table.find(requests[k].origin);
        if (!leaf) {
          leaf = pool.make(requests[k].origin);
          leaves.push_back(leaf);
        }
        tasks.push_back({leaf, 0});
      }
      tasks.back().second |= std::uint8_t(1u << requests[k].block);
    }
    tbb::parallel_for(std::size_t(0), tasks.size(), [&](std::size_t k) {
      if (stop.poll()) return;
      std::vector<int>& ids = scratch.ids.local();
      LeafWork& leaf = *tasks[k].first;
      sampler.leafCandidates(leaf.origin, ids);
      for (int b = 0; b < 8; ++b)
        if ((tasks[k].second >> b & 1) && !(leaf.evaluated >> b & 1))
          sampler.sampleBlock(leaf, b, ids, scratch.block.local(), true);
    });
    stop.throwIfStopped();
    if (leaves.size() != before) table.rebuild(leaves);
  }
}

// 3. A leaf's level set (nullptr when no voxel is within the half width bw). phi is a
// monotone function of F, zero exactly on the surface, and a distance around straight tubes
// and capsules; elsewhere its slope drifts from 1 (curvature, joints). Dividing by the length
// of its gradient (central differences) makes it a distance to first order without moving the
// zero set. Voxels within halfWidth voxels are active, the others are set inactive and
// signedFloodFill gives them and the inside tiles their sign.
LeafNode* levelSetLeaf(const LeafWork& w, const LeafTable& table, double keepBand, float bw,
                       double h) {
  // phi of the leaf and of the face layers of its neighbours, 10^3 with a margin of one
  // voxel; NaN where nothing was evaluated.
  constexpr int P = kLeafDim + 2;
  std::array<float, P * P * P> pad;
  pad.fill(NAN);
  auto padded = [](int x, int y, int z) { return ((x + 1) * P + (y + 1)) * P + (z + 1); };
  auto copy = [&](const LeafWork& from, int x, int y, int z, int px, int py, int pz) {
    if (from.evaluated >> blockOf(x, y, z) & 1)
      pad[padded(px, py, pz)] = from.phi[offsetOf(x, y, z)];
  };
  for (int n = 0; n < 512; ++n)
    copy(w, n >> 6, (n >> 3) & 7, n & 7, n >> 6, (n >> 3) & 7, n & 7);
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      Coord c = w.origin;
      c[axis] += side ? kLeafDim : -kLeafDim;
      const LeafWork* next = table.find(c);
      if (!next) continue;
      for (int u = 0; u < kLeafDim; ++u)
        for (int v = 0; v < kLeafDim; ++v) {
          Coord from, to;
          from[axis] = side ? 0 : kLeafDim - 1;
          to[axis] = side ? kLeafDim : -1;
          from[(axis + 1) % 3] = to[(axis + 1) % 3] = u;
          from[(axis + 2) % 3] = to[(axis + 2) % 3] = v;
          copy(*next, from.x(), from.y(), from.z(), to.x(), to.y(), to.z());
        }
    }
  auto node = std::make_unique<LeafNode>(w.origin, bw, false);
  bool any = false;
  for (int n = 0; n < 512; ++n) {
    const int x = n >> 6, y = (n >> 3) & 7, z = n & 7;
    const int i = padded(x, y, z);
    const float p = pad[i];
    if (std::isnan(p)) continue;
    if (!(std::abs(p) < keepBand)) {
      node->setValueOff(n, p < 0 ? -bw : bw);
      continue;
    }
    // Central differences, one-sided next to what was not evaluated.
    double g2 = 0;
    for (int stride : {P * P, P, 1}) {
      const float lo = pad[i - stride], hi = pad[i + stride];
      const double slope = std::isnan(lo)   ? (std::isnan(hi) ? 0.0 : double(hi) - p)
                           : std::isnan(hi) ? double(p) - lo
                                            : 0.5 * (double(hi) - lo);
      g2 += slope * slope;
    }
    const float d = float(p / std::clamp(std::sqrt(g2) / h, 0.5, 2.0));
    if (std::abs(d) < bw) {
      node->setValueOn(n, d);
      any = true;
    } else {
      node->setValueOff(n, d < 0 ? -bw : bw);
    }
  }
  return any ? node.release() : nullptr;
}

// The level set of every leaf, in a grid of voxel h (its tree owns the leaves).
openvdb::FloatGrid::Ptr levelSet(const LeafList& leaves, const LeafTable& table, double keepBand,
                                 float bw, double h, StopFlag& stop) {
  std::vector<LeafNode*> nodes(leaves.size(), nullptr);
  tbb::parallel_for(std::size_t(0), leaves.size(), [&](std::size_t k) {
    if (stop.poll()) return;
    nodes[k] = levelSetLeaf(*leaves[k], table, keepBand, bw, h);
  });
  openvdb::FloatGrid::Ptr sdf = openvdb::FloatGrid::create(bw);
  sdf->setTransform(openvdb::math::Transform::createLinearTransform(h));
  for (LeafNode* node : nodes)
    if (node) sdf->tree().addLeaf(node);  // the tree owns it
  return sdf;
}

// A voxel coarser than the surface samples no point inside it: an empty grid and mesh
// would be wrong output, not a result.
void requireInside(const openvdb::FloatGrid& sdf, const ConvolutionField& field, double h) {
  bool inside = false;
  for (auto v = sdf.tree().cbeginValueAll(); v && !inside; ++v)
    inside = *v < 0;
  if (inside) return;
  double thinnest = INFINITY;
  for (const auto& sg : field.segments())
    thinnest = std::min({thinnest, sg.ra, sg.ra + sg.dr});
  throw InvalidOptions("voxel size " + number(h) + " samples no point inside the surface (its " +
                       "thinnest radius is " + number(thinnest) + ", lambda " +
                       number(field.lambda()) +
                       "): use a voxel of at most a third of the radius, or a smaller lambda");
}

// The inside lies within the kernels' supports. Where the band's pre-tests miss part of the
// surface (a lambda so large that the supports span the curves' bends and the surface
// bulges far from the ideal tubes) the flood fill's inside leaks: refuse, do not write it.
void requireContained(const openvdb::FloatGrid& density, const ConvolutionField& field, double h) {
  Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
  for (const auto& sg : field.segments()) {
    const double R = field.lambda() * std::max(sg.ra, sg.ra + sg.dr) + 2 * h;
    for (const Vec3& p : {sg.a, Vec3(sg.a + sg.e)})
      lo = lo.cwiseMin(p - Vec3::Constant(R)), hi = hi.cwiseMax(p + Vec3::Constant(R));
  }
  const openvdb::CoordBBox box = density.evalActiveVoxelBoundingBox();
  const openvdb::Vec3d a = density.indexToWorld(box.min()), b = density.indexToWorld(box.max());
  if (!box.empty() && (a.x() < lo.x() || a.y() < lo.y() || a.z() < lo.z() || b.x() > hi.x() ||
                       b.y() > hi.y() || b.z() > hi.z()))
    throw InvalidOptions("lambda " + number(field.lambda()) +
                         ": the surface could not be closed (its inside leaks past the "
                         "kernels' supports, which span the curves' bends at this lambda); "
                         "use a smaller lambda");
}

}  // namespace

double estimateActiveVoxels(const std::vector<ConvolutionCurve>& curves,
                            const ConvolutionOptions& o) {
  checkVoxelSize(o);
  return requireFits(ConvolutionField(curves, o.lambda), o);
}

ConvolutionGrids convolve(const std::vector<ConvolutionCurve>& curves,
                          const ConvolutionOptions& o) {
  openvdb::initialize();
  checkVoxelSize(o);
  if (!(o.halfWidth >= 2)) throw InvalidOptions("narrow-band half width must be >= 2 voxels");
  const ConvolutionField field(curves, o.lambda);
  const double h = o.voxelSize;
  requireFits(field, o);
  // Indexed with the band as margin: every segment within the band of a voxel is among its
  // candidates, also beyond the supports (lambda near 1), where phi is the tube distance. An
  // index of the supports alone gave such voxels no candidate and phi 1e6: the closure
  // stopped short of the surface there and the flood fill leaked (a short straight segment,
  // lambda 1.2, was refused as "could not be closed").
  const SegmentIndex index(field, h, Sampler::keepBandOf(o));
  Sampler sampler(field, index, o);
  StopFlag stop(o.interrupter);
  Scratch scratch;
  auto pool = std::make_unique<LeafPool>();  // freed once the level set is made
  LeafList leaves = sampleCells(index, sampler, *pool, stop, scratch, o.interrupter);
  LeafTable table;
  closeBand(leaves, table, sampler, *pool, stop, scratch);
  io::reportProgress(o.interrupter, 0.7);

  const float bw = static_cast<float>(o.halfWidth * h);
  openvdb::FloatGrid::Ptr sdf = levelSet(leaves, table, sampler.keepBand(), bw, h, stop);
  stop.throwIfStopped();
  ConvolutionGrids grids;
  grids.leavesEvaluated = leaves.size();
  grids.fieldEvaluations = sampler.fieldEvaluations();
  grids.segmentIntegrals = sampler.segmentIntegrals();
  leaves.clear();
  pool.reset();
  io::reportProgress(o.interrupter, 0.8);

  sdf->setGridClass(openvdb::GRID_LEVEL_SET);
  openvdb::tools::signedFloodFill(sdf->tree());
  sdf->tree().prune();
  stop.throwIfStopped();
  requireInside(*sdf, field, h);
  grids.surface = sdf;
  grids.surface->setName(kSurfaceGridName);
  grids.density = grids.surface->deepCopy();
  openvdb::tools::sdfToFogVolume(*grids.density);
  grids.density->setName(kDensityGridName);
  requireContained(*grids.density, field, h);
  for (const auto& g : {grids.surface, grids.density}) {
    g->insertMeta("creator", openvdb::StringMetadata("skelmorph"));
    g->insertMeta("frame", openvdb::Int32Metadata(o.frame));
  }
  stop.throwIfStopped();
  io::reportProgress(o.interrupter, 1.0);
  return grids;
}

void requireAdaptivity(double adaptivity, const std::string& what) {
  if (!(adaptivity >= 0 && adaptivity <= 1))
    throw InvalidOptions(what + " must be a number in [0, 1], got " + number(adaptivity));
}

Mesh meshLevelSet(const openvdb::FloatGrid& surface, double adaptivity, double isovalue,
                  const io::Interrupter* interrupter) {
  requireAdaptivity(adaptivity, "adaptivity");
  StopFlag stop(interrupter);
  stop.throwIfStopped();
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> tris;
  std::vector<openvdb::Vec4I> quads;
  openvdb::tools::volumeToMesh(surface, points, tris, quads, isovalue, adaptivity);
  stop.throwIfStopped();
  // Converted in parallel into buffers sized once (grown by push_back they cost a third of
  // the meshing: reallocations and fresh pages); every value as a pass in order gives it.
  Mesh m;
  const std::size_t nv = points.size(), nt = tris.size(), nq = quads.size();
  m.positions.resize(nv);
  m.triangles.resize(nt + 2 * nq);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv), [&](const auto& r) {
    if (stop.poll()) return;
    for (std::size_t v = r.begin(); v < r.end(); ++v)
      m.positions[v] = Vec3(points[v].x(), points[v].y(), points[v].z());
  });
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nt), [&](const auto& r) {
    if (stop.poll()) return;
    for (std::size_t t = r.begin(); t < r.end(); ++t)
      m.triangles[t] = {int(tris[t][0]), int(tris[t][1]), int(tris[t][2])};
  });
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nq), [&](const auto& r) {
    if (stop.poll()) return;
    for (std::size_t q = r.begin(); q < r.end(); ++q) {
      m.triangles[nt + 2 * q] = {int(quads[q][0]), int(quads[q][1]), int(quads[q][2])};
      m.triangles[nt + 2 * q + 1] = {int(quads[q][0]), int(quads[q][2]), int(quads[q][3])};
    }
  });
  stop.throwIfStopped();
  // volumeToMesh's winding depends on whether inside is below or above the isovalue: fix
  // it by the sign of the enclosed volume.
  if (signedVolume(m) < 0)
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, m.triangles.size()), [&](const auto& r) {
      for (std::size_t t = r.begin(); t < r.end(); ++t)
        std::swap(m.triangles[t][1], m.triangles[t][2]);
    });
  stop.throwIfStopped();
  // Area-weighted vertex normals: each vertex's face normals summed in the triangles' order
  // (the order of one pass over them, so the same bits), vertices in parallel, from a list of
  // each vertex's corners in that order.
  std::vector<std::size_t> first(nv + 1, 0);
  std::vector<std::uint32_t> corners(3 * m.triangles.size());
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k)
      ++first[t[k] + 1];
  for (std::size_t v = 0; v < nv; ++v)
    first[v + 1] += first[v];
  {
    std::vector<std::size_t> next(first.begin(), first.end() - 1);
    for (std::size_t t = 0; t < m.triangles.size(); ++t)
      for (int k = 0; k < 3; ++k)
        corners[next[m.triangles[t][k]]++] = static_cast<std::uint32_t>(t);
  }
  stop.throwIfStopped();
  m.normals.resize(nv);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv), [&](const auto& r) {
    if (stop.poll()) return;
    for (std::size_t v = r.begin(); v < r.end(); ++v) {
      Vec3 n = Vec3::Zero();
      for (std::size_t c = first[v]; c < first[v + 1]; ++c) {
        const auto& t = m.triangles[corners[c]];
        n += (m.positions[t[1]] - m.positions[t[0]]).cross(m.positions[t[2]] - m.positions[t[0]]);
      }
      m.normals[v] = (n.norm() > 0 ? Vec3(n.normalized()) : Vec3::UnitZ()).cast<float>();
    }
  });
  stop.throwIfStopped();
  return m;  // no texture coordinates: a level set's mesh has none to give
}

}  // namespace skelmorph::vdb