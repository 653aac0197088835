#include "skelmorph/preview/mesh_read.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <istream>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include "skelmorph/io/error.h"
#include "skelmorph/io/format.h"
#include "skelmorph/io/input.h"
#include "skelmorph/skin/mesh_io.h"

namespace skelmorph::preview {
namespace {

struct Traits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3f;
  using TexCoord2D = OpenMesh::Vec2f;
  VertexAttributes(OpenMesh::Attributes::Normal | OpenMesh::Attributes::TexCoord2D);
  HalfedgeAttributes(OpenMesh::Attributes::TexCoord2D | OpenMesh::Attributes::PrevHalfedge);
};
using OMesh = OpenMesh::TriMesh_ArrayKernelT<Traits>;

// OpenMesh's importer with every handle a reader gives it checked: the OBJ reader passes the
// vertex of a face corner (`f 9/1/1` in a file of 3 vertices, or `f 0/1`) to set_texcoord and
// set_normal without checking that the vertex exists, a write outside the property arrays
// (the fuzzer's second find). reserve() is ignored: the readers call it with the counts the
// file announces, before reading what it holds.
class CheckedImporter : public OpenMesh::IO::ImporterT<OMesh> {
  using Base = OpenMesh::IO::ImporterT<OMesh>;
  using VH = OpenMesh::VertexHandle;
  using HH = OpenMesh::HalfedgeHandle;
  using EH = OpenMesh::EdgeHandle;
  using FH = OpenMesh::FaceHandle;
  using Status = OpenMesh::Attributes::StatusInfo;
  using V2f = OpenMesh::Vec2f;
  using V3f = OpenMesh::Vec3f;
  using V3d = OpenMesh::Vec3d;
  using V4f = OpenMesh::Vec4f;
  using V3uc = OpenMesh::Vec3uc;
  using V4uc = OpenMesh::Vec4uc;

 public:
  explicit CheckedImporter(OMesh& mesh) : Base(mesh), mesh_(mesh) {}

  void set_point(VH h, const V3f& p) override {
    if (ok(h)) Base::set_point(h, p);
  }
  void set_halfedge(VH h, HH he) override {
    if (ok(h) && ok(he)) Base::set_halfedge(h, he);
  }
  void set_normal(VH h, const V3f& n) override {
    if (ok(h)) Base::set_normal(h, n);
  }
  void set_normal(VH h, const V3d& n) override {
    if (ok(h)) Base::set_normal(h, n);
  }
  void set_color(VH h, const V3uc& c) override {
    if (ok(h)) Base::set_color(h, c);
  }
  void set_color(VH h, const V4uc& c) override {
    if (ok(h)) Base::set_color(h, c);
  }
  void set_color(VH h, const V3f& c) override {
    if (ok(h)) Base::set_color(h, c);
  }
  void set_color(VH h, const V4f& c) override {
    if (ok(h)) Base::set_color(h, c);
  }
  void set_texcoord(VH h, const V2f& t) override {
    if (ok(h)) Base::set_texcoord(h, t);
  }
  void set_texcoord(VH h, const V3f& t) override {
    if (ok(h)) Base::set_texcoord(h, t);
  }
  void set_status(VH h, const Status& s) override {
    if (ok(h)) Base::set_status(h, s);
  }
  void set_next(HH h, HH next) override {
    if (ok(h) && ok(next)) Base::set_next(h, next);
  }
  void set_face(HH h, FH f) override {
    if (ok(h) && ok(f)) Base::set_face(h, f);
  }
  void set_texcoord(HH h, const V2f& t) override {
    if (ok(h)) Base::set_texcoord(h, t);
  }
  void set_texcoord(HH h, const V3f& t) override {
    if (ok(h)) Base::set_texcoord(h, t);
  }
  void set_status(HH h, const Status& s) override {
    if (ok(h)) Base::set_status(h, s);
  }
  void set_color(EH h, const V3uc& c) override {
    if (ok(h)) Base::set_color(h, c);
  }
  void set_color(EH h, const V4uc& c) override {
    if (ok(h)) Base::set_color(h, c);
  }
  void set_color(EH h, const V3f& c) override {
    if (ok(h)) Base::set_color(h, c);
  }
  void set_color(EH h, const V4f& c) override {
    if (ok(h)) Base::set_color(h, c);
  }
  void set_status(EH h, const Status& s) override {
    if (ok(h)) Base::set_status(h, s);
  }
  void set_normal(FH h, const V3f& n) override {
    if (ok(h)) Base::set_normal(h, n);
  }
  void set_normal(FH h, const V3d& n) override {
    if (ok(h)) Base::set_normal(h, n);
  }
  void set_color(FH h, const V3uc& c) override {
    if (ok(h)) Base::set_color(h, c);
  }
  void set_color(FH h, const V4uc& c) override {
    if (ok(h)) Base::set_color(h, c);
  }
  void set_color(FH h, const V3f& c) override {
    if (ok(h)) Base::set_color(h, c);
  }
  void set_color(FH h, const V4f& c) override {
    if (ok(h)) Base::set_color(h, c);
  }
  void set_status(FH h, const Status& s) override {
    if (ok(h)) Base::set_status(h, s);
  }
  void set_face_texindex(FH h, int id) override {
    if (ok(h)) Base::set_face_texindex(h, id);
  }
  void add_face_texcoords(FH f, VH v, const std::vector<V2f>& t) override {
    if (ok(f) && ok(v)) Base::add_face_texcoords(f, v, t);
  }
  void add_face_texcoords(FH f, VH v, const std::vector<V3f>& t) override {
    if (ok(f) && ok(v)) Base::add_face_texcoords(f, v, t);
  }
  void reserve(unsigned int, unsigned int, unsigned int) override {}

