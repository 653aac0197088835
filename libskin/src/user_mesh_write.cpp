// A user mesh written into another format than its input's (user_mesh.h, writeUserMeshAs):
// made anew from the faces, positions, normals and texture coordinates, and the rule for what
// PLY and OFF (one texture coordinate and one normal a vertex) cannot carry.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <type_traits>

#include "skelmorph/io/atomic_file.h"
#include "skelmorph/io/error.h"
#include "skelmorph/io/format.h"
#include "skelmorph/io/text.h"
#include "skelmorph/skin/error.h"
#include "user_mesh_file.h"

namespace skelmorph::skin {
namespace {

using Uv = std::array<double, 2>;

bool sameUv(const Uv& a, const Uv& b) {
  return std::memcmp(a.data(), b.data(), sizeof a) == 0;
}

bool sameNormal(const Vec3& a, const Vec3& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * 3) == 0;
}

std::string uvText(const Uv& uv) {
  return "(" + io::number(uv[0], 17) + ", " + io::number(uv[1], 17) + ")";
}

std::string normalText(const Vec3& n) {
  return "(" + io::number(n.x(), 17) + ", " + io::number(n.y(), 17) + ", " + io::number(n.z(), 17) +
         ")";
}

// The first vertex whose face corners disagree on `corners` (a texture coordinate or a
// normal of each corner, -1 none): two different values, or one and none.
template <class Same, class Text>
void requireOneAVertex(const UserMesh& m, const std::vector<int>& corners, Same same, Text text,
                       const char* what, io::Format to) {
  if (corners.empty()) return;
  std::vector<int> first(m.vertexCount(), -2);  // -2: no corner seen yet
  for (std::size_t c = 0; c < corners.size(); ++c) {
    const int v = m.faceVertices[c], x = corners[c];
    int& f = first[std::size_t(v)];
    if (f == -2 || f == x || (f >= 0 && x >= 0 && same(f, x))) {
      if (f == -2) f = x;
      continue;
    }
    const std::string ext = io::extension(to);
    const std::string writable = m.format == io::Format::Obj
                                     ? std::string(".obj")
                                     : "." + std::string(io::extension(m.format)) + " or .obj";
    const std::string which =
        f >= 0 && x >= 0
            ? "two different " + std::string(what) + "s, " + text(f) + " and " + text(x)
            : std::string("a ") + what + " on some and none on others";
    throw io::InputError(m.path + ": vertex " + std::to_string(v) +
                         " (from 0, in file order) has, on its face corners, " + which + "; a ." +
                         ext + " file holds one " + what +
                         " a vertex, and splitting the vertex would change the vertex order "
                         "the point caches follow: write it as " +
                         writable + ", or give each vertex's corners one " + what);
  }
  // Some vertices with one and others (on faces) with none: the file would make one up.
  const auto some = std::find_if(first.begin(), first.end(), [](int f) { return f >= 0; });
  const auto none = std::find(first.begin(), first.end(), -1);
  if (some != first.end() && none != first.end())
    throw io::InputError(m.path + ": vertex " + std::to_string(none - first.begin()) +
                         " (from 0, in file order) has no " + what +
                         " on its face corners, vertex " + std::to_string(some - first.begin()) +
                         " has " + text(*some) + "; a ." + std::string(io::extension(to)) +
                         " file holds one " + what +
                         " for every vertex or none: write it as .obj, or give every vertex one");
}

// Per vertex (PLY, OFF): the value of its corners (requireCarried: one), `none` where no face
// uses it; empty when no corner has one (an OBJ without `vt`, or whose `vn` no face uses: the
// file gets no such property, not made-up zeros). A PLY or OFF input's are its own, one a
// vertex already.
template <class T>
std::vector<T> perVertex(const UserMesh& m, const std::vector<T>& values,
                         const std::vector<int>& corners, const T& none) {
  if (m.format != io::Format::Obj) return values;
  if (std::none_of(corners.begin(), corners.end(), [](int c) { return c >= 0; })) return {};
  std::vector<T> out(m.vertexCount(), none);
  for (std::size_t c = corners.size(); c-- > 0;)  // the first corner's wins (all the same)
    if (corners[c] >= 0) out[std::size_t(m.faceVertices[c])] = values[std::size_t(corners[c])];
  return out;
}

// The comment naming the input: its file name, control characters as '?' (a newline would end
// the comment line).
std::string origin(const UserMesh& m) {
  std::string name = std::filesystem::path(m.path).filename().string();
  for (char& c : name)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  return "written by skelmorph from " + name;
}

// Buffered text: written to the file by the MiB (the file polls the interrupter).
struct Text {
  io::AtomicFile& out;
  std::string buf;
  char num[64];
  void put(std::string_view s) {
    buf += s;
    if (buf.size() >= (std::size_t(1) << 20)) flush();
  }
  void number(double v) {
    buf.append(num, std::size_t(std::to_chars(num, num + sizeof num, v).ptr - num));
  }
  void integer(long long v) {
    buf.append(num, std::size_t(std::to_chars(num, num + sizeof num, v).ptr - num));
  }
  void flush() {
    out.write(buf);
    buf.clear();
  }
};

void writeObj(Text& t, const UserMesh& m, const std::vector<Vec3>& p, const std::vector<Vec3>& n) {
  t.put("# " + origin(m) + "\n");
  auto lines = [&](const char* tag, const auto& values, int count) {
    for (const auto& x : values) {
      t.put(tag);
      for (int k = 0; k < count; ++k)
        t.put(" "), t.number(x[k]);
      t.put("\n");
    }
  };
  lines("v", p, 3);
  lines("vt", m.uvs, 2);
  lines("vn", n, 3);
  for (std::size_t f = 0; f < m.faceCount(); ++f) {
    t.put("f");
    for (std::size_t c = m.faceOffsets[f]; c < m.faceOffsets[f + 1]; ++c) {
      const int uv = m.cornerUvs.empty() ? -1 : m.cornerUvs[c];
      const int nn = m.cornerNormals.empty() ? -1 : m.cornerNormals[c];
      t.put(" "), t.integer(m.faceVertices[c] + 1LL);
      if (uv >= 0 || nn >= 0) t.put("/");
      if (uv >= 0) t.integer(uv + 1LL);
      if (nn >= 0) t.put("/"), t.integer(nn + 1LL);
    }
    t.put("\n");
  }
}

void writeOff(Text& t, const UserMesh& m, const std::vector<Vec3>& p, const std::vector<Vec3>& n,
              const std::vector<Uv>& uv) {
  t.put(std::string(uv.empty() ? "" : "ST") + (n.empty() ? "" : "N") + "OFF\n");
  t.put("# " + origin(m) + "\n");
  t.integer((long long)p.size()), t.put(" "), t.integer((long long)m.faceCount()), t.put(" 0\n");
  for (std::size_t v = 0; v < p.size(); ++v) {
    for (int k = 0; k < 3; ++k)
      t.put(k ? " " : ""), t.number(p[v][k]);
    for (int k = 0; k < 3 && !n.empty(); ++k)
      t.put(" "), t.number(n[v][k]);
    for (int k = 0; k < 2 && !uv.empty(); ++k)
      t.put(" "), t.number(uv[v][k]);
    t.put("\n");
  }
  for (std::size_t f = 0; f < m.faceCount(); ++f) {
    t.integer((long long)(m.faceOffsets[f + 1] - m.faceOffsets[f]));
    for (std::size_t c = m.faceOffsets[f]; c < m.faceOffsets[f + 1]; ++c)
      t.put(" "), t.integer(m.faceVertices[c]);
    t.put("\n");
  }
}

// x's bytes, little endian whatever the host's order.
template <class T>
void putLe(std::string& buf, T x) {
  using Bits = std::conditional_t<sizeof(T) == 8, std::uint64_t,
                                  std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint8_t>>;
  Bits bits;
  std::memcpy(&bits, &x, sizeof x);
  for (std::size_t k = 0; k < sizeof(T); ++k)
    buf.push_back(char((bits >> (8 * k)) & 0xff));
}

void writePly(Text& t, const UserMesh& m, const std::vector<Vec3>& p, const std::vector<Vec3>& n,
              const std::vector<Uv>& uv, bool doubles) {
  std::size_t most = 0;
  for (std::size_t f = 0; f < m.faceCount(); ++f)
    most = std::max(most, m.faceOffsets[f + 1] - m.faceOffsets[f]);
  const char* type = doubles ? "double" : "float";
  std::string h = "ply\nformat binary_little_endian 1.0\ncomment " + origin(m) +
                  "\nelement vertex " + std::to_string(p.size()) + "\n";
  for (const char* c : {"x", "y", "z"})
    h += std::string("property ") + type + " " + c + "\n";
  if (!n.empty()) h += "property float nx\nproperty float ny\nproperty float nz\n";
  if (!uv.empty()) h += "property float s\nproperty float t\n";
  h += "element face " + std::to_string(m.faceCount()) + "\nproperty list " +
       (most > 255 ? "uint" : "uchar") + " int vertex_indices\nend_header\n";
  t.put(h);
  for (std::size_t v = 0; v < p.size(); ++v) {
    for (int k = 0; k < 3; ++k)
      doubles ? putLe<double>(t.buf, p[v][k]) : putLe<float>(t.buf, float(p[v][k]));
    for (int k = 0; k < 3 && !n.empty(); ++k)
      putLe<float>(t.buf, float(n[v][k]));
    for (int k = 0; k < 2 && !uv.empty(); ++k)
      putLe<float>(t.buf, float(uv[v][k]));
    if (t.buf.size() >= (std::size_t(1) << 20)) t.flush();
  }
  for (std::size_t f = 0; f < m.faceCount(); ++f) {
    const std::size_t count = m.faceOffsets[f + 1] - m.faceOffsets[f];
    most > 255 ? putLe<std::uint32_t>(t.buf, std::uint32_t(count))
               : putLe<std::uint8_t>(t.buf, std::uint8_t(count));
    for (std::size_t c = m.faceOffsets[f]; c < m.faceOffsets[f + 1]; ++c)
      putLe<std::int32_t>(t.buf, m.faceVertices[c]);
    if (t.buf.size() >= (std::size_t(1) << 20)) t.flush();
  }
}

}  // namespace

