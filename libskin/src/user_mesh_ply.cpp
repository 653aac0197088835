// PLY as a template (user_mesh.h): ascii, binary little or big endian. The header and every
// element other than `vertex` are kept as bytes; in vertex records only x y z (and nx ny nz)
// are rewritten, in the file's own types.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "skelmorph/io/error.h"
#include "skelmorph/morph/error.h"
#include "user_mesh_file.h"

namespace skelmorph::skin {
namespace {

using morph::ParseError;

enum class PlyType : std::uint8_t { None, I8, U8, I16, U16, I32, U32, F32, F64 };

PlyType plyType(std::string_view s) {
  if (s == "char" || s == "int8") return PlyType::I8;
  if (s == "uchar" || s == "uint8") return PlyType::U8;
  if (s == "short" || s == "int16") return PlyType::I16;
  if (s == "ushort" || s == "uint16") return PlyType::U16;
  if (s == "int" || s == "int32") return PlyType::I32;
  if (s == "uint" || s == "uint32") return PlyType::U32;
  if (s == "float" || s == "float32") return PlyType::F32;
  if (s == "double" || s == "float64") return PlyType::F64;
  return PlyType::None;
}

std::size_t plySize(PlyType t) {
  static constexpr std::size_t kSize[] = {0, 1, 1, 2, 2, 4, 4, 4, 8};
  return kSize[static_cast<int>(t)];
}

bool isFloat(PlyType t) {
  return t == PlyType::F32 || t == PlyType::F64;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::None, countType = PlyType::None;  // countType: a list's
  bool list() const { return countType != PlyType::None; }
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::size_t line = 0;
  std::vector<PlyProperty> properties;
  int find(const std::string& n) const {
    for (std::size_t k = 0; k < properties.size(); ++k)
      if (properties[k].name == n) return int(k);
    return -1;
  }
};

struct PlyHeader {
  bool ascii = false, bigEndian = false;
  std::vector<PlyElement> elements;
  std::size_t dataStart = 0, lines = 0;  // the header's lines
};

PlyProperty readProperty(const std::vector<std::string_view>& tok, const std::string& path,
                         std::size_t lineNo) {
  PlyProperty p;
  const bool list = tok.size() == 5 && tok[1] == "list";
  if (tok.size() != 3 && !list)
    throw ParseError(path, lineNo,
                     "expected 'property TYPE NAME' or 'property list TYPE TYPE NAME'");
  p.name = std::string(tok.back());
  p.type = plyType(tok[list ? 3 : 1]);
  if (list) p.countType = plyType(tok[2]);
  if (p.type == PlyType::None || (list && (p.countType == PlyType::None || isFloat(p.countType))))
    throw ParseError(path, lineNo, "unknown PLY property type in property '" + p.name + "'");
  return p;
}

PlyHeader readHeader(const std::string& bytes, const std::string& path) {
  PlyHeader h;
  const std::size_t start = bytes.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  LineWalker walker(bytes, path, start);
  TextLine t;
  bool format = false;
  while (walker.next(t)) {
    const std::string_view line(bytes.data() + t.begin, t.end - t.begin);
    std::vector<std::string_view> tok = lineTokens(line);
    if (t.number == 1) {
      if (tok.size() != 1 || tok[0] != "ply")
        throw ParseError(path, 1, "not a PLY file (no 'ply')");
      continue;
    }
    if (tok.empty()) continue;
    if (tok[0] == "comment" || tok[0] == "obj_info") continue;
    if (tok[0] == "end_header") {
      if (!format) throw ParseError(path, t.number, "the PLY header has no 'format' line");
      h.dataStart = t.next;
      h.lines = t.number;
      return h;
    }
    if (tok[0] == "format") {
      if (tok.size() != 3 ||
          (tok[1] != "ascii" && tok[1] != "binary_little_endian" && tok[1] != "binary_big_endian"))
        throw ParseError(path, t.number,
                         "expected 'format ascii|binary_little_endian|binary_big_endian 1.0'");
      h.ascii = tok[1] == "ascii", h.bigEndian = tok[1] == "binary_big_endian", format = true;
    } else if (tok[0] == "element") {
      long count = -1;
      if (tok.size() != 3 || !parseInteger(tok[2], count) || count < 0)
        throw ParseError(path, t.number, "expected 'element NAME COUNT'");
      h.elements.push_back({std::string(tok[1]), std::uint64_t(count), t.number, {}});
    } else if (tok[0] == "property") {
      if (h.elements.empty()) throw ParseError(path, t.number, "a 'property' before any 'element'");
      h.elements.back().properties.push_back(readProperty(tok, path, t.number));
    } else {
      throw ParseError(path, t.number, "unknown PLY header line " + quoted(line));
    }
  }
  throw io::InputError(path + ": the PLY header has no 'end_header'");
}

// The fields of the vertex element the reader takes, checked.
struct VertexFields {
  int xyz[3] = {-1, -1, -1}, n[3] = {-1, -1, -1};
  int uv[2] = {-1, -1};  // s t, u v or texture_u texture_v: any numeric type
  bool normals = false, uvs = false;
};

VertexFields vertexFields(const PlyElement& e, const std::string& path) {
  VertexFields f;
  static const char* const kNames[] = {"x", "y", "z", "nx", "ny", "nz"};
  for (int k = 0; k < 6; ++k) {
    const int at = e.find(kNames[k]);
    (k < 3 ? f.xyz[k] : f.n[k - 3]) = at;
    if (at >= 0 && (e.properties[at].list() || !isFloat(e.properties[at].type)))
      throw ParseError(path, e.line,
                       std::string("property ") + kNames[k] + " of 'vertex' is not a float or " +
                           "double; skelmorph writes positions and normals as floats or doubles");
  }
  for (const PlyProperty& p : e.properties)
    if (p.list())
      throw ParseError(path, e.line,
                       "a list property ('" + p.name + "') in 'vertex' is not supported");
  if (f.xyz[0] < 0 || f.xyz[1] < 0 || f.xyz[2] < 0)
    throw ParseError(path, e.line, "the element 'vertex' has no x, y and z");
  f.normals = f.n[0] >= 0 && f.n[1] >= 0 && f.n[2] >= 0;
  static const char* const kUv[][2] = {{"s", "t"}, {"u", "v"}, {"texture_u", "texture_v"}};
  for (const auto& names : kUv)
    if (!f.uvs && e.find(names[0]) >= 0 && e.find(names[1]) >= 0)
      f.uv[0] = e.find(names[0]), f.uv[1] = e.find(names[1]), f.uvs = true;
  return f;
}

// Reads binary values, counting what is left.
struct BinaryReader {
  const unsigned char* p;
  const unsigned char* end;
  bool bigEndian;
  bool has(std::size_t bytes) const { return std::size_t(end - p) >= bytes; }
  double number(PlyType t) {
    unsigned char b[8];
    const std::size_t n = plySize(t);
    std::memcpy(b, p, n);
    p += n;
    if (bigEndian)
      for (std::size_t k = 0; k < n / 2; ++k)
        std::swap(b[k], b[n - 1 - k]);
    auto as = [&](auto x) {
      std::memcpy(&x, b, sizeof x);
      return static_cast<double>(x);
    };
    switch (t) {
      case PlyType::I8:
        return as(std::int8_t());
      case PlyType::U8:
        return as(std::uint8_t());
      case PlyType::I16:
        return as(std::int16_t());
      case PlyType::U16:
        return as(std::uint16_t());
      case PlyType::I32:
        return as(std::int32_t());
      case PlyType::U32:
        return as(std::uint32_t());
      case PlyType::F32:
        return as(float());
      default:
        return as(double());
    }
  }
};

std::string ordinal(std::uint64_t k, std::uint64_t n) {
  return std::to_string(k) + " of " + std::to_string(n);
}

// A face's corners, checked: at least 3, each a vertex of the file. `where` names the face.
void addFace(UserMesh& m, const std::vector<double>& corners, std::uint64_t vertices,
             const std::string& where) {
  if (corners.size() < 3)
    throw io::InputError(where + " has " + std::to_string(corners.size()) +
                         " corners; a face needs 3 or more");
  for (std::size_t k = 0; k < corners.size(); ++k) {
    const double v = corners[k];
    if (!(v >= 0 && v < double(vertices)))
      throw io::InputError(where + ": corner " + std::to_string(k) + " refers to vertex " +
                           std::to_string(static_cast<long long>(v)) + ", not one of the " +
                           std::to_string(vertices) + " vertices 0 to " +
                           std::to_string(vertices - 1));
    m.faceVertices.push_back(int(v));
  }
  m.faceOffsets.push_back(m.faceVertices.size());
}

bool isFace(const PlyElement& e, int& list) {
  if (e.name != "face") return false;
  list = e.find("vertex_indices");
  if (list < 0) list = e.find("vertex_index");
  return list >= 0;
}

void readBinary(const PlyHeader& h, UserMesh& m, UserMeshFile& f) {
  const std::string& path = m.path;
  BinaryReader r{reinterpret_cast<const unsigned char*>(f.bytes.data()) + h.dataStart,
                 reinterpret_cast<const unsigned char*>(f.bytes.data()) + f.bytes.size(),
                 h.bigEndian};
  std::vector<double> corners;
  std::uint64_t nv = 0;
  for (const PlyElement& e : h.elements)
    if (e.name == "vertex") nv = e.count;
  for (const PlyElement& e : h.elements) {
    std::size_t fixed = 0;  // a record's size without its lists, which hold at least a count
    for (const PlyProperty& p : e.properties)
      fixed += p.list() ? plySize(p.countType) : plySize(p.type);
    if (fixed > 0 && e.count > std::size_t(r.end - r.p) / fixed)
      throw io::InputError(path + ": the element '" + e.name + "' announces " +
                           std::to_string(e.count) + " records of at least " +
                           std::to_string(fixed) + " bytes, more than the " +
                           std::to_string(r.end - r.p) + " bytes left in the file hold");
    int faceList = -1;
    const bool face = isFace(e, faceList);
    if (e.name == "vertex") {
      const VertexFields v = vertexFields(e, path);
      f.vertexStart = std::size_t(r.p - reinterpret_cast<const unsigned char*>(f.bytes.data()));
      f.recordSize = fixed;
      std::size_t offset = 0;
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        for (int c = 0; c < 3; ++c) {
          if (v.xyz[c] == int(k))
            f.position[c] = {-1, offset, e.properties[k].type == PlyType::F32};
          if (v.normals && v.n[c] == int(k))
            f.normal[c] = {-1, offset, e.properties[k].type == PlyType::F32};
        }
        offset += plySize(e.properties[k].type);
      }
      std::size_t uvOffset[2] = {0, 0};
      for (std::size_t k = 0, at = 0; k < e.properties.size();
           at += plySize(e.properties[k].type), ++k)
        for (int c = 0; c < 2; ++c)
          if (v.uvs && v.uv[c] == int(k)) uvOffset[c] = at;
      m.positions.resize(e.count);
      if (v.normals) m.normals.resize(e.count);
      if (v.uvs) m.uvs.resize(e.count);
      for (std::uint64_t i = 0; i < e.count; ++i) {
        const unsigned char* record = r.p;
        for (int c = 0; c < 2 && v.uvs; ++c) {
          r.p = record + uvOffset[c];
          m.uvs[i][c] = r.number(e.properties[v.uv[c]].type);
          if (!std::isfinite(m.uvs[i][c]))
            throw io::InputError(path + ": the texture coordinate of vertex " + std::to_string(i) +
                                 " is not finite");
        }
        for (int c = 0; c < 3; ++c) {
          r.p = record + f.position[c].offset;
          m.positions[i][c] = r.number(e.properties[v.xyz[c]].type);
          if (!std::isfinite(m.positions[i][c]))
            throw io::InputError(path + ": vertex " + std::to_string(i) +
                                 " has a coordinate that is not finite");
          if (v.normals) {
            r.p = record + f.normal[c].offset;
            m.normals[i][c] = r.number(e.properties[v.n[c]].type);
            if (!std::isfinite(m.normals[i][c]))
              throw io::InputError(path + ": the normal of vertex " + std::to_string(i) +
                                   " is not finite");
          }
        }
        r.p = record + fixed;
      }
      continue;
    }
    for (std::uint64_t i = 0; i < e.count; ++i) {
      corners.clear();
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const PlyProperty& p = e.properties[k];
        std::uint64_t n = 1;
        if (p.list()) {
          if (!r.has(plySize(p.countType)))
            throw io::InputError(path + ": the binary PLY ends in " + e.name + " " +
                                 ordinal(i, e.count));
          const double c = r.number(p.countType);
          if (c < 0)
            throw io::InputError(path + ": " + e.name + " " + std::to_string(i) +
                                 " has a list of negative length");
          n = std::uint64_t(c);
        }
        if (n > std::size_t(r.end - r.p) / plySize(p.type))
          throw io::InputError(path + ": the binary PLY ends in " + e.name + " " +
                               ordinal(i, e.count));
        if (face && int(k) == faceList)
          for (std::uint64_t c = 0; c < n; ++c)
            corners.push_back(r.number(p.type));
        else
          r.p += n * plySize(p.type);
      }
      if (face) addFace(m, corners, nv, path + ": face " + std::to_string(i));
    }
  }
}

