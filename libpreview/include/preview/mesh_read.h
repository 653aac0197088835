// Reading mesh files back (any format OpenMesh reads): for previews of a file, and for the
// round trips of the tests. Writing is skin/mesh_io.h (no OpenMesh there).
#pragma once

#include <cstddef>
#include <string>

#include "skin/mesh.h"

namespace preview {

/// What a mesh file holds, read back through OpenMesh.
struct MeshFileInfo {
  std::size_t vertices = 0, faces = 0;
  bool normals = false, texcoords = false;
};
/// Reads a mesh file (.obj, .ply, .off or .stl) into `mesh` (positions, triangles, and vertex
/// normals and UVs when present). Throws io::InputError naming the path.
MeshFileInfo readMesh(const std::string& path, skin::Mesh* mesh = nullptr);

}  // namespace preview