void requireCarried(const UserMesh& m, io::Format to) {
  if (to == m.format || to == io::Format::Obj) return;
  requireOneAVertex(
      m, m.cornerUvs,
      [&](int a, int b) { return sameUv(m.uvs[std::size_t(a)], m.uvs[std::size_t(b)]); },
      [&](int a) { return "vt " + std::to_string(a + 1) + " " + uvText(m.uvs[std::size_t(a)]); },
      "texture coordinate", to);
  requireOneAVertex(
      m, m.cornerNormals,
      [&](int a, int b) {
        return sameNormal(m.normals[std::size_t(a)], m.normals[std::size_t(b)]);
      },
      [&](int a) { return normalText(m.normals[std::size_t(a)]); }, "normal", to);
}

void writeUserMeshAs(const UserMesh& mesh, const std::vector<Vec3>& positions,
                     const std::vector<Vec3>* normals, const std::string& path, morph::UpAxis up,
                     Precision precision, const io::Interrupter* interrupter) {
  const io::Format format = requireUserMeshFormat(path, "mesh");
  if (format == mesh.format && mesh.file) {
    writeUserMesh(mesh, positions, normals, path, up, interrupter);
    return;
  }
  checkCounts(mesh, positions, normals, path);
  if (!normals || normals->empty()) normals = &mesh.normals;
  requireCarried(mesh, format);
  const bool ply = format == io::Format::Ply, doubles = precision == Precision::Double;
  const FileSlot position{-1, 0, ply && !doubles}, single{-1, 0, ply};
  const std::vector<Vec3> p =
      fileValues(positions, up, {position, position, position}, path, "vertex");
  std::vector<Vec3> n = fileValues(*normals, up, {single, single, single}, path, "normal");
  std::vector<Uv> uv = mesh.uvs;
  if (format != io::Format::Obj) {
    n = perVertex(mesh, n, mesh.cornerNormals, Vec3(0, 0, 0));
    uv = perVertex(mesh, uv, mesh.cornerUvs, Uv{0, 0});
  }
  for (std::size_t v = 0; ply && v < uv.size(); ++v)
    for (double x : uv[v])
      if (std::abs(x) > double(std::numeric_limits<float>::max()))
        throw io::InputError(path + ": the texture coordinate of vertex " + std::to_string(v) +
                             " " + uvText(uv[v]) +
                             " is beyond single precision, which PLY's float s t hold; nothing "
                             "is written");
  io::AtomicFile out(path, interrupter);
  Text t{out, {}, {}};
  if (format == io::Format::Obj) writeObj(t, mesh, p, n);
  if (format == io::Format::Off) writeOff(t, mesh, p, n, uv);
  if (ply) writePly(t, mesh, p, n, uv, doubles);
  t.flush();
  out.commit();
}

}  // namespace skelmorph::skin