void readAscii(const PlyHeader& h, UserMesh& m, UserMeshFile& f) {
  const std::string& path = m.path;
  addCopy(f, 0, h.dataStart);
  LineWalker walker(f.bytes, path, h.dataStart, h.lines + 1);
  TextLine t;
  std::uint64_t nv = 0;
  for (const PlyElement& e : h.elements)
    if (e.name == "vertex") nv = e.count;
  std::vector<double> corners;
  for (const PlyElement& e : h.elements) {
    if (e.count > f.bytes.size() - h.dataStart)
      throw io::InputError(path + ": the element '" + e.name + "' announces " +
                           std::to_string(e.count) + " records, more than the file holds");
    int faceList = -1;
    const bool face = isFace(e, faceList), vertex = e.name == "vertex";
    VertexFields v;
    if (vertex) {
      v = vertexFields(e, path);
      for (int c = 0; c < 3; ++c) {
        f.position[c] = {v.xyz[c], 0, e.properties[v.xyz[c]].type == PlyType::F32};
        if (v.normals) f.normal[c] = {v.n[c], 0, e.properties[v.n[c]].type == PlyType::F32};
      }
      f.normalsInVertexLine = v.normals;
      m.positions.resize(e.count);
      if (v.normals) m.normals.resize(e.count);
      if (v.uvs) m.uvs.resize(e.count);
    }
    for (std::uint64_t i = 0; i < e.count; ++i) {
      std::vector<std::string_view> tok;
      do {
        if (!walker.next(t))
          throw io::InputError(path + ": the PLY ends in " + e.name + " " + ordinal(i, e.count));
        tok = lineTokens(std::string_view(f.bytes.data() + t.begin, t.end - t.begin));
        if (tok.empty()) addCopy(f, t.begin, t.next);
      } while (tok.empty());
      std::size_t at = 0;
      corners.clear();
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const PlyProperty& p = e.properties[k];
        long n = 1;
        if (p.list() && (at >= tok.size() || !parseInteger(tok[at++], n) || n < 0))
          throw ParseError(path, t.number, "the list '" + p.name + "' has no length");
        if (std::size_t(n) > tok.size() - std::min(at, tok.size()))
          throw ParseError(path, t.number,
                           e.name + " " + std::to_string(i) + " has fewer values than its " +
                               std::to_string(e.properties.size()) + " properties");
        for (long c = 0; c < n; ++c, ++at) {
          double x = 0;
          bool number = parseNumber(tok[at], x);
          if (number && p.type == PlyType::F32) {  // a float property reads as a float
            x = static_cast<float>(x);
            number = std::isfinite(x);
          }
          if (face && int(k) == faceList) {
            long index = 0;
            if (!parseInteger(tok[at], index))
              throw ParseError(path, t.number,
                               "face " + std::to_string(i) + " has index " + quoted(tok[at]));
            corners.push_back(double(index));
          }
          for (int d = 0; vertex && d < 3; ++d) {
            if (int(k) != v.xyz[d] && !(v.normals && int(k) == v.n[d])) continue;
            if (!number)
              throw ParseError(path, t.number,
                               "vertex " + std::to_string(i) + " has " + p.name + " " +
                                   quoted(tok[at]) + ", not a finite number");
            (int(k) == v.xyz[d] ? m.positions[i][d] : m.normals[i][d]) = x;
          }
          for (int d = 0; vertex && v.uvs && d < 2; ++d) {
            if (int(k) != v.uv[d]) continue;
            if (!number)
              throw ParseError(path, t.number,
                               "vertex " + std::to_string(i) + " has " + p.name + " " +
                                   quoted(tok[at]) + ", not a finite number");
            m.uvs[i][d] = x;
          }
        }
      }
      if (at != tok.size())
        throw ParseError(path, t.number,
                         e.name + " " + std::to_string(i) + " has " + std::to_string(tok.size()) +
                             " values; its properties take " + std::to_string(at));
      if (face)
        addFace(m, corners, nv,
                path + ":" + std::to_string(t.number) + ": face " + std::to_string(i));
      if (vertex) {
        f.pieces.push_back({t.begin, t.end, std::uint32_t(i), FilePiece::Vertex});
        addCopy(f, t.end, t.next);
      } else {
        addCopy(f, t.begin, t.next);
      }
    }
  }
  addCopy(f, walker.at(), f.bytes.size());
}

}  // namespace

