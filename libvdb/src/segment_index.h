// The segment index of a convolution field: which segments and end terms reach each 8^3 leaf
// (a hash of cells of 4^3 leaves), and the field, distances and line inversion evaluated over
// such a short list. Shared by vdb::convolve and the dense baselines of bench/.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include <openvdb/openvdb.h>

#include "skelmorph/vdb/convolution.h"

namespace skelmorph::vdb {
namespace detail {

using openvdb::Coord;
constexpr int kLeafDim = 8;     // OpenVDB FloatTree leaf: 8^3 voxels
constexpr int kCellLeaves = 4;  // acceleration cell: 4^3 leaves

inline std::uint64_t key(const Coord& c) {
  return (std::uint64_t(std::uint32_t(c.x()) & 0x1fffff) << 42) |
         (std::uint64_t(std::uint32_t(c.y()) & 0x1fffff) << 21) |
         (std::uint64_t(std::uint32_t(c.z()) & 0x1fffff));
}

inline int floorDiv(int a, int b) {
  return a >= 0 ? a / b : -((-a + b - 1) / b);
}

}  // namespace detail

struct SegmentIndex {
  const ConvolutionField& field;
  double h;
  std::unordered_map<std::uint64_t, std::vector<int>> cells;  // >= 0 segment, < 0 cap (~index)
  std::vector<openvdb::Coord> cellCoords;                     // every key of `cells`, once

  /// Each segment and end term is listed in every cell that its support, grown by `margin`
  /// (world units), reaches: candidates() with a margin up to this one is then complete. The
  /// sampler asks for the band beyond the supports (at a lambda near 1 the band reaches past
  /// them), so it indexes with its band as the margin.
  SegmentIndex(const ConvolutionField& f, double voxel, double margin = 0) : field(f), h(voxel) {
    const double cellWorld = detail::kCellLeaves * detail::kLeafDim * h;
    auto insert = [&](const Vec3& lo, const Vec3& hi, int id) {
      const openvdb::Coord a(int(std::floor(lo.x() / cellWorld)),
                             int(std::floor(lo.y() / cellWorld)),
                             int(std::floor(lo.z() / cellWorld)));
      const openvdb::Coord b(int(std::floor(hi.x() / cellWorld)),
                             int(std::floor(hi.y() / cellWorld)),
                             int(std::floor(hi.z() / cellWorld)));
      for (int x = a.x(); x <= b.x(); ++x)
        for (int y = a.y(); y <= b.y(); ++y)
          for (int z = a.z(); z <= b.z(); ++z) {
            const openvdb::Coord c(x, y, z);
            auto [it, fresh] = cells.try_emplace(detail::key(c));
            if (fresh) cellCoords.push_back(c);
            it->second.push_back(id);
          }
    };
    const double lam = f.lambda();
    for (std::size_t i = 0; i < f.segments().size(); ++i) {
      const auto& s = f.segments()[i];
      const double R = lam * std::max(s.ra, s.ra + s.dr) + margin;
      const Vec3 b = s.a + s.e;
      insert(s.a.cwiseMin(b) - Vec3::Constant(R), s.a.cwiseMax(b) + Vec3::Constant(R), int(i));
    }
    for (std::size_t i = 0; i < f.caps().size(); ++i) {
      const auto& c = f.caps()[i];
      const double R = lam * c.r + margin;
      insert(c.c - Vec3::Constant(R), c.c + Vec3::Constant(R), ~int(i));
    }
  }

  /// The index-space origin of the first leaf of a cell of cellCoords.
  openvdb::Coord cellOrigin(const openvdb::Coord& cell) const {
    const int n = detail::kLeafDim * detail::kCellLeaves;
    return openvdb::Coord(cell.x() * n, cell.y() * n, cell.z() * n);
  }

  // Candidates whose support, grown by `margin` (world units, at most the index's margin),
  // reaches the leaf at `origin` (index space); rLocal is the largest radius among them.
  void candidates(const openvdb::Coord& origin, std::vector<int>& out, double& rLocal,
                  double margin = 0) const {
    out.clear();
    rLocal = 0;
    const openvdb::Coord cell(detail::floorDiv(origin.x(), detail::kLeafDim * detail::kCellLeaves),
                              detail::floorDiv(origin.y(), detail::kLeafDim * detail::kCellLeaves),
                              detail::floorDiv(origin.z(), detail::kLeafDim * detail::kCellLeaves));
    const auto it = cells.find(detail::key(cell));
    if (it == cells.end()) return;
    const Vec3 center = (Vec3(origin.x(), origin.y(), origin.z()) + Vec3::Constant(3.5)) * h;
    const double halfDiag = std::sqrt(3.0) * 3.5 * h + margin;
    const double lam = field.lambda();
    for (int id : it->second) {
      if (id >= 0) {
        const auto& s = field.segments()[id];
        const double t = std::clamp((center - s.a).dot(s.e) / s.e.squaredNorm(), 0.0, 1.0);
        const double R = lam * std::max(s.ra, s.ra + s.dr);
        if ((center - s.a - t * s.e).norm() > R + halfDiag) continue;
        rLocal = std::max(rLocal, s.ra + t * s.dr);
      } else {
        const auto& c = field.caps()[~id];
        if ((center - c.c).norm() > lam * c.r + halfDiag) continue;
        rLocal = std::max(rLocal, c.r);
      }
      out.push_back(id);
    }
  }

  // Distance from p to the nearest tube surface |p - P(t)| - r(t) of the candidates (the
  // capsule of each segment; end terms add nothing to it), and that tube's radius at its
  // nearest point.
  double tubeDistance(const std::vector<int>& ids, const Vec3& p,
                      double* rNearest = nullptr) const {
    double best = INFINITY, rBest = 0;
    for (int id : ids) {
      if (id < 0) continue;
      const auto& s = field.segments()[id];
      const double t = std::clamp((p - s.a).dot(s.e) / s.e.squaredNorm(), 0.0, 1.0);
      const double r = s.ra + t * s.dr, d = (p - s.a - t * s.e).norm() - r;
      if (d < best) best = d, rBest = r;
    }
    if (rNearest) *rNearest = rBest;
    return best;
  }

  double value(const std::vector<int>& ids, const Vec3& p) const {
    double f = 0;
    for (int id : ids)
      f += id >= 0 ? field.segmentField(field.segments()[id], p)
                   : field.capField(field.caps()[~id], p);
    return f;
  }

  // The signed distance to the surface that a straight line of radius r with field F would
  // have: F_line inverted, d = lambda r sqrt(1 - (F / (32/35 lambda))^(2/7)), minus r. Exact
  // around straight tubes and capsules, zero exactly where F = T whatever r is, monotone in F.
  double lineDistance(double F, double r) const {
    const double lam = field.lambda();
    const double ratio = F / (32.0 / 35.0 * lam);
    if (ratio >= 1.0) return -r;
    // powf: phi is stored as a float, and the double pow would take a fifth of the sampling.
    return lam * r * std::sqrt(1.0 - double(std::pow(float(ratio), 2.0f / 7.0f))) - r;
  }
};

}  // namespace skelmorph::vdb