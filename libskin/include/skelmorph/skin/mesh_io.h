// Mesh files by extension (case-insensitive): .obj (normals, UVs with a seam), binary .ply
// (normals, UVs as s, t, seam vertices duplicated), .off (normals), binary .stl. Written by
// skelmorph's own streaming writers straight into an io::AtomicFile; reading them back (OpenMesh)
// is preview/mesh_read.h.
#pragma once

#include <string>
#include <vector>

#include "skelmorph/io/format.h"
#include "skelmorph/io/interrupter.h"
#include "skelmorph/io/names.h"
#include "skelmorph/skin/mesh.h"

namespace skelmorph::skin {

/// How binary PLY stores positions: 32-bit floats (the default, as Blender, Houdini and Maya
/// write PLY; half the bytes) or doubles (bit for bit what skelmorph computed). Normals and
/// UVs are floats either way; OBJ and OFF are text (shortest round-trip doubles), STL floats.
enum class Precision { Float, Double };
inline constexpr io::NameTable<Precision, 2> kPrecisionNames{
    {{Precision::Float, "float"}, {Precision::Double, "double"}}};

/// Writes `mesh` atomically (a temporary sibling, then rename). Throws io::InputError for an
/// unknown format or a position, normal or texture coordinate that is not finite or beyond
/// single precision (the first such vertex named; OBJ, OFF and STL before the file is made,
/// PLY as its vertices are encoded), and io::OutputError naming the path when any step fails;
/// no file is left behind then. `interrupter` is polled every MiB written (io::Interrupted:
/// nothing is left). The mesh is written in the files' axes `up` (positions and normals turned
/// as they are read; `mesh` is not changed). `precision`: PLY positions.
void writeMesh(const std::string& path, const Mesh& mesh,
               const io::Interrupter* interrupter = nullptr, morph::UpAxis up = morph::UpAxis::Z,
               Precision precision = Precision::Float);

/// The values check writeMesh makes before it writes: throws io::InputError "WHAT: vertex ..."
/// naming the first vertex whose position, normal or texture coordinate is not finite or
/// beyond single precision (what DCC tools, STL and the point caches read), for callers that
/// hand a mesh on without a file (the Python module).
void checkMeshValues(const Mesh& mesh, const std::string& what);

/// The vertices a mesh file of `format` holds, as indices into mesh.positions, in file order:
/// each vertex once for OBJ and OFF (UVs per face corner or none); for PLY, whose UVs are per
/// vertex, then a copy of each seam vertex; empty for STL (a triangle soup). Point caches of a
/// mesh sequence list their points in this order.
std::vector<int> fileVertices(const Mesh& mesh, io::Format format);

/// The mesh format of `path` (.obj, .ply, .off or .stl, any case); throws io::InputError.
io::Format requireMeshFormat(const std::string& path);

}  // namespace skelmorph::skin