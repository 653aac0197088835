// An indexed triangle mesh: what the skin builders produce, cheap to fill in parallel and
// to compare frame to frame; skin::toOpenMesh converts it for OpenMesh's IO and tools.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "skelmorph/morph/axes.h"
#include "skelmorph/morph/curve.h"

namespace skelmorph::skin {

using Vec3 = morph::Vec3;

/// Triangles are counter-clockwise seen from outside (outward normals by the right-hand rule).
/// Texture coordinates are per vertex; where a triangle crosses the profile's seam (u wraps
/// from its end back to 0) the corners flagged in `seamCorners` take `seamU` instead of uv.x,
/// and where it crosses a closed tube's seam (v wraps from the loop's length back to 0) the
/// corners flagged there take `seamV` instead of uv.y.
struct Mesh {
  std::vector<Vec3> positions;           ///< world units
  std::vector<Eigen::Vector3f> normals;  ///< unit, outward, one per vertex
  std::vector<Eigen::Vector2f> uv;       ///< (u around, v along) per vertex; empty: none
  std::vector<float> seamU;              ///< u of each vertex seen from the seam's far side
  std::vector<std::array<int, 3>> triangles;
  std::vector<std::uint8_t> seamCorners;  ///< per triangle, bit k: corner k uses seamU;
                                          ///< bit 3 + k: corner k uses seamV
  std::vector<float> seamV;  ///< v of each vertex seen from a closed loop's far side; empty: none

  std::size_t vertexCount() const { return positions.size(); }
  std::size_t triangleCount() const { return triangles.size(); }
  /// The texture coordinate of corner k of triangle f.
  Eigen::Vector2f cornerUv(std::size_t f, int k) const;
};

/// The mesh in the files' axes (morph/axes.h): positions and normals turned alike (writeMesh
/// applies it; nothing upstream of the writers turns data).
void toUpAxis(Mesh& mesh, morph::UpAxis up);

/// Signed volume enclosed (world units cubed); > 0 for a closed mesh with outward triangles.
double signedVolume(const Mesh& mesh);
/// Total area of the triangles (world units squared).
double surfaceArea(const Mesh& mesh);

/// Edge and topology counts of a triangle mesh.
struct Topology {
  std::size_t vertices = 0, edges = 0, faces = 0;
  std::size_t boundaryEdges = 0;     ///< edges with one triangle
  std::size_t nonManifoldEdges = 0;  ///< edges with more than two triangles
  std::size_t misorientedEdges = 0;  ///< interior edges traversed twice in the same direction
  long euler() const {
    return static_cast<long>(vertices) - static_cast<long>(edges) + static_cast<long>(faces);
  }
  /// Every edge has exactly two triangles that traverse it in opposite directions.
  bool closedOrientedManifold() const {
    return boundaryEdges == 0 && nonManifoldEdges == 0 && misorientedEdges == 0;
  }
};
Topology topology(const Mesh& mesh);

}  // namespace skelmorph::skin