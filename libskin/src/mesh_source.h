// What the mesh writers read: a mesh's vertices and triangles by index, from a skin::Mesh
// held in memory or computed as they are asked for (a tube written without being held,
// skin/tube_io.h). Internal to libskin.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "skelmorph/io/interrupter.h"
#include "skelmorph/morph/axes.h"
#include "skelmorph/skin/mesh.h"
#include "skelmorph/skin/mesh_io.h"

namespace skelmorph::skin::detail {

/// One vertex, all that a file may hold of it (Mesh's arrays at one index).
struct SourceVertex {
  Vec3 position = Vec3::Zero();
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();
  Eigen::Vector2f uv = Eigen::Vector2f::Zero();
  float seamU = 0, seamV = 0;
};

/// A mesh by index. Thread-safe reads: the writers encode chunks in parallel.
class MeshSource {
 public:
  virtual ~MeshSource() = default;
  virtual std::size_t vertexCount() const = 0;
  virtual std::size_t triangleCount() const = 0;
  virtual bool hasNormals() const = 0;
  virtual bool hasUv() const = 0;
  /// Per-triangle seam flags and each vertex's seamU (Mesh::seamCorners, Mesh::seamU).
  virtual bool hasSeams() const = 0;
  virtual bool hasSeamV() const = 0;  ///< Mesh::seamV (a closed tube); read with hasSeams()
  virtual SourceVertex vertex(std::size_t v) const = 0;
  virtual Vec3 position(std::size_t v) const { return vertex(v).position; }
  virtual std::array<int, 3> triangle(std::size_t t) const = 0;
  virtual std::uint8_t seamCorners(std::size_t t) const = 0;

  // In blocks, for the writers' chunks: vertices, positions and triangles [begin, end) into
  // `out` (flags: seamCorners, when not null).
  virtual void vertices(std::size_t begin, std::size_t end, SourceVertex* out) const {
    for (std::size_t v = begin; v < end; ++v)
      *out++ = vertex(v);
  }
  virtual void positions(std::size_t begin, std::size_t end, Vec3* out) const {
    for (std::size_t v = begin; v < end; ++v)
      *out++ = position(v);
  }
  virtual void triangles(std::size_t begin, std::size_t end, std::array<int, 3>* out,
                         std::uint8_t* flags) const {
    for (std::size_t t = begin; t < end; ++t) {
      *out++ = triangle(t);
      if (flags) *flags++ = seamCorners(t);
    }
  }
  /// The triangles whose seamCorners are not 0, in order (with hasSeams()).
  virtual std::vector<std::size_t> seamTriangles() const {
    std::vector<std::size_t> out;
    for (std::size_t t = 0, n = triangleCount(); t < n; ++t)
      if (seamCorners(t) != 0) out.push_back(t);
    return out;
  }
  /// Every triangle's corners are vertices of the mesh by construction (no check needed).
  virtual bool indicesInRange() const { return false; }
};

/// A Mesh held in memory.
class HeldMesh final : public MeshSource {
 public:
  explicit HeldMesh(const Mesh& m) : m_(m) {}
  std::size_t vertexCount() const override { return m_.positions.size(); }
  std::size_t triangleCount() const override { return m_.triangles.size(); }
  bool hasNormals() const override { return m_.normals.size() == m_.positions.size(); }
  bool hasUv() const override { return m_.uv.size() == m_.positions.size(); }
  bool hasSeams() const override {  // a seamV of another size: no seams at all
    const std::size_t nv = m_.positions.size();
    return m_.seamCorners.size() == m_.triangles.size() && m_.seamU.size() == nv &&
           (m_.seamV.empty() || m_.seamV.size() == nv);
  }
  bool hasSeamV() const override { return !m_.seamV.empty(); }
  SourceVertex vertex(std::size_t v) const override;
  Vec3 position(std::size_t v) const override { return m_.positions[v]; }
  std::array<int, 3> triangle(std::size_t t) const override { return m_.triangles[t]; }
  std::uint8_t seamCorners(std::size_t t) const override { return m_.seamCorners[t]; }
  void positions(std::size_t begin, std::size_t end, Vec3* out) const override {
    std::copy(m_.positions.begin() + begin, m_.positions.begin() + end, out);
  }
  void triangles(std::size_t begin, std::size_t end, std::array<int, 3>* out,
                 std::uint8_t* flags) const override {
    std::copy(m_.triangles.begin() + begin, m_.triangles.begin() + end, out);
    if (flags) std::copy(m_.seamCorners.begin() + begin, m_.seamCorners.begin() + end, flags);
  }

 private:
  const Mesh& m_;
};

/// Writes `source` to `path` as writeMesh does (the same checks, messages and bytes).
void writeSource(const std::string& path, const MeshSource& source,
                 const io::Interrupter* interrupter, morph::UpAxis up, Precision precision);

}  // namespace skelmorph::skin::detail
