#include "skelmorph/skin/mesh_io.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <sstream>

#include "skelmorph/io/atomic_file.h"
#include "skelmorph/io/error.h"
#include "skelmorph/io/format.h"
#include "skelmorph/skin/error.h"

namespace skelmorph::skin {
namespace {

// Formatting into a line buffer: std::to_chars gives the shortest form that reads back to
// the same value.
struct Line {
  char buf[512];
  char* end = buf;
  Line& text(const char* s) {
    while (*s)
      *end++ = *s++;
    return *this;
  }
  template <class T>
  Line& num(T v) {
    end = std::to_chars(end, buf + sizeof buf, v).ptr;
    return *this;
  }
  Line& sp() {
    *end++ = ' ';
    return *this;
  }
  void flushTo(io::AtomicFile& f) {
    f.write(buf, static_cast<std::size_t>(end - buf));
    end = buf;
  }
};

bool hasNormals(const Mesh& m) {
  return m.normals.size() == m.positions.size();
}
bool hasUv(const Mesh& m) {
  return m.uv.size() == m.positions.size();
}

// Which of a vertex's texture coordinates corner k of triangle t uses: 0 its own, 1 with
// seamU, 2 with seamV, 3 with both (a closed tube's two seams cross at vertex 0).
int cornerVariant(const Mesh& m, std::size_t t, int k) {
  const int c = m.seamCorners[t];
  return (c >> k & 1) | ((m.seamV.empty() ? 0 : c >> (3 + k) & 1) << 1);
}

// The copies of seam vertices (with the u, the v or both seen from a seam's far side),
// numbered from nv in the order of the triangles' corners: list holds (vertex, variant) by
// number - nv, and index the pairs (3 v + variant - 1, number) sorted by the first, for the
// corners that use a copy only (a sparse index: a dense one of 3 nv ints cost the 1e5 x 32
// tube's writers 38 MB of fresh pages, a quarter of `skelmorph tube`). Empty without seams.
struct SeamCopies {
  std::vector<std::pair<std::size_t, int>> index;
  std::vector<std::pair<int, int>> list;
  int of(const Mesh& m, std::size_t t, int k) const {
    const int v = m.triangles[t][k];
    if (index.empty()) return v;  // no seams (or no UVs, no seamCorners at all)
    const int variant = cornerVariant(m, t, k);
    if (variant == 0) return v;
    const std::size_t key = 3 * std::size_t(v) + variant - 1;
    return std::lower_bound(index.begin(), index.end(), std::make_pair(key, 0))->second;
  }
};

SeamCopies seamCopies(const Mesh& m) {
  SeamCopies c;
  if (!hasUv(m) || m.seamCorners.size() != m.triangles.size() ||
      m.seamU.size() != m.positions.size() ||
      (!m.seamV.empty() && m.seamV.size() != m.positions.size()))
    return c;
  // Every corner that uses a copy, (key, its place among them), in the triangles' order.
  std::vector<std::pair<std::size_t, std::size_t>> corners;
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int variant = cornerVariant(m, t, k);
      if (variant != 0)
        corners.push_back({3 * std::size_t(m.triangles[t][k]) + variant - 1, corners.size()});
    }
  // One copy per key, numbered in the order of its first corner.
  std::sort(corners.begin(), corners.end());
  corners.erase(std::unique(corners.begin(), corners.end(),
                            [](const auto& a, const auto& b) { return a.first == b.first; }),
                corners.end());
  std::sort(corners.begin(), corners.end(),
            [](const auto& a, const auto& b) { return a.second < b.second; });
  const int nv = static_cast<int>(m.positions.size());
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const std::size_t key = corners[i].first;
    c.list.push_back({int(key / 3), int(key % 3) + 1});
    c.index.push_back({key, nv + int(i)});
  }
  std::sort(c.index.begin(), c.index.end());
  return c;
}

// The texture coordinate of vertex v in a variant.
Eigen::Vector2f variantUv(const Mesh& m, int v, int variant) {
  return Eigen::Vector2f(variant & 1 ? m.seamU[v] : m.uv[v].x(),
                         variant & 2 ? m.seamV[v] : m.uv[v].y());
}

