// Mesh files by extension: .obj (normals, UVs with a seam), binary .ply (normals, UVs),
// .off (normals), binary .stl. Written by skelmorph's own streaming writers (OpenMesh's
// needed a halfedge copy and an in-memory image of the file, and is not thread-safe); read
// through OpenMesh.
#pragma once

#include <string>

#include "skin/mesh.h"

namespace skin {

/// Writes `mesh` atomically (a temporary file with the same extension in the same folder,
/// then rename). Throws MeshIoError naming the path when the format is unknown or any step
/// fails; no file is left behind then.
void writeMesh(const std::string& path, const Mesh& mesh);

/// What a mesh file holds, read back through OpenMesh.
struct MeshFileInfo {
  std::size_t vertices = 0, faces = 0;
  bool normals = false, texcoords = false;
};
/// Reads a mesh file (any format OpenMesh reads) into `mesh` (positions, triangles, and
/// vertex normals and UVs when present). Throws MeshIoError naming the path.
MeshFileInfo readMesh(const std::string& path, Mesh* mesh = nullptr);

}  // namespace skin
