// The user mesh's shared reading helpers, the reader's entry and the writer (user_mesh.h).
#include "skelmorph/skin/user_mesh.h"

#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>

#include "skelmorph/io/atomic_file.h"
#include "skelmorph/io/error.h"
#include "skelmorph/io/format.h"
#include "skelmorph/io/input.h"
#include "skelmorph/io/text.h"
#include "skelmorph/morph/error.h"
#include "skelmorph/skin/error.h"
#include "user_mesh_file.h"

namespace skelmorph::skin {

bool LineWalker::next(TextLine& line) {
  if (at_ >= bytes_.size()) return false;
  const char* base = bytes_.data();
  const void* nl = std::memchr(base + at_, '\n', bytes_.size() - at_);
  const std::size_t stop =
      nl ? static_cast<std::size_t>(static_cast<const char*>(nl) - base) : bytes_.size();
  if (stop - at_ > kMaxUserMeshLine)
    throw morph::ParseError(path_, number_,
                            "line is longer than " + std::to_string(kMaxUserMeshLine >> 20) +
                                " MiB; is this a mesh file?");
  line.begin = at_;
  line.end = stop;
  if (line.end > line.begin && bytes_[line.end - 1] == '\r') --line.end;  // CRLF
  line.next = nl ? stop + 1 : stop;
  line.number = number_++;
  at_ = line.next;
  return true;
}

std::string_view withoutComment(std::string_view line) {
  const std::size_t hash = line.find('#');
  return hash == std::string_view::npos ? line : line.substr(0, hash);
}

std::vector<std::string_view> lineTokens(std::string_view line) {
  line = withoutComment(line);
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && isBlank(line[i]))
      ++i;
    const std::size_t start = i;
    while (i < line.size() && !isBlank(line[i]))
      ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

bool parseNumber(std::string_view token, double& value) {
  if (!token.empty() && token.front() == '+') {
    token.remove_prefix(1);
    if (!token.empty() && (token.front() == '-' || token.front() == '+')) return false;
  }
  const char* end = token.data() + token.size();
  const auto r = std::from_chars(token.data(), end, value);  // 1e400: out of range
  return r.ec == std::errc() && r.ptr == end && std::isfinite(value);
}

bool parseInteger(std::string_view token, long& value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  const char* end = token.data() + token.size();
  const auto r = std::from_chars(token.data(), end, value);
  return r.ec == std::errc() && r.ptr == end && !token.empty();
}

void addCopy(UserMeshFile& f, std::size_t begin, std::size_t end) {
  if (begin >= end) return;
  if (!f.pieces.empty() && f.pieces.back().kind == FilePiece::Copy && f.pieces.back().end == begin)
    f.pieces.back().end = end;
  else
    f.pieces.push_back({begin, end, 0, FilePiece::Copy});
}

void perVertexCorners(UserMesh& m) {
  if (!m.uvs.empty()) m.cornerUvs = m.faceVertices;
  if (!m.normals.empty()) m.cornerNormals = m.faceVertices;
}

namespace {

template <std::size_t... I>
io::Format requireOneOf(const std::string& path, const std::string& what,
                        std::index_sequence<I...>) {
  return io::requireFormat(path, {kUserMeshFormats[I].value...}, what);
}

}  // namespace

io::Format requireUserMeshFormat(const std::string& path, const std::string& what) {
  return requireOneOf(path, what, std::make_index_sequence<kUserMeshFormats.size()>());
}

UserMesh readUserMesh(const std::string& path, const std::optional<std::string>& object,
                      morph::UpAxis up) {
  const io::Format format = requireUserMeshFormat(path, "mesh");
  if (format != io::Format::Obj && object)
    throw io::InputError(path + ": a ." + io::extension(format) + " file holds one mesh; object '" +
                         *object + "' applies to .obj files only");
  auto file = std::make_shared<UserMeshFile>();
  file->bytes = io::readFile(path, kMaxUserMeshBytes, "mesh");
  UserMesh m;
  m.path = path;
  m.format = format;
  m.up = up;
  m.object = object.value_or("");
  if (format == io::Format::Obj) readObjMesh(m, *file, object);
  if (format == io::Format::Ply) readPlyMesh(m, *file);
  if (format == io::Format::Off) readOffMesh(m, *file);
  if (m.positions.empty()) throw io::InputError(path + ": holds no vertex; nothing to deform");
  // The readers give the file's values: kept for the writer, turned into world axes here.
  file->filePositions = m.positions;
  file->fileNormals = m.normals;
  for (Vec3& p : m.positions)
    p = fromUpAxis(p, up);
  for (Vec3& n : m.normals)
    n = fromUpAxis(n, up);
  m.file = std::move(file);
  return m;
}

namespace {

bool sameBits(const Vec3& a, const Vec3& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * 3) == 0;
}

std::string text(const Vec3& p) {
  return "(" + io::number(p.x(), 17) + ", " + io::number(p.y(), 17) + ", " + io::number(p.z(), 17) +
         ")";
}

// A number as the file's slot takes it: the shortest text that reads back the same.
char* putNumber(char* out, double v, bool single) {
  return single ? std::to_chars(out, out + 64, static_cast<float>(v)).ptr
                : std::to_chars(out, out + 64, v).ptr;
}

// The line [begin, end) with the tokens of `slots` replaced by `values` (the blanks between
// tokens and everything after the last as they are).
void rewriteLine(io::AtomicFile& out, const std::string& bytes, std::size_t begin, std::size_t end,
                 const std::array<FileSlot, 3>* slots[2], const Vec3* values[2]) {
  const std::string_view line(bytes.data() + begin, end - begin);
  const std::size_t stop = withoutComment(line).size();
  std::size_t i = 0, copied = 0;
  int token = 0;
  char buf[64];
  while (i < stop) {
    while (i < stop && isBlank(line[i]))
      ++i;
    const std::size_t start = i;
    while (i < stop && !isBlank(line[i]))
      ++i;
    if (i == start) break;
    for (int s = 0; s < 2; ++s)
      for (int k = 0; s < 2 && slots[s] && k < 3; ++k)
        if ((*slots[s])[k].token == token) {
          out.write(line.data() + copied, start - copied);
          out.write(buf, std::size_t(putNumber(buf, (*values[s])[k], (*slots[s])[k].single) - buf));
          copied = i;
        }
    ++token;
  }
  out.write(line.data() + copied, line.size() - copied);
}

void writeText(io::AtomicFile& out, const UserMeshFile& f, const std::vector<Vec3>& p,
               const std::vector<Vec3>* n) {
  for (const FilePiece& piece : f.pieces) {
    const std::size_t i = piece.index;
    if (piece.kind == FilePiece::Copy) {
      out.write(f.bytes.data() + piece.begin, piece.end - piece.begin);
    } else if (piece.kind == FilePiece::Text) {
      out.write(f.texts[i]);
    } else if (piece.kind == FilePiece::Vertex) {
      const bool withNormal = f.normalsInVertexLine && n;
      const bool same = sameBits(p[i], f.filePositions[i]) &&
                        (!withNormal || sameBits((*n)[i], f.fileNormals[i]));
      const std::array<FileSlot, 3>* slots[2] = {&f.position, withNormal ? &f.normal : nullptr};
      const Vec3* values[2] = {&p[i], withNormal ? &(*n)[i] : nullptr};
      if (same)
        out.write(f.bytes.data() + piece.begin, piece.end - piece.begin);
      else
        rewriteLine(out, f.bytes, piece.begin, piece.end, slots, values);
    } else {  // an OBJ vn line
      const std::array<FileSlot, 3>* slots[2] = {&f.normal, nullptr};
      const Vec3* values[2] = {n ? &(*n)[i] : nullptr, nullptr};
      if (!n || sameBits((*n)[i], f.fileNormals[i]))
        out.write(f.bytes.data() + piece.begin, piece.end - piece.begin);
      else
        rewriteLine(out, f.bytes, piece.begin, piece.end, slots, values);
    }
  }
}

template <class T>
void putField(char* at, double v, bool bigEndian) {
  const T x = static_cast<T>(v);
  unsigned char b[sizeof(T)];
  std::memcpy(b, &x, sizeof x);
  if (bigEndian)
    for (std::size_t k = 0; k < sizeof(T) / 2; ++k)
      std::swap(b[k], b[sizeof(T) - 1 - k]);
  std::memcpy(at, b, sizeof b);
}

// Binary PLY: the bytes before the vertex records, the records with the changed vertices'
// fields replaced (in blocks), the bytes after.
void writeBinaryPly(io::AtomicFile& out, const UserMeshFile& f, const std::vector<Vec3>& p,
                    const std::vector<Vec3>* n) {
  out.write(f.bytes.data(), f.vertexStart);
  const std::size_t nv = p.size(), size = f.recordSize;
  constexpr std::size_t kBlock = 1 << 14;
  std::vector<char> block(std::min(nv, kBlock) * size);
  for (std::size_t b = 0; b < nv; b += kBlock) {
    const std::size_t e = std::min(nv, b + kBlock);
    std::memcpy(block.data(), f.bytes.data() + f.vertexStart + b * size, (e - b) * size);
    for (std::size_t v = b; v < e; ++v) {
      char* record = block.data() + (v - b) * size;
      auto put = [&](const std::array<FileSlot, 3>& slots, const Vec3& x) {
        for (int k = 0; k < 3; ++k)
          if (slots[k].single)
            putField<float>(record + slots[k].offset, x[k], f.bigEndian);
          else
            putField<double>(record + slots[k].offset, x[k], f.bigEndian);
      };
      if (!sameBits(p[v], f.filePositions[v])) put(f.position, p[v]);
      if (n && !sameBits((*n)[v], f.fileNormals[v])) put(f.normal, (*n)[v]);
    }
    out.write(block.data(), (e - b) * size);
  }
  const std::size_t after = f.vertexStart + nv * size;
  out.write(f.bytes.data() + after, f.bytes.size() - after);
}

}  // namespace