void checkIndices(const Mesh& m, const std::string& path) {
  const std::size_t nv = m.positions.size();
  if (nv > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw io::OutputError(path + ": more vertices than a 32-bit index holds");
  for (std::size_t f = 0; f < m.triangles.size(); ++f)
    for (int v : m.triangles[f])
      if (v < 0 || static_cast<std::size_t>(v) >= nv)
        throw io::OutputError(path + ": triangle " + std::to_string(f) + " refers to vertex " +
                              std::to_string(v) + " of " + std::to_string(nv));
}

// Every coordinate finite and within single precision, the precision DCC tools read meshes
// in (and STL and the point caches store): a radius of 1e300 or a NaN must not reach a file.
void checkValues(const Mesh& m, const std::string& path) {
  constexpr double kMax = std::numeric_limits<float>::max();
  auto fits = [&](double v) { return std::isfinite(v) && std::abs(v) <= kMax; };
  auto text = [](double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  };
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    const Vec3& p = m.positions[v];
    if (!fits(p.x()) || !fits(p.y()) || !fits(p.z()))
      throw io::InputError(path + ": vertex " + std::to_string(v) + " is at (" + text(p.x()) +
                           ", " + text(p.y()) + ", " + text(p.z()) +
                           "), not a finite single-precision position; nothing is written (is a "
                           "radius or a coordinate too large?)");
  }
  for (std::size_t v = 0; v < m.normals.size(); ++v)
    if (!m.normals[v].allFinite())
      throw io::InputError(path + ": the normal of vertex " + std::to_string(v) +
                           " is not finite; nothing is written (is a radius too large?)");
  for (std::size_t v = 0; v < m.uv.size(); ++v)
    if (!m.uv[v].allFinite() || (v < m.seamU.size() && !std::isfinite(m.seamU[v])))
      throw io::InputError(path + ": the texture coordinate of vertex " + std::to_string(v) +
                           " is not finite in single precision; nothing is written (is a "
                           "radius too large for world-unit UVs?)");
}

// Wavefront OBJ: v, vn, vt per vertex; the corners on the profile's seam get a vt of their
// own (u from the far side), so textures do not smear across the seam.
void writeObj(io::AtomicFile& f, const Mesh& m) {
  const bool normals = hasNormals(m), uv = hasUv(m);
  const std::size_t nv = m.positions.size();
  Line l;
  l.text("# skelmorph mesh: ").num(nv).text(" vertices, ").num(m.triangles.size());
  l.text(" triangles\n").flushTo(f);
  for (const Vec3& p : m.positions)
    l.text("v ").num(p.x()).sp().num(p.y()).sp().num(p.z()).text("\n").flushTo(f);
  if (normals)
    for (const Eigen::Vector3f& n : m.normals)
      l.text("vn ").num(n.x()).sp().num(n.y()).sp().num(n.z()).text("\n").flushTo(f);
  // The vt lines: one per vertex, then one per seam copy (its u, v or both from a seam's far
  // side) in the order of the corners, as PLY numbers its copies.
  const SeamCopies copy = uv ? seamCopies(m) : SeamCopies{};
  if (uv) {
    for (const Eigen::Vector2f& t : m.uv)
      l.text("vt ").num(t.x()).sp().num(t.y()).text("\n").flushTo(f);
    for (const auto& [v, variant] : copy.list) {
      const Eigen::Vector2f t = variantUv(m, v, variant);
      l.text("vt ").num(t.x()).sp().num(t.y()).text("\n").flushTo(f);
    }
  }
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    l.text("f");
    for (int k = 0; k < 3; ++k) {
      const int v = m.triangles[t][k];
      l.sp().num(v + 1);
      if (uv || normals) {
        l.text("/");
        if (uv) l.num(copy.of(m, t, k) + 1);
        if (normals) l.text("/").num(v + 1);
      }
    }
    l.text("\n").flushTo(f);
  }
}

// Little-endian binary records, gathered in a fixed block (copied in place, no vector
// growth per value) before they go to the file.
class Records {
 public:
  explicit Records(io::AtomicFile& f) : file_(f), block_(new char[kBlock]) {}
  template <class T>
  void put(T v) {
    static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "PLY and STL records are LE");
    std::memcpy(block_.get() + used_, &v, sizeof v);
    used_ += sizeof v;
  }
  /// After each record: records are at most kRecord bytes, so the next one fits.
  void endRecord() {
    if (used_ > kBlock - kRecord) finish();
  }
  void finish() {
    file_.write(block_.get(), used_);
    used_ = 0;
  }

 private:
  static constexpr std::size_t kBlock = 1 << 16, kRecord = 64;
  io::AtomicFile& file_;
  std::unique_ptr<char[]> block_;
  std::size_t used_ = 0;
};

