// The user's own modeled mesh (.obj, .ply, .off), read as a template and written back with
// moved positions and turned normals only: faces, vertex order, UVs, materials, groups,
// comments, colours and every other property are the input's, byte for byte (axial
// deformation, docs/deform.md "Mesh files"), but for the `vn` lines an OBJ gains
// when one is shared by several vertices (readUserMesh). Project-own readers (no OpenMesh):
// polygons are kept as polygons, OBJ's per-corner texture coordinates and normals as they are.
// Into another format than the input's, writeUserMeshAs writes the faces, positions, normals
// and texture coordinates anew (docs/deform.md "Output formats").
#pragma once

#include <array>
#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "skelmorph/io/format.h"
#include "skelmorph/io/interrupter.h"
#include "skelmorph/io/names.h"
#include "skelmorph/morph/axes.h"
#include "skelmorph/skin/mesh.h"
#include "skelmorph/skin/mesh_io.h"

namespace skelmorph::skin {

/// The formats a user mesh is read from (readUserMesh) and written to (writeUserMesh its own,
/// writeUserMeshAs any of them, whatever the input's), with their names (the extensions, as
/// a scene's [[deform]] `format` and `formats` give them), in the order messages list them.
inline constexpr io::NameTable<io::Format, 3> kUserMeshFormats{
    {{io::Format::Obj, "obj"}, {io::Format::Ply, "ply"}, {io::Format::Off, "off"}}};

/// The format of `path`, one of kUserMeshFormats; otherwise throws io::InputError
/// "PATH: unknown WHAT format '.EXT' (expected .obj, .ply or .off)" (io::requireFormat).
io::Format requireUserMeshFormat(const std::string& path, const std::string& what);

/// What writeUserMesh keeps of the file read (its bytes and where each vertex and normal
/// lies in them); opaque, shared by the copies of a UserMesh and never changed.
class UserMeshFile;

/// A mesh file as read, world coordinates (Z up: the file's axes `up` turned back).
struct UserMesh {
  std::string path;  ///< the file read, for messages
  io::Format format = io::Format::Unknown;
  morph::UpAxis up = morph::UpAxis::Z;  ///< the axes the file was read in
  std::string object;                   ///< the OBJ object read ("": the whole file or unnamed)
  /// Vertex positions, world units, in file order (an OBJ object's: its own, in file order).
  std::vector<Vec3> positions;
  /// Normals (unit as the file gives them; not normalised): PLY's nx ny nz and NOFF's, one
  /// per vertex, or OBJ's, one per (`vn`, vertex) pair, in the order of the file written
  /// (readUserMesh: a `vn` shared by several vertices is split). Empty when the file has none.
  std::vector<Vec3> normals;
  /// For each normal, the one vertex whose corners use it and whose rotation turns it: PLY
  /// and OFF the vertex itself; OBJ the vertex of the (`vn`, vertex) pair, or -1 for a `vn`
  /// no corner (f, l or p) uses (it is written back unchanged).
  std::vector<int> normalVertex;
  /// The faces as polygons (3 or more corners): face f's vertices, as indices into
  /// `positions`, are faceVertices[faceOffsets[f]] to faceVertices[faceOffsets[f + 1] - 1],
  /// counter-clockwise as the file gives them. faceOffsets has faceCount() + 1 entries.
  std::vector<std::size_t> faceOffsets{0};
  std::vector<int> faceVertices;
  /// Texture coordinates (u, v) as the file gives them: OBJ's `vt` lines used by the kept
  /// faces, in file order (a third number dropped, a missing v read as 0); PLY's `s t` (or
  /// `u v`, `texture_u texture_v`) and STOFF's `s t` (without colours), one per vertex. Empty
  /// when the file has none.
  std::vector<std::array<double, 2>> uvs;
  /// For each face corner (parallel to faceVertices): its texture coordinate, into `uvs`, and
  /// its normal, into `normals`; -1 where the corner has none (an OBJ `f 1 2 3`). PLY and OFF:
  /// the corner's vertex. Empty when the mesh has no `uvs` (no `normals`).
  std::vector<int> cornerUvs, cornerNormals;
  /// The template writeUserMesh writes from.
  std::shared_ptr<const UserMeshFile> file;

