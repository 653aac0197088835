// AxialBinding::deform: x' = C'(u) + F'(u) (s(u) d) for every vertex, normals n' = F'(u) F(u)^T n,
// blended with the rest by the vertex's weight. One pass over the vertices, in parallel.
#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <type_traits>

#include "axial_kernel.h"
#include "skelmorph/io/text.h"
#include "skelmorph/morph/rotation.h"
#include "skelmorph/skin/axial.h"
#include "skelmorph/skin/error.h"

namespace skelmorph::skin {

using morph::Quat;
using morph::Vec3;

namespace {

constexpr std::size_t kBlock = 8192;  // vertices between two polls of the interrupter
constexpr int kLanes = 64;            // vertices a chunk of deformRange
constexpr int kRun = 8;  // a chunk's runs on one edge at least this long on average: taken whole

Quat unitQuat(const double q[4]) {
  return Quat(q[0], q[1], q[2], q[3]).normalized();
}

}  // namespace

// Vertices [begin, end) in chunks of kLanes: their frames' quaternions from the edges, then
// turned into rotations and applied in loops the compiler vectorises (the same operations as
// axial::frameQuat and axial::rotationOf, in the same order), then placed and written. A run of
// vertices on one edge (a mesh's rings, in file order) takes that edge's coefficients once, in
// a vectorised loop; a chunk on one edge is placed in one too. Every path computes the same
// expressions in the same order, so the bits do not depend on the path.
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
void AxialBinding::deformRange(const AxialPose& pose, std::size_t begin, std::size_t end,
                               Vec3* positions, Vec3* normals, const std::vector<double>* scale,
                               std::vector<std::uint32_t>* folds) const {
  constexpr int K = kLanes;
  alignas(64) double u[K], r[K], q[4][K], g[4][K], d[3][K], nl[3][K];
  alignas(64) std::int32_t edge[K];
  for (std::size_t c0 = begin; c0 < end; c0 += K) {
    const int m = static_cast<int>(std::min<std::size_t>(K, end - c0));
    const Bound* bc = bound_.get() + c0;
    // Runs of vertices on one edge (a mesh's rings, in file order) take its coefficients once,
    // in a vectorised loop; chunks of short runs (a mesh in no order along the curve) gather
    // them vertex by vertex as they are read (a vectorised loop a run of one or two is slower).
    int runs = 1;
    bool whole = bc[0].slot < 0;  // every vertex of weight 1: no rest to blend with
    for (int j = 1; j < m; ++j) {
      runs += bc[j].edge != bc[j - 1].edge;
      whole &= bc[j].slot < 0;
    }
    const auto coefficients = [&](const axial::Edge& E, int j) {
      const double uj = u[j];
      r[j] = E.k0 + uj * (E.k1 + uj * E.k2);
      for (int k = 0; k < 4; ++k) {
        q[k][j] = E.A0[k] + uj * (E.A1[k] + uj * E.A2[k]);
        g[k][j] = E.g0[k] + uj * E.dg[k];
      }
    };
    const bool byRuns = runs * kRun <= m;
    for (int j = 0; j < m; ++j) {
      const Bound& b = bc[j];
      edge[j] = b.edge < 0 ? -1 - b.edge : b.edge;
      u[j] = b.u;
      for (int k = 0; k < 3; ++k)
        d[k][j] = b.d[k];
      if (!byRuns) coefficients(pose.edges[edge[j]], j);
    }
    if (byRuns)
      for (int j0 = 0, j1; j0 < m; j0 = j1) {
        for (j1 = j0 + 1; j1 < m && edge[j1] == edge[j0];)
          ++j1;
        const axial::Edge& E = pose.edges[edge[j0]];
        for (int j = j0; j < j1; ++j)
          coefficients(E, j);
      }
    if (scale)
      for (int j = 0; j < m; ++j) {
        const double sc = (1 - u[j]) * (*scale)[edge[j]] + u[j] * (*scale)[edge[j] + 1];
        for (int k = 0; k < 3; ++k)
          d[k][j] *= sc;
      }
    if (normals)
      for (int j = 0; j < m; ++j)
        for (int k = 0; k < 3; ++k)
          nl[k][j] = localNormals_[c0 + j][k];
    const auto rotate = [&](auto withNormals) {
      for (int j = 0; j < m; ++j) {
        const double nn = std::sqrt(r[j]);
        for (int k = 0; k < 4; ++k)
          q[k][j] += nn * g[k][j];
        const double w = q[0][j], x = q[1][j], y = q[2][j], z = q[3][j];
        const double s = 2 / (w * w + x * x + y * y + z * z);
        const double xx = s * x * x, yy = s * y * y, zz = s * z * z;
        const double xy = s * x * y, xz = s * x * z, yz = s * y * z;
        const double wx = s * w * x, wy = s * w * y, wz = s * w * z;
        const double m00 = 1 - (yy + zz), m01 = xy - wz, m02 = xz + wy;
        const double m10 = xy + wz, m11 = 1 - (xx + zz), m12 = yz - wx;
        const double m20 = xz - wy, m21 = yz + wx, m22 = 1 - (xx + yy);
        const double dx = d[0][j], dy = d[1][j], dz = d[2][j];
        d[0][j] = m00 * dx + m01 * dy + m02 * dz;
        d[1][j] = m10 * dx + m11 * dy + m12 * dz;
        d[2][j] = m20 * dx + m21 * dy + m22 * dz;
        if constexpr (decltype(withNormals)::value) {
          const double nx = nl[0][j], ny = nl[1][j], nz = nl[2][j];
          nl[0][j] = m00 * nx + m01 * ny + m02 * nz;
          nl[1][j] = m10 * nx + m11 * ny + m12 * nz;
          nl[2][j] = m20 * nx + m21 * ny + m22 * nz;
        }
      }
    };
    if (normals)
      rotate(std::true_type{});
    else
      rotate(std::false_type{});
    if (whole && !folds) {  // x' = C'(u) + F'(u) d, as axial::placeAt(E, u) + o
      double* out = positions[c0].data();
      if (runs == 1) {
        const axial::Edge& E = pose.edges[edge[0]];
        for (int j = 0; j < m; ++j)
          for (int k = 0; k < 3; ++k)
            out[3 * j + k] = (E.P[k] + u[j] * E.e[k]) + d[k][j];
      } else {
        for (int j = 0; j < m; ++j) {
          const axial::Edge& E = pose.edges[edge[j]];
          for (int k = 0; k < 3; ++k)
            out[3 * j + k] = (E.P[k] + u[j] * E.e[k]) + d[k][j];
        }
      }
      if (normals) {
        double* on = normals[c0].data();
        for (int j = 0; j < m; ++j)
          for (int k = 0; k < 3; ++k)
            on[3 * j + k] = nl[k][j];
      }
      continue;
    }
    for (int j = 0; j < m; ++j) {
      const double qd[4] = {q[0][j], q[1][j], q[2][j], q[3][j]};
      placeOne(pose, c0 + j, u[j], Vec3(d[0][j], d[1][j], d[2][j]), qd,
               normals ? Vec3(nl[0][j], nl[1][j], nl[2][j]) : Vec3::Zero(), positions, normals,
               folds);
    }
  }
}

// Vertex v of a chunk the fast path does not take: at rest (weight 0), blended (0 < weight <
// 1), or looked at for folds. `o` = F'(u) d, `qd` F'(u)'s quaternion, `n` F'(u) F(u)^T n.
void AxialBinding::placeOne(const AxialPose& pose, std::size_t v, double u, const Vec3& o,
                            const double qd[4], const Vec3& n, Vec3* positions, Vec3* normals,
                            std::vector<std::uint32_t>* folds) const {
  const Bound& b = bound_[v];
  const bool end = b.edge < 0;
  const std::int32_t i = end ? -1 - b.edge : b.edge;
  const axial::Edge& E = pose.edges[i];
  const Partial* part = b.slot < 0 ? nullptr : &partial_[b.slot];
  if (part && part->weight == 0) {
    positions[v] = part->x;
    if (normals) normals[v] = part->n;
    return;
  }
  if (folds && !end && axial::foldRatio(E, u, o) >= 1)
    folds->push_back(static_cast<std::uint32_t>(v));
  const Vec3 x = axial::placeAt(E, u) + o;
  if (!part) {
    positions[v] = x;
    if (normals) normals[v] = n;
    return;
  }
  const double w = part->weight;
  positions[v] = (1 - w) * part->x + w * x;
  if (normals) {  // the rest normal turned by slerp(identity, F' F^T, w)
    double qr[4];
    axial::frameQuat(rest_.edges[i], u, qr);
    const Quat turn = unitQuat(qd) * unitQuat(qr).conjugate();
    normals[v] = morph::slerp(Quat::Identity(), turn, w) * part->n;
  }
}

void AxialBinding::deform(const AxialPose& pose, Vec3* positions, Vec3* normals,
                          const AxialDeformOptions& options) const {
  if (pose.edges.size() != rest_.edges.size())
    throw InvalidOptions("deform: a pose of " + std::to_string(pose.edges.size()) +
                         " edges for a binding of " + std::to_string(rest_.edges.size()));
  const std::vector<double>* scale = options.scale;
  if (scale && scale->size() != static_cast<std::size_t>(points_))
    throw InvalidOptions("scale: " + std::to_string(scale->size()) + " values for " +
                         std::to_string(points_) + " points");
  if (scale)
    for (std::size_t j = 0; j < scale->size(); ++j)
      if (!((*scale)[j] >= 0) || !std::isfinite((*scale)[j]))
        throw InvalidOptions("scale: value " + std::to_string(j) + " is " +
                             io::number((*scale)[j]) + ", not a finite number >= 0");
  const bool turnNormals = normals && localNormals_;
  std::vector<std::uint32_t>* folds = options.folds;
  std::optional<tbb::combinable<std::vector<std::uint32_t>>> foldParts;
  if (folds) foldParts.emplace();
  const std::size_t V = count_;
  // simple_partitioner: blocks of at most kBlock vertices, each polling the interrupter.
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, V, kBlock),
      [&](const auto& r) {
        io::checkInterrupt(options.interrupter);
        deformRange(pose, r.begin(), r.end(), positions, turnNormals ? normals : nullptr, scale,
                    folds ? &foldParts->local() : nullptr);
      },
      tbb::simple_partitioner());
  if (folds) {
    folds->clear();
    foldParts->combine_each([&](const std::vector<std::uint32_t>& p) {
      folds->insert(folds->end(), p.begin(), p.end());
    });
    std::sort(folds->begin(), folds->end());
  }
}

void AxialBinding::deform(const morph::Curve& target, std::vector<Vec3>& positions,
                          std::vector<Vec3>* normals, const AxialDeformOptions& options) const {
  AxialPose p;
  pose(target, p);
  positions.resize(count_);
  if (normals && hasNormals()) normals->resize(count_);
  deform(p, positions.data(), normals && hasNormals() ? normals->data() : nullptr, options);
}

}  // namespace skelmorph::skin