// The values to write, in the file's axes, checked before any file is made: finite, and
// within single precision where the file stores floats.
std::vector<Vec3> fileValues(const std::vector<Vec3>& world, morph::UpAxis up,
                             const std::array<FileSlot, 3>& slots, const std::string& path,
                             const char* what) {
  std::vector<Vec3> out(world.size());
  constexpr double kFloat = std::numeric_limits<float>::max();
  for (std::size_t i = 0; i < world.size(); ++i) {
    out[i] = morph::toUpAxis(world[i], up);
    for (int k = 0; k < 3; ++k) {
      const double v = out[i][k];
      if (!std::isfinite(v))
        throw io::InputError(path + ": " + what + " " + std::to_string(i) + " is not finite " +
                             text(world[i]) + "; nothing is written");
      if (slots[k].single && std::abs(v) > kFloat)
        throw io::InputError(path + ": " + what + " " + std::to_string(i) + " " + text(world[i]) +
                             " is beyond single precision, which the file's float property "
                             "holds; nothing is written");
    }
  }
  return out;
}

void checkCounts(const UserMesh& mesh, const std::vector<Vec3>& positions,
                 const std::vector<Vec3>* normals, const std::string& path) {
  if (positions.size() != mesh.positions.size())
    throw InvalidOptions(path + ": " + std::to_string(positions.size()) + " positions given for " +
                         mesh.path + "'s " + std::to_string(mesh.positions.size()) + " vertices");
  if (normals && normals->size() != mesh.normals.size())
    throw InvalidOptions(path + ": " + std::to_string(normals->size()) + " normals given for " +
                         mesh.path + "'s " + std::to_string(mesh.normals.size()));
}

void writeUserMesh(const UserMesh& mesh, const std::vector<Vec3>& positions,
                   const std::vector<Vec3>* normals, const std::string& path, morph::UpAxis up,
                   const io::Interrupter* interrupter) {
  if (!mesh.file) throw InvalidOptions(path + ": the mesh was not read from a file");
  const UserMeshFile& f = *mesh.file;
  checkCounts(mesh, positions, normals, path);
  const io::Format format = requireUserMeshFormat(path, "mesh");
  if (format != mesh.format)
    throw io::InputError(path + ": a mesh read from " + mesh.path + " is written as ." +
                         io::extension(mesh.format) + ", its own format");
  if (normals && normals->empty()) normals = nullptr;  // a mesh without normals
  const std::vector<Vec3> p = fileValues(positions, up, f.position, path, "vertex");
  std::vector<Vec3> n;
  if (normals) n = fileValues(*normals, up, f.normal, path, "normal");
  io::AtomicFile out(path, interrupter);
  if (f.binary)
    writeBinaryPly(out, f, p, normals ? &n : nullptr);
  else
    writeText(out, f, p, normals ? &n : nullptr);
  out.commit();
}

}  // namespace skelmorph::skin