  std::size_t vertexCount() const { return positions.size(); }
  std::size_t faceCount() const { return faceOffsets.size() - 1; }
};

/// Reads a mesh, format by extension (.obj, .ply, .off; any case). OBJ: v, vt, vn, f, l and p
/// read (negative indices relative to the vertices defined so far), all else kept as text;
/// a `vn` used by the corners of more than one vertex (exporters share them: Blender writes
/// one for all the corners with the same normal) is split into one normal per vertex, so that
/// each turns with its own vertex: the vertex of its first corner keeps the `vn` line, each
/// other gets a copy of its numbers (comment dropped), a new `vn` line written after the
/// last `vn` line before the first element using it, and the elements whose normal indices
/// change are written anew with positive indices (every other byte kept). A file whose `vn`
/// lines each belong to one vertex is not changed;
/// `object` picks an object by its `o` name as the curve readers do (std::nullopt: the whole
/// file; "": the unnamed one, the lines before the first `o` or an `o` without a name; a name
/// given twice is refused). The object's vertices are those of its lines and those its
/// elements use; its file keeps them, its texture coordinates and normals likewise, the
/// file's `mtllib` and opening comments, and the last usemtl, s and g set before it.
/// PLY: ascii, binary_little_endian or binary_big_endian; the element `vertex` with float or
/// double x y z (and nx ny nz), `face` with a list `vertex_indices` (or `vertex_index`); any
/// other elements and properties kept. OFF: [ST][C][N]OFF text, one vertex or face a line.
/// Files are read in the axes `up` (morph/axes.h) and returned in world axes.
/// Throws io::InputError (morph::ParseError "PATH:LINE: ...") naming the file and the line,
/// vertex or face at fault: a file that is not regular or is larger than 4 GiB, a line over
/// 64 MiB, a coordinate that is not a finite double, an index out of range, counts the file
/// cannot hold, a truncated binary PLY, no vertex, an unknown or missing object.
UserMesh readUserMesh(const std::string& path, const std::optional<std::string>& object = {},
                      morph::UpAxis up = morph::UpAxis::Z);

/// Writes `mesh` to `path` with `positions` (world units, one per mesh vertex) in place of
/// its positions and `normals` (one per mesh normal; nullptr: the file's own) in place of its
/// normals, in the files' axes `up` (morph::toUpAxis); the format is the input's (the path's
/// extension must name it; writeUserMeshAs writes the others). A vertex or normal equal to the
/// input's (bit for bit, in the file's axes) keeps its text as it is; the others are written in the
/// shortest form that reads back to the same double (PLY float properties: the same float). So
/// unchanged positions give back the input byte for byte (an OBJ with shared `vn`: with the lines
/// its split adds, and the file written, read again, is written back byte for byte). Atomic
/// (io::AtomicFile): nothing is left under `path` on any failure. Throws skin::InvalidOptions for
/// counts that do not match the mesh, io::InputError naming the first vertex (or normal) that is
/// not finite (or beyond single precision for a float PLY property) before any file is made,
/// io::OutputError when the file cannot be written, io::Interrupted when `interrupter` asks to stop
/// (polled every MiB).
void writeUserMesh(const UserMesh& mesh, const std::vector<Vec3>& positions,
                   const std::vector<Vec3>* normals, const std::string& path, morph::UpAxis up,
                   const io::Interrupter* interrupter = nullptr);

/// Throws io::InputError naming `mesh.path`, `to` and the first vertex at fault when `mesh`
/// cannot be written as `to` (Obj, Ply, Off) by writeUserMeshAs: PLY and OFF hold one texture
/// coordinate and one normal a vertex, so each vertex's corners must all have the same one
/// (the same values, bit for bit), or none of them one; splitting the vertex would change
/// the vertex order every point cache relies on. OBJ carries everything; the input's own
/// format always passes.
void requireCarried(const UserMesh& mesh, io::Format to);

/// Writes `mesh` as `path`'s format (.obj, .ply or .off): the input's own through
/// writeUserMesh (the template, byte for byte at rest); another one made anew from the
/// mesh's faces (polygons as they are), `positions`, `normals` (turned; nullptr or empty:
/// the mesh's own) and texture coordinates, in the axes `up`; whatever else the input holds
/// (OBJ groups, materials, `l` and `p` elements, PLY's other properties, colours, comments)
/// is not carried. OBJ: `v`, `vt` and `vn` lines and `f v/vt/vn` with the corners' own
/// indices, shortest round-trip doubles. PLY: binary little endian, `x y z` (and `nx ny nz`)
/// floats or doubles (`precision`), `s t` floats, faces `uchar int` lists (`uint` past 255
/// corners). OFF: `OFF`, `NOFF`, `STOFF` or `STNOFF` text. PLY and OFF get normals (texture
/// coordinates) only when the mesh has them: an OBJ's when some face corner has one (no `vn`
/// used, no `vt`: none written, not zeros); a vertex no face uses then gets the texture
/// coordinate 0 0 and the normal 0 0 0. Refuses what requireCarried
/// refuses, and everything writeUserMesh refuses, before any file is made; atomic.
void writeUserMeshAs(const UserMesh& mesh, const std::vector<Vec3>& positions,
                     const std::vector<Vec3>* normals, const std::string& path, morph::UpAxis up,
                     Precision precision = Precision::Float,
                     const io::Interrupter* interrupter = nullptr);

}  // namespace skelmorph::skin