 private:
  template <class Handle>
  bool ok(Handle h) const {
    return mesh_.is_valid_handle(h);
  }
  OMesh& mesh_;
};

// OpenMesh's readers are process-wide singletons with per-call state (file names,
// options): concurrent reads race on them. Every OpenMesh IO call holds this lock.
std::mutex& openMeshIo() {
  static std::mutex m;
  return m;
}

// OpenMesh reports through its own log streams; the library never prints.
void quietOpenMesh() {
  std::lock_guard<std::mutex> lock(openMeshIo());
  omerr().disable();
  omlog().disable();
  omout().disable();
}

// ---- What OpenMesh's readers would do with the file, checked before they see it ----
//
// OpenMesh's OFF and PLY readers believe the counts a file announces (vertices, faces, the
// vertices of one face) and go on looping on a stream that has failed or ended: a 40-byte OFF
// announcing 4e9 faces, or one face of 900 million vertices (a 1.7 KB file: 3 GB and more
// than 20 s, the fuzzer's first find), reserves or loops for billions of entries; a PLY
// header cut before end_header loops for ever. So the file is first read here with the very
// stream operations the reader will use, in the same order, and refused where the reader
// would fail to parse a field, run past the end, or loop or allocate for more entries than
// the file has bytes; the reader then runs on a file it reads to the end. The OBJ reader
// opens and reads whole the file an `mtllib` line names: it must be a regular file (not a
// FIFO, not /dev/zero).

[[noreturn]] void refuse(const std::string& path, const std::string& what) {
  throw io::InputError(path + ": " + what);
}

std::string str(std::uintmax_t n) {
  return std::to_string(n);
}

// OFF: "[ST][C][N]OFF [BINARY]", the counts "V F E", V vertex lines, F faces "n i1 .. in".
void checkOff(const std::string& path, std::uintmax_t size) {
  io::InputFile file(path, "mesh");
  std::istream& in = file.stream();
  std::string header;
  std::getline(in, header);
  auto has = [&](std::size_t at, const std::string& word) {
    return at <= header.size() && header.compare(at, word.size(), word) == 0;
  };
  std::size_t p = 0;
  const bool texcoord = has(0, "ST");
  if (texcoord) p += 2;
  const bool color = p < header.size() && header[p] == 'C';
  if (color) ++p;
  const bool normal = p < header.size() && header[p] == 'N';
  if (normal) ++p;
  if (!has(p, "OFF")) return;  // 4OFF, nOFF or no OFF: OpenMesh refuses it
  const bool binary = has(p + 4, "BINARY");
  const std::string what = binary ? "binary OFF" : "OFF";
  auto checkCounts = [&](std::uintmax_t v, std::uintmax_t f) {
    if (v > size || f > size)
      refuse(path, "the " + what + " header announces " + str(v) + " vertices and " + str(f) +
                       " faces, more than a file of " + str(size) + " bytes holds");
  };
  if (binary) {
    // Little-endian 32-bit counts and indices, 32-bit floats; the colour rules of OpenMesh's
    // binary reader vary between its versions, so a binary COFF is not read.
    if (color) refuse(path, "a binary OFF with colours (COFF BINARY) is not supported");
    auto u32 = [&](std::uint32_t& v) {
      unsigned char b[4];
      if (!in.read(reinterpret_cast<char*>(b), 4)) return false;
      v = std::uint32_t(b[0]) | std::uint32_t(b[1]) << 8 | std::uint32_t(b[2]) << 16 |
          std::uint32_t(b[3]) << 24;
      return true;
    };
    std::uint32_t nV = 0, nF = 0, nE = 0;
    if (!u32(nV) || !u32(nF) || !u32(nE)) refuse(path, "the binary OFF header is cut short");
    checkCounts(nV, nF);
    // The position is counted here, not asked of the stream (a system call each time).
    std::uintmax_t at = header.size() + 1 + 12;
    const std::uintmax_t vertexBytes = 12 + (normal ? 12 : 0) + (texcoord ? 8 : 0);
    if (std::uintmax_t(nV) * vertexBytes > size - std::min(at, size))
      refuse(path, "the binary OFF ends before its " + str(nV) + " vertices");
    in.ignore(std::streamsize(std::uintmax_t(nV) * vertexBytes));
    at += std::uintmax_t(nV) * vertexBytes;
    for (std::uint32_t f = 0; f < nF; ++f) {
      std::uint32_t n = 0;
      if (!u32(n) || at + 4 + std::uintmax_t(n) * 4 > size)
        refuse(path, "the binary OFF ends in face " + str(f + 1) + " of " + str(nF));
      in.ignore(std::streamsize(std::uintmax_t(n) * 4));
      at += 4 + std::uintmax_t(n) * 4;
    }
    return;
  }
  // Text: OpenMesh reads with operator>> into unsigned ints and floats, and takes the rest of
  // each vertex line (colours, texture coordinates) and, in a COFF, of each face line apart.
  unsigned nV = 0, nF = 0, nE = 0;
  in >> nV >> nF >> nE;
  if (in.fail()) refuse(path, "the OFF header has no vertex, face and edge counts");
  checkCounts(nV, nF);
  float x = 0;
  std::string rest;
  unsigned v = 0;
  for (; v < nV && !in.eof(); ++v) {
    for (int k = 0; k < (normal ? 6 : 3); ++k)
      in >> x;
    if (in.fail())
      refuse(path, "OFF vertex " + str(v + 1) + " of " + str(nV) + " is not " +
                       (normal ? "6" : "3") + " numbers in single precision range");
    std::getline(in, rest);
  }
  if (v < nV) refuse(path, "the OFF ends after vertex " + str(v) + " of " + str(nV));
  for (unsigned f = 0; f < nF; ++f) {
    unsigned n = 0, index = 0;
    in >> n;
    if (in.fail())
      refuse(path, "OFF face " + str(f + 1) + " of " + str(nF) +
                       " has no vertex count (the file ends or holds something else)");
    if (n > size)
      refuse(path, "OFF face " + str(f + 1) + " announces " + str(n) +
                       " vertices, more than the file has bytes");
    for (unsigned k = 0; k < n && in; ++k)
      in >> index;
    if (in.fail()) refuse(path, "OFF face " + str(f + 1) + ": its vertex indices do not parse");
    if (color) std::getline(in, rest);
  }
}

// PLY, as OpenMesh reads it.
enum class PlyType { None, I8, U8, I16, U16, I32, U32, F32, F64 };
enum class PlyRole { Float, Color, Indices, FaceTexcoords, TexNumber, Skip };

PlyType plyType(const std::string& s) {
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

std::uintmax_t plySize(PlyType t) {
  switch (t) {
    case PlyType::I8:
    case PlyType::U8:
      return 1;
    case PlyType::I16:
    case PlyType::U16:
      return 2;
    case PlyType::I32:
    case PlyType::U32:
    case PlyType::F32:
      return 4;
    case PlyType::F64:
      return 8;
    default:
      return 0;
  }
}

bool plyInteger(PlyType t) {
  return t != PlyType::None && t != PlyType::F32 && t != PlyType::F64;
}

struct PlyProperty {
  std::string name;
  PlyRole role = PlyRole::Skip;
  PlyType type = PlyType::None, countType = PlyType::None;
  bool list = false;
};

struct PlyElement {
  std::string name;
  unsigned count = 0;
  std::vector<PlyProperty> properties;
};

// The most properties an element may have (a Gaussian-splat PLY has 62 a vertex): with a
// binary property that reads no bytes, the work is entries times properties.
constexpr std::size_t kMaxPlyProperties = 1024;

struct PlyHeader {
  bool binary = false, bigEndian = false;
  std::vector<PlyElement> elements;
  std::streamoff endHeader = 0;  // where the keyword end_header starts
};

// A property line's type, name and role as OpenMesh reads them (after "property"); false when
// OpenMesh refuses the file.
bool readPlyProperty(std::istream& in, PlyElement& e, PlyProperty& p,
                     const std::function<void()>& headerEnds) {
  std::string first;
  in >> first;
  if (first == "list") {
    std::string countType, entryType;
    in >> countType >> entryType >> p.name;
    if (in.fail()) headerEnds();
    if (countType != "uint8" && countType != "uint16" && countType != "uchar" && countType != "int")
      return false;  // OpenMesh refuses list counts of other types
    p.list = true;
    p.countType = plyType(countType);
    p.type = plyType(entryType);
    if (e.name == "face" && (p.name == "vertex_index" || p.name == "vertex_indices")) {
      p.role = PlyRole::Indices;
      e.properties.clear();  // OpenMesh drops face properties declared before them
    } else if (e.name == "face" && p.name == "texcoord") {
      p.role = PlyRole::FaceTexcoords;
    }
    return true;
  }
  std::string second;
  in >> second;
  if (in.fail()) headerEnds();
  p.type = plyType(first) != PlyType::None ? plyType(first) : plyType(second);
  p.name = plyType(first) != PlyType::None    ? second
           : plyType(second) != PlyType::None ? first
                                              : "Unsupported";
  const std::string& n = p.name;
  if (p.type == PlyType::None) {
    p.role = PlyRole::Skip;
  } else if (e.name == "vertex") {
    if (n == "x" || n == "y" || n == "z" || n == "nx" || n == "ny" || n == "nz" || n == "u" ||
        n == "s" || n == "v" || n == "t")
      p.role = PlyRole::Float;
    else if (n == "red" || n == "green" || n == "blue" || n == "alpha" || n == "diffuse_red" ||
             n == "diffuse_green" || n == "diffuse_blue")
      p.role = PlyRole::Color;
  } else if (e.name == "face") {
    if (n == "red" || n == "green" || n == "blue" || n == "alpha") p.role = PlyRole::Color;
    if (n == "texnumber") p.role = PlyRole::TexNumber;
  }
  return true;
}

// The properties OpenMesh cannot read in the header's format, refused by name.
void checkPlyProperty(const std::string& path, const PlyElement& e, const PlyProperty& p,
                      bool binary) {
  if (binary && p.type == PlyType::None)
    refuse(path, "PLY property '" + p.name + "' of element '" + e.name +
                     "' has a type OpenMesh cannot skip in a binary file");
  if (binary && p.role == PlyRole::Indices && !plyInteger(p.type))
    refuse(path,
           "PLY face vertex indices of a floating-point type: OpenMesh reads no bytes "
           "of them in a binary file");
  if (p.list && p.role != PlyRole::Indices && p.role != PlyRole::FaceTexcoords)
    refuse(path, "PLY list property '" + p.name + "' of element '" + e.name +
                     "': OpenMesh reads only a face's vertex_indices and texcoord lists");
}

// The header as OpenMesh's reader parses it (word by word); nothing when OpenMesh refuses it.
std::optional<PlyHeader> readPlyHeader(std::istream& in, const std::string& path,
                                       std::uintmax_t size) {
  std::string line;
  std::getline(in, line);
  // Trimmed as OpenMesh trims it (std::isspace: "ply\v" is a PLY to it; the fuzzer's case).
  const char* const space = " \t\r\n\v\f";
  const std::size_t a = line.find_first_not_of(space), b = line.find_last_not_of(space);
  line = a == std::string::npos ? "" : line.substr(a, b - a + 1);
  if (line != "ply" && line != "PLY") return std::nullopt;  // OpenMesh refuses it
  std::string keyword, fileType;
  float version = 0;
  in >> keyword >> fileType >> version;
  PlyHeader header;
  header.binary = fileType != "ascii";
  if (fileType != "ascii" && fileType != "binary_little_endian" && fileType != "binary_big_endian")
    return std::nullopt;  // OpenMesh refuses it
  header.bigEndian = fileType == "binary_big_endian";
  const std::function<void()> headerEnds = [&] {
    refuse(path, "the PLY header ends before end_header (or a field of it does not parse)");
  };
  if (in.fail()) headerEnds();
  std::vector<PlyElement>& elements = header.elements;
  header.endHeader = in.tellg();
  in >> keyword;
  while (keyword != "end_header") {
    if (in.fail()) headerEnds();
    if (keyword == "comment") {
      std::getline(in, line);
    } else if (keyword == "element") {
      PlyElement e;
      in >> e.name >> e.count;
      if (in.fail()) headerEnds();
      if (e.count > size)
        refuse(path, "PLY element '" + e.name + "' announces " + str(e.count) +
                         " entries, more than a file of " + str(size) + " bytes holds");
      for (const PlyElement& seen : elements)
        if (seen.name == e.name && (e.name == "vertex" || e.name == "face"))
          refuse(path, "the PLY header has two '" + e.name + "' elements");
      elements.push_back(e);
    } else if (keyword == "property") {
      if (elements.empty()) refuse(path, "a PLY property comes before any element");
      PlyElement& e = elements.back();
      PlyProperty p;
      if (!readPlyProperty(in, e, p, headerEnds)) return std::nullopt;
      if (in.fail()) headerEnds();
      checkPlyProperty(path, e, p, header.binary);
      e.properties.push_back(p);
      if (e.properties.size() > kMaxPlyProperties)
        refuse(path, "PLY element '" + e.name + "' has more than " + str(kMaxPlyProperties) +
                         " properties");
    }
    header.endHeader = in.tellg();
    in >> keyword;
    if (in.fail()) headerEnds();
  }
  return header;
}

// The elements up to the faces (where OpenMesh stops), with the reads OpenMesh makes for
// each property. Binary: the position is counted here, not asked of the stream (a system
// call each time).
class PlyBody {
 public:
  PlyBody(std::istream& in, const std::string& path, std::uintmax_t size, const PlyHeader& h)
      : in_(in), path_(path), size_(size), header_(h) {
    if (!h.binary) return;
    // The data starts after "end_header" and its line end, as OpenMesh seeks to it.
    in.seekg(h.endHeader);
    char c1 = 0, c2 = 0;
    in.get(c1);
    in.get(c2);
    in.clear();
    at_ = std::uintmax_t(h.endHeader) + ((c1 == '\r' && c2 == '\n') ? 14 : 12);
    in.seekg(std::streamoff(at_));
  }

  void check() {
    for (const PlyElement& e : header_.elements) {
      const bool face = e.name == "face";
      for (unsigned k = 0; k < e.count; ++k) {
        const std::uintmax_t entryStart = at_;
        for (const PlyProperty& p : e.properties) {
          const PlyRole role =
              (e.name == "vertex" || face) ? p.role : PlyRole::Skip;  // other elements: skipped
          if (header_.binary)
            binaryProperty(e, k, p, role);
          else
            asciiProperty(e, k, p, role);
        }
        if (in_.fail() || cut_)
          refuse(path_, "the PLY ends in " + e.name + " " + str(k + 1) + " of " + str(e.count) +
                            " (or a value of it does not parse)");
        if (header_.binary && at_ == entryStart)
          refuse(path_, "PLY element '" + e.name + "': an entry OpenMesh reads no bytes of");
      }
      if (face) break;  // OpenMesh stops after the faces
    }
  }

 private:
  // Binary reads: `bytes` of the file, the value decoded as OpenMesh does (for list counts).
  void skip(std::uintmax_t bytes) {
    if (bytes > size_ - std::min(at_, size_)) cut_ = true;
    if (cut_ || !bytes) return;
    in_.ignore(std::streamsize(bytes));
    at_ += bytes;
  }
  std::uintmax_t binaryCount(PlyType t) {
    unsigned char c[4] = {0, 0, 0, 0};
    const std::uintmax_t n = plySize(t);
    if (n > size_ - std::min(at_, size_)) cut_ = true;
    if (cut_ || !in_.read(reinterpret_cast<char*>(c), std::streamsize(n))) return 0;
    at_ += n;
    std::uint32_t v = 0;
    for (std::uintmax_t k = 0; k < n; ++k)
      v |= std::uint32_t(c[header_.bigEndian ? n - 1 - k : k]) << (8 * k);
    if (t == PlyType::I16 && (v & 0x8000u)) v |= 0xffff0000u;  // sign-extended into unsigned
    if (t == PlyType::I8 && (v & 0x80u)) v |= 0xffffff00u;
    return v;
  }

  void binaryProperty(const PlyElement& e, unsigned k, const PlyProperty& p, PlyRole role) {
    switch (role) {
      case PlyRole::Float:
        skip(p.type == PlyType::F32 ? 4 : p.type == PlyType::F64 ? 8 : 0);
        break;
      case PlyRole::Color:  // a float colour as a float, any other as an integer
        skip(p.type == PlyType::F32 ? 4 : plyInteger(p.type) ? plySize(p.type) : 0);
        break;
      case PlyRole::TexNumber:  // as an integer
        skip(plyInteger(p.type) ? plySize(p.type) : 0);
        break;
      case PlyRole::Indices:
      case PlyRole::FaceTexcoords: {
        const std::uintmax_t n = binaryCount(p.countType);
        const std::uintmax_t entry = plySize(p.type);
        const std::uintmax_t left = size_ - std::min(at_, size_);
        if (!cut_ && !in_.fail() && (n > left || n * entry > left))
          refuse(path_, "PLY " + e.name + " " + str(k + 1) + " of " + str(e.count) +
                            ": its list '" + p.name +
                            "' is longer than the bytes left in the file");
        skip(n * entry);
        break;
      }
      case PlyRole::Skip:
        skip(plySize(p.type));
        break;
    }
  }

  void asciiProperty(const PlyElement& e, unsigned k, const PlyProperty& p, PlyRole role) {
    switch (role) {
      case PlyRole::Float:
        in_ >> f_;
        break;
      case PlyRole::Color:
        if (p.type == PlyType::F32)
          in_ >> f_;
        else
          in_ >> i_;
        break;
      case PlyRole::TexNumber:
        in_ >> u_;
        break;
      case PlyRole::Indices:
      case PlyRole::FaceTexcoords: {
        in_ >> u_;
        if (in_.fail() || u_ > size_)
          refuse(path_, "PLY " + e.name + " " + str(k + 1) + " of " + str(e.count) +
                            ": its list '" + p.name + "' has no length or is longer than the file");
        const unsigned n = u_;
        for (unsigned j = 0; j < n && in_; ++j)
          if (role == PlyRole::Indices)
            in_ >> u_;
          else
            in_ >> trash_;
        break;
      }
      case PlyRole::Skip:
        in_ >> trash_;
        break;
    }
  }

  std::istream& in_;
  const std::string& path_;
  const std::uintmax_t size_;
  const PlyHeader& header_;
  std::uintmax_t at_ = 0;
  bool cut_ = false;  // a binary read past the end of the file
  std::string trash_;
  float f_ = 0;
  int i_ = 0;
  unsigned u_ = 0;
};

// PLY: the header as OpenMesh's reader parses it, then the elements up to the faces.
void checkPly(const std::string& path, std::uintmax_t size) {
  io::InputFile file(path, "mesh");
  std::istream& in = file.stream();
  const std::optional<PlyHeader> header = readPlyHeader(in, path, size);
  if (!header) return;  // OpenMesh refuses it
  PlyBody(in, path, size, *header).check();
}

// The numbers of an OBJ line as OpenMesh's reader takes them: `count` words after `from`,
// each read as a single-precision float (operator>>). One that does not parse, parses only in
// part (hex, "1e5e3"), is not finite or lies beyond float's range (NaN, "inf", 1e39) makes the
// reader drop a vertex without a word, the vertices after it shifted ("has 61 vertices" in a
// point cache), or refuse the file at a texture coordinate: refused, naming the line and the
// words what() says (e.g. "vertex 3 has coordinate"; fewer() when a word is missing), made
// only then. Returns the numbers as the reader gives them.
template <int count, class What, class Fewer>
std::array<float, count> objNumbers(const std::string& path, const std::string& line,
                                    std::size_t from, std::size_t number, What what, Fewer fewer) {
  const char* const space = " \t\r\n\v\f";
  std::array<float, count> values{};
  std::size_t w = line.find_first_not_of(space, from);
  for (int k = 0; k < count; ++k, w = line.find_first_not_of(space, w)) {
    if (w == std::string::npos) refuse(path, "line " + str(number) + ": " + fewer());
    const std::size_t end = std::min(line.find_first_of(space, w), line.size());
    char buffer[64];  // the word alone, 0-terminated for strtof (most fit here)
    std::string longer;
    const char* token = buffer;
    if (end - w < sizeof buffer) {
      std::memcpy(buffer, line.data() + w, end - w);
      buffer[end - w] = '\0';
    } else {
      longer = line.substr(w, end - w);
      token = longer.c_str();
    }
    char* parsed = nullptr;
    const float v = std::strtof(token, &parsed);
    const bool decimal = std::strspn(token, "0123456789+-.eE") == end - w;  // no hex, no "inf"
    if (!decimal || parsed != token + (end - w) || !std::isfinite(v))
      refuse(path, "line " + str(number) + ": " + what() + " '" + line.substr(w, end - w) +
                       "', not a finite single-precision number");
    values[std::size_t(k)] = v;
    w = end;
  }
  return values;
}

// OBJ: every vertex has three finite coordinates and every texture coordinate two
// (objNumbers); every `mtllib` the reader
// would open (the rest of the line, trimmed, or its first word in older OpenMesh, after the
// folder of the file) must be absent, a folder or a regular file; and no face corner may
// lack its vertex index ("f /1/1 ..."): Debian's OpenMesh keeps its
// assertions, and the reader asserts that the face has a vertex before it sets a texture
// coordinate or a normal, aborting the program (the fuzzer's third find). With `positions`,
// every vertex in the file's order, as OpenMesh's reader takes it.
void checkObj(const std::string& path, std::vector<skin::Vec3>* positions = nullptr) {
  namespace fs = std::filesystem;
  const std::size_t slash = path.rfind('/');
  const std::string folder = slash == std::string::npos ? "./" : path.substr(0, slash + 1);
  io::InputFile file(path, "mesh");
  std::istream& in = file.stream();
  std::string line;
  const char* const space = " \t\r\n\v\f";
  const char* const trimmed = " \t\r\n";  // what OpenMesh trims from a line's start
  auto trim = [&](const std::string& s) {
    const std::size_t a = s.find_first_not_of(space), b = s.find_last_not_of(space);
    return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
  };
  // The keyword ends at a space; scanned in place (an OBJ has millions of lines).
  auto keyword = [&](std::size_t at, const char* word) {
    const std::size_t n = std::strlen(word);
    return line.compare(at, n, word) == 0 &&
           (at + n == line.size() || std::strchr(space, line[at + n]) != nullptr);
  };
  std::size_t vertices = 0;
  for (std::size_t number = 1; std::getline(in, line); ++number) {
    // A line that still starts with a space (\v, \f) after the trim is skipped, as a comment.
    const std::size_t at = line.find_first_not_of(trimmed);
    if (at == std::string::npos || line[at] == '#' || std::strchr(space, line[at]) != nullptr)
      continue;
    if (keyword(at, "v")) {
      const std::size_t v = ++vertices;
      const std::array<float, 3> p = objNumbers<3>(
          path, line, at + 1, number, [&] { return "vertex " + str(v) + " has coordinate"; },
          [&] { return "vertex " + str(v) + " has fewer than 3 coordinates"; });
      if (positions) positions->push_back(skin::Vec3(p[0], p[1], p[2]));
    } else if (keyword(at, "vt")) {  // the reader refuses the file at one it cannot read
      objNumbers<2>(
          path, line, at + 2, number, [] { return std::string("texture coordinate"); },
          [] { return std::string("a texture coordinate (vt) with fewer than 2 numbers"); });
    } else if (keyword(at, "f")) {
      for (std::size_t w = line.find_first_not_of(space, at + 1); w != std::string::npos;
           w = line.find_first_not_of(space, line.find_first_of(space, w)))
        if (line[w] == '/')
          refuse(path, "line " + str(number) + ": face corner '" +
                           line.substr(w, line.find_first_of(space, w) - w) +
                           "' has no vertex index");
    } else if (keyword(at, "mtllib")) {
      const std::string rest = line.substr(at + 6);
      std::string word;
      std::istringstream(rest) >> word;
      for (const std::string& name : {trim(rest), word}) {
        std::error_code ec;
        const fs::file_status st = fs::status(folder + name, ec);
        if (!ec && fs::exists(st) && !fs::is_regular_file(st) && !fs::is_directory(st))
          refuse(path, "line " + str(number) + ": its material library '" + name +
                           "' is not a regular file (a pipe or a device)");
      }
    }
  }
}

void checkForOpenMesh(const std::string& path, io::Format format) {
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) return;  // OpenMesh then fails to open it
  if (format == io::Format::Off) checkOff(path, size);
  if (format == io::Format::Ply) checkPly(path, size);
  if (format == io::Format::Obj) checkObj(path);
}

}  // namespace

