// The template of a user mesh (user_mesh.h): the file's bytes and where its vertices and
// normals lie in them, made by the readers of user_mesh_{obj,ply,off}.cpp and written back
// by user_mesh.cpp. Not installed.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "skelmorph/io/text.h"
#include "skelmorph/skin/user_mesh.h"

namespace skelmorph::skin {

/// One piece of a text file written back, in order: bytes copied from the file, a line of a
/// vertex (or an OBJ `vn`) whose numbers are rewritten when they changed, or a line made anew
/// (an OBJ face renumbered for a picked object).
struct FilePiece {
  enum Kind : std::uint8_t { Copy, Vertex, Normal, Text };
  std::size_t begin = 0, end = 0;  ///< Copy, Vertex, Normal: bytes [begin, end) of the file
  std::uint32_t index = 0;         ///< Vertex, Normal: which one; Text: into UserMeshFile::texts
  Kind kind = Copy;
};

/// A number of a record that the writer replaces: a text line's token (by its place among
/// the line's blank-separated tokens) or a binary PLY record's field (by its byte offset).
struct FileSlot {
  int token = -1;          ///< text: the token's place in the line
  std::size_t offset = 0;  ///< binary: the byte offset in the record
  bool single = false;     ///< a float property (PLY): written and checked as a float
};

class UserMeshFile {
 public:
  std::string bytes;  ///< the whole file as read
  // Text formats (OBJ, OFF, ascii PLY): the pieces, in file order.
  std::vector<FilePiece> pieces;
  std::vector<std::string> texts;
  std::array<FileSlot, 3> position, normal;  ///< where x y z and nx ny nz are
  bool normalsInVertexLine = false;          ///< PLY and NOFF; OBJ's are `vn` lines
  // Binary PLY: the vertex records, fixed size, from vertexStart on.
  bool binary = false, bigEndian = false;
  std::size_t vertexStart = 0, recordSize = 0;
  /// The values as read, in the file's axes: a vertex or normal equal to them is kept.
  std::vector<Vec3> filePositions, fileNormals;
};

// ---- Shared by the readers ----

/// The largest file read, and the longest line of a text file.
inline constexpr std::size_t kMaxUserMeshBytes = std::size_t(1) << 32;
inline constexpr std::size_t kMaxUserMeshLine = std::size_t(64) << 20;

/// A line of a text file: [begin, end) its content (no '\r' or '\n'), next the next line's
/// first byte.
struct TextLine {
  std::size_t begin = 0, end = 0, next = 0, number = 0;
};

/// Walks the lines of `bytes` from `from`; refuses a line over kMaxUserMeshLine with its
/// number. A UTF-8 byte order mark at byte 0 is skipped by the callers (start at 3).
class LineWalker {
 public:
  LineWalker(const std::string& bytes, const std::string& path, std::size_t from,
             std::size_t firstNumber = 1)
      : bytes_(bytes), path_(path), at_(from), number_(firstNumber) {}
  bool next(TextLine& line);
  std::size_t at() const { return at_; }

 private:
  const std::string& bytes_;
  const std::string& path_;
  std::size_t at_, number_;
};

/// The characters that separate tokens in a line (a '\r' inside a line too).
inline bool isBlank(char c) {
  return c == ' ' || c == '\t' || c == '\r';
}

/// The blank-separated tokens of a line's content up to a '#' (none: an empty line).
std::vector<std::string_view> lineTokens(std::string_view line);
/// A line's content up to a '#'.
std::string_view withoutComment(std::string_view line);

/// A double as the readers take one: '+' allowed, finite only. False when it is not one.
bool parseNumber(std::string_view token, double& value);
/// An integer token; false when it is not one or does not fit a long.
bool parseInteger(std::string_view token, long& value);
/// A token quoted for a message (io::quoted: at most 60 characters, control characters '?').
using io::quoted;

/// The world point of a file's point read in the axes `up` (the inverse of toUpAxis).
inline Vec3 fromUpAxis(const Vec3& p, morph::UpAxis up) {
  return up == morph::UpAxis::Z ? p : Vec3(p.x(), -p.z(), p.y());
}

/// The readers: fill `m` (path, format and up set) and its template `f`.
void readObjMesh(UserMesh& m, UserMeshFile& f, const std::optional<std::string>& object);
void readPlyMesh(UserMesh& m, UserMeshFile& f);
void readOffMesh(UserMesh& m, UserMeshFile& f);

/// PLY and OFF: each corner's texture coordinate and normal are its vertex's (cornerUvs and
/// cornerNormals set from faceVertices when the mesh has them).
void perVertexCorners(UserMesh& m);

/// The values to write, in the file's axes `up`, checked before any file is made: finite, and
/// within single precision where `slots` store floats; io::InputError naming PATH and the
/// first `what` (vertex, normal) at fault.
std::vector<Vec3> fileValues(const std::vector<Vec3>& world, morph::UpAxis up,
                             const std::array<FileSlot, 3>& slots, const std::string& path,
                             const char* what);

/// skin::InvalidOptions unless `positions` (and `normals`) have the mesh's counts.
void checkCounts(const UserMesh& mesh, const std::vector<Vec3>& positions,
                 const std::vector<Vec3>* normals, const std::string& path);

/// Appends a Copy piece, merged with the last when they touch.
void addCopy(UserMeshFile& f, std::size_t begin, std::size_t end);

}  // namespace skelmorph::skin