void readPlyMesh(UserMesh& m, UserMeshFile& f) {
  const PlyHeader h = readHeader(f.bytes, m.path);
  const PlyElement* vertex = nullptr;
  for (const PlyElement& e : h.elements)
    if (e.name == "vertex") {
      if (vertex) throw ParseError(m.path, e.line, "a second element 'vertex'");
      vertex = &e;
    }
  if (!vertex) throw io::InputError(m.path + ": the PLY has no element 'vertex'");
  if (vertex->count > std::uint64_t(std::numeric_limits<int>::max()))
    throw ParseError(m.path, vertex->line, "more vertices than a 32-bit index holds");
  for (const PlyElement& e : h.elements) {
    int list = -1;
    if (e.name == "face" && !isFace(e, list))
      throw ParseError(m.path, e.line, "the element 'face' has no list 'vertex_indices'");
    if (e.name == "face" && isFloat(e.properties[list].type))
      throw ParseError(m.path, e.line, "the face indices are not integers");
  }
  f.binary = !h.ascii;
  f.bigEndian = h.bigEndian;
  if (h.ascii)
    readAscii(h, m, f);
  else
    readBinary(h, m, f);
  m.normalVertex.resize(m.normals.size());
  for (std::size_t v = 0; v < m.normals.size(); ++v)
    m.normalVertex[v] = int(v);
  perVertexCorners(m);
}

}  // namespace skelmorph::skin