MeshFileInfo readMesh(const std::string& path, skin::Mesh* out) {
  const io::Format format = skin::requireMeshFormat(path);
  io::requireRegularFile(path, "mesh");
  checkForOpenMesh(path, format);
  quietOpenMesh();
  OMesh om;
  OpenMesh::IO::Options opt;
  opt += OpenMesh::IO::Options::VertexNormal;
  opt += OpenMesh::IO::Options::VertexTexCoord;
  bool ok = false;
  try {
    std::lock_guard<std::mutex> lock(openMeshIo());
    CheckedImporter importer(om);  // OpenMesh::IO::read_mesh with the checked importer
    ok = OpenMesh::IO::IOManager().read(path, importer, opt);
  } catch (const std::exception& e) {  // bad_alloc, length_error from counts it believed
    throw io::InputError(path + ": cannot read the mesh: " + e.what());
  }
  if (!ok) throw io::InputError(path + ": cannot read the mesh");
  MeshFileInfo info;
  info.vertices = om.n_vertices();
  info.faces = om.n_faces();
  info.normals = opt.vertex_has_normal();
  info.texcoords = opt.vertex_has_texcoord() || opt.face_has_texcoord();
  if (out) {
    *out = skin::Mesh{};
    for (const auto& v : om.vertices()) {
      const OMesh::Point p = om.point(v);
      out->positions.push_back(skin::Vec3(p[0], p[1], p[2]));
      const OMesh::Normal n = om.normal(v);
      out->normals.push_back(Eigen::Vector3f(n[0], n[1], n[2]));
      const OMesh::TexCoord2D t = om.texcoord2D(v);
      out->uv.push_back(Eigen::Vector2f(t[0], t[1]));
      out->seamU.push_back(t[0]);
    }
    for (const auto& f : om.faces()) {
      std::array<int, 3> t{};
      int k = 0;
      for (const auto& v : om.fv_range(f))
        if (k < 3) t[k++] = v.idx();
      out->triangles.push_back(t);
    }
  }
  return info;
}

std::vector<skin::Vec3> readMeshPositions(const std::string& path) {
  std::vector<skin::Vec3> positions;
  if (skin::requireMeshFormat(path) != io::Format::Obj) {
    skin::Mesh mesh;
    readMesh(path, &mesh);
    return std::move(mesh.positions);
  }
  io::requireRegularFile(path, "mesh");
  checkObj(path, &positions);  // what OpenMesh would refuse, refused alike
  return positions;
}

}  // namespace skelmorph::preview
