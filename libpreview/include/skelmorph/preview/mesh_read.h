// Reading mesh files back (any format OpenMesh reads): for previews of a file, and for the
// round trips of the tests. Writing is skin/mesh_io.h (no OpenMesh there).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "skelmorph/skin/mesh.h"

namespace skelmorph::preview {

/// What a mesh file holds, read back through OpenMesh.
struct MeshFileInfo {
  std::size_t vertices = 0, faces = 0;
  bool normals = false, texcoords = false;
};
/// Reads a mesh file (.obj, .ply, .off or .stl) into `mesh` (positions, triangles, and vertex
/// normals and UVs when present). Throws io::InputError naming the path. OpenMesh trusts the
/// counts a file gives and indexes what a face names: OFF and PLY files are checked first
/// (counts the file cannot hold, truncation, fields that do not parse, a PLY without
/// `end_header`, binary COFF, list properties other than `vertex_indices`/`texcoord`) and OBJ
/// faces go through a checked importer (missing vertices, `f /1/1`), so a hostile file is
/// refused instead of looping, writing out of bounds or aborting (found by tests/fuzz). An
/// OBJ vertex without three finite single-precision coordinates (NaN, 1e39), which OpenMesh
/// would drop silently, is refused naming its line.
MeshFileInfo readMesh(const std::string& path, skin::Mesh* mesh = nullptr);
/// The vertex positions a mesh file lists, in its order, for point caches: an OBJ's `v` lines
/// are read here, with readMesh's checks and messages, without building its faces (the
/// vertices readMesh gives, but for the copies OpenMesh makes of those of a face it cannot
/// join to the mesh); other formats go through readMesh.
std::vector<skin::Vec3> readMeshPositions(const std::string& path);

}  // namespace skelmorph::preview