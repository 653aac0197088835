// AxialBinding::deform: x' = C'(u) + F'(u) (s(u) d) for every vertex, normals n' = F'(u) F(u)^T n,
// blended with the rest by the vertex's weight. One pass over the vertices, in parallel.
#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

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

Quat unitQuat(const double q[4]) {
  return Quat(q[0], q[1], q[2], q[3]).normalized();
}

}  // namespace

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
  const bool turnNormals = normals && !localNormals_.empty();
  std::vector<std::uint32_t>* folds = options.folds;
  std::optional<tbb::combinable<std::vector<std::uint32_t>>> foldParts;
  if (folds) foldParts.emplace();
  const std::size_t V = bound_.size();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, V, kBlock), [&](const auto& r) {
    io::checkInterrupt(options.interrupter);
    std::vector<std::uint32_t>* foldsHere = folds ? &foldParts->local() : nullptr;
    for (std::size_t v = r.begin(); v < r.end(); ++v) {
      const Bound& b = bound_[v];
      const Partial* part = b.slot < 0 ? nullptr : &partial_[b.slot];
      if (part && part->weight == 0) {
        positions[v] = part->x;
        if (turnNormals) normals[v] = part->n;
        continue;
      }
      const bool end = b.edge < 0;
      const std::int32_t i = end ? -1 - b.edge : b.edge;
      const axial::Edge& E = pose.edges[i];
      const double u = b.u;
      double q[4];
      axial::frameQuat(E, u, q);
      const Eigen::Matrix3d F = axial::rotationOf(q);
      Vec3 d(b.d[0], b.d[1], b.d[2]);
      if (scale) d *= (1 - u) * (*scale)[i] + u * (*scale)[i + 1];
      const Vec3 o = F * d;
      if (foldsHere && !end && axial::foldRatio(E, u, o) >= 1)
        foldsHere->push_back(static_cast<std::uint32_t>(v));
      const Vec3 x = axial::placeAt(E, u) + o;
      if (!part) {
        positions[v] = x;
        if (turnNormals) normals[v] = F * localNormals_[v];
        continue;
      }
      const double w = part->weight;
      positions[v] = (1 - w) * part->x + w * x;
      if (turnNormals) {  // the rest normal turned by slerp(identity, F' F^T, w)
        double qr[4];
        axial::frameQuat(rest_.edges[i], u, qr);
        const Quat turn = unitQuat(q) * unitQuat(qr).conjugate();
        normals[v] = morph::slerp(Quat::Identity(), turn, w) * part->n;
      }
    }
  });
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
  positions.resize(bound_.size());
  if (normals && hasNormals()) normals->resize(bound_.size());
  deform(p, positions.data(), normals && hasNormals() ? normals->data() : nullptr, options);
}

}  // namespace skelmorph::skin
