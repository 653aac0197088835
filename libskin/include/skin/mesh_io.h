// Mesh files by extension (case-insensitive): .obj (normals, UVs with a seam), binary .ply
// (normals, UVs), .off (normals), binary .stl. Written by skelmorph's own streaming writers
// straight into an io::AtomicFile; reading them back (OpenMesh) is preview/mesh_read.h.
#pragma once

#include <string>

#include "io/format.h"
#include "skin/mesh.h"

namespace skin {

/// Writes `mesh` atomically (a temporary sibling, then rename). Throws io::InputError for an
/// unknown format and io::OutputError naming the path when any step fails; no file is left
/// behind then.
void writeMesh(const std::string& path, const Mesh& mesh);

/// The mesh format of `path` (.obj, .ply, .off or .stl, any case); throws io::InputError.
io::Format requireMeshFormat(const std::string& path);

}  // namespace skin
