#include "skelmorph/skin/mesh.h"

#include <algorithm>
#include <unordered_map>

namespace skelmorph::skin {

Eigen::Vector2f Mesh::cornerUv(std::size_t f, int k) const {
  const int v = triangles[f][k];
  Eigen::Vector2f t = uv[v];
  if (!seamCorners.empty() && (seamCorners[f] >> k & 1)) t.x() = seamU[v];
  if (!seamCorners.empty() && (seamCorners[f] >> (3 + k) & 1) && !seamV.empty()) t.y() = seamV[v];
  return t;
}

void toUpAxis(Mesh& mesh, morph::UpAxis up) {
  if (up == morph::UpAxis::Z) return;
  for (Vec3& p : mesh.positions)
    p = morph::toUpAxis(p, up);
  for (Eigen::Vector3f& n : mesh.normals)
    n = morph::toUpAxis(n.cast<double>(), up).cast<float>();
}

double signedVolume(const Mesh& mesh) {
  double six = 0;
  for (const auto& t : mesh.triangles) {
    const Vec3 &a = mesh.positions[t[0]], &b = mesh.positions[t[1]], &c = mesh.positions[t[2]];
    six += a.dot(b.cross(c));
  }
  return six / 6.0;
}

double surfaceArea(const Mesh& mesh) {
  double twice = 0;
  for (const auto& t : mesh.triangles) {
    const Vec3 &a = mesh.positions[t[0]], &b = mesh.positions[t[1]], &c = mesh.positions[t[2]];
    twice += (b - a).cross(c - a).norm();
  }
  return 0.5 * twice;
}

Topology topology(const Mesh& mesh) {
  Topology out;
  out.vertices = mesh.positions.size();
  out.faces = mesh.triangles.size();
  // Directed edges, sorted: each undirected edge appears once per incident triangle.
  std::vector<std::pair<std::uint64_t, bool>> half;  // (undirected key, forward?)
  half.reserve(3 * out.faces);
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const std::uint64_t a = static_cast<std::uint32_t>(t[k]),
                          b = static_cast<std::uint32_t>(t[(k + 1) % 3]);
      half.push_back({std::min(a, b) << 32 | std::max(a, b), a < b});
    }
  std::sort(half.begin(), half.end());
  for (std::size_t i = 0; i < half.size();) {
    std::size_t j = i;
    int forward = 0;
    while (j < half.size() && half[j].first == half[i].first)
      forward += half[j++].second;
    const std::size_t count = j - i;
    ++out.edges;
    if (count == 1) ++out.boundaryEdges;
    if (count > 2) ++out.nonManifoldEdges;
    if (count == 2 && forward != 1) ++out.misorientedEdges;
    i = j;
  }
  return out;
}

}  // namespace skelmorph::skin