// Binary little-endian PLY: float (or double) x y z, float nx ny nz, float s t (the names
// Blender reads), int triangle lists. UVs are per vertex in PLY: each seam vertex is written
// twice, the copy with the u of the seam's far side, and the seam's corners use the copy.
void writePly(io::AtomicFile& f, const Mesh& m, Precision precision) {
  const bool normals = hasNormals(m), uv = hasUv(m);
  const SeamCopies copy = seamCopies(m);
  const std::size_t nv = m.positions.size();
  std::vector<int> vertices(nv);  // fileVertices(m, Ply), from the copies already found
  for (std::size_t v = 0; v < nv; ++v)
    vertices[v] = static_cast<int>(v);
  for (const std::pair<int, int>& c : copy.list)
    vertices.push_back(c.first);
  std::string header = "ply\nformat binary_little_endian 1.0\ncomment skelmorph\n";
  header += "element vertex " + std::to_string(vertices.size()) + "\n";
  const bool doubles = precision == Precision::Double;
  header += doubles ? "property double x\nproperty double y\nproperty double z\n"
                    : "property float x\nproperty float y\nproperty float z\n";
  if (normals) header += "property float nx\nproperty float ny\nproperty float nz\n";
  if (uv) header += "property float s\nproperty float t\n";
  header += "element face " + std::to_string(m.triangles.size()) + "\n";
  header += "property list uchar int vertex_indices\nend_header\n";
  f.write(header);
  Records r(f);
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const int v = vertices[i];
    for (int k = 0; k < 3; ++k)
      if (doubles)
        r.put(m.positions[v][k]);
      else
        r.put(static_cast<float>(m.positions[v][k]));
    if (normals)
      for (int k = 0; k < 3; ++k)
        r.put(m.normals[v][k]);
    if (uv) {
      const Eigen::Vector2f t = variantUv(m, v, i < nv ? 0 : copy.list[i - nv].second);
      r.put(t.x());
      r.put(t.y());
    }
    r.endRecord();
  }
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    r.put(std::uint8_t(3));
    for (int k = 0; k < 3; ++k)
      r.put(std::int32_t(copy.of(m, t, k)));
    r.endRecord();
  }
  r.finish();
}

// OFF (NOFF with per-vertex normals).
void writeOff(io::AtomicFile& f, const Mesh& m) {
  const bool normals = hasNormals(m);
  Line l;
  l.text(normals ? "NOFF\n" : "OFF\n").num(m.positions.size()).sp().num(m.triangles.size());
  l.text(" 0\n").flushTo(f);
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    const Vec3& p = m.positions[v];
    l.num(p.x()).sp().num(p.y()).sp().num(p.z());
    if (normals) {
      const Eigen::Vector3f& n = m.normals[v];
      l.sp().num(n.x()).sp().num(n.y()).sp().num(n.z());
    }
    l.text("\n").flushTo(f);
  }
  for (const auto& t : m.triangles)
    l.text("3 ").num(t[0]).sp().num(t[1]).sp().num(t[2]).text("\n").flushTo(f);
}

// Binary STL: an 80-byte header, the count, then per triangle its unit normal and corners
// (float) and a zero attribute.
void writeStl(io::AtomicFile& f, const Mesh& m, const std::string& path) {
  if (m.triangles.size() > std::numeric_limits<std::uint32_t>::max())
    throw io::OutputError(path + ": more triangles than binary STL can hold");
  char header[80] = {};
  std::memcpy(header, "skelmorph binary STL", 20);
  f.write(header, sizeof header);
  Records r(f);
  r.put(static_cast<std::uint32_t>(m.triangles.size()));
  for (const auto& t : m.triangles) {
    const Vec3 &a = m.positions[t[0]], &b = m.positions[t[1]], &c = m.positions[t[2]];
    const Vec3 cross = (b - a).cross(c - a);
    const Vec3 n = cross.norm() > 0 ? Vec3(cross.normalized()) : Vec3::Zero();
    for (const Vec3* p : {&n, &a, &b, &c})
      for (int k = 0; k < 3; ++k)
        r.put(static_cast<float>((*p)[k]));
    r.put(std::uint16_t(0));
    r.endRecord();
  }
  r.finish();
}

}  // namespace

void writeMesh(const std::string& path, const Mesh& mesh, const io::Interrupter* interrupter,
               morph::UpAxis up, Precision precision) {
  if (up != morph::UpAxis::Z) {
    Mesh turned = mesh;
    toUpAxis(turned, up);
    return writeMesh(path, turned, interrupter, morph::UpAxis::Z, precision);
  }
  const io::Format format = requireMeshFormat(path);
  checkIndices(mesh, path);
  checkValues(mesh, path);
  // Written straight into the atomic file, every write checked (a full disk or a size limit
  // is an error, not a truncated file), then synced and renamed into place. No lock: the
  // frames of a run write in parallel.
  io::AtomicFile file(path, interrupter);
  if (format == io::Format::Obj) writeObj(file, mesh);
  if (format == io::Format::Ply) writePly(file, mesh, precision);
  if (format == io::Format::Off) writeOff(file, mesh);
  if (format == io::Format::Stl) writeStl(file, mesh, path);
  file.commit();
}

std::vector<int> fileVertices(const Mesh& mesh, io::Format format) {
  std::vector<int> out;
  if (format != io::Format::Obj && format != io::Format::Ply && format != io::Format::Off)
    return out;
  out.resize(mesh.positions.size());
  for (std::size_t v = 0; v < out.size(); ++v)
    out[v] = static_cast<int>(v);
  if (format == io::Format::Ply) {
    for (const auto& [v, variant] : seamCopies(mesh).list)
      out.push_back(v);
  }
  return out;
}

io::Format requireMeshFormat(const std::string& path) {
  return io::requireFormat(
      path, {io::Format::Obj, io::Format::Ply, io::Format::Off, io::Format::Stl}, "mesh");
}

}  // namespace skelmorph::skin