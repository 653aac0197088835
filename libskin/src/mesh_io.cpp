#include "skin/mesh_io.h"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <limits>

#include "io/atomic_file.h"
#include "io/error.h"
#include "io/format.h"
#include "skin/error.h"

namespace skin {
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
  std::vector<int> seamVt;  // vt index (0-based) of a vertex seen from the seam's far side
  if (uv) {
    for (const Eigen::Vector2f& t : m.uv)
      l.text("vt ").num(t.x()).sp().num(t.y()).text("\n").flushTo(f);
    if (m.seamCorners.size() == m.triangles.size() && m.seamU.size() == nv) {
      seamVt.assign(nv, -1);
      int next = static_cast<int>(nv);
      for (std::size_t t = 0; t < m.triangles.size(); ++t)
        for (int k = 0; k < 3; ++k) {
          const int v = m.triangles[t][k];
          if ((m.seamCorners[t] >> k & 1) && seamVt[v] < 0) {
            seamVt[v] = next++;
            l.text("vt ").num(m.seamU[v]).sp().num(m.uv[v].y()).text("\n").flushTo(f);
          }
        }
    }
  }
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    l.text("f");
    for (int k = 0; k < 3; ++k) {
      const int v = m.triangles[t][k];
      l.sp().num(v + 1);
      if (uv || normals) {
        l.text("/");
        if (uv) {
          const bool seam = !seamVt.empty() && (m.seamCorners[t] >> k & 1);
          l.num((seam ? seamVt[v] : v) + 1);
        }
        if (normals) l.text("/").num(v + 1);
      }
    }
    l.text("\n").flushTo(f);
  }
}

// Little-endian binary records, gathered in blocks before they go to the file.
class Records {
 public:
  explicit Records(io::AtomicFile& f) : file_(f) { block_.reserve(kBlock); }
  template <class T>
  void put(T v) {
    static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "PLY and STL records are LE");
    const char* p = reinterpret_cast<const char*>(&v);
    block_.insert(block_.end(), p, p + sizeof v);
  }
  void endRecord() {
    if (block_.size() >= kBlock - 64) finish();
  }
  void finish() {
    file_.write(block_.data(), block_.size());
    block_.clear();
  }

 private:
  static constexpr std::size_t kBlock = 1 << 16;
  io::AtomicFile& file_;
  std::vector<char> block_;
};

// The copy of each seam vertex (its u seen from the seam's far side), numbered from nv in
// the order of the triangles' corners: seamCopy[v] is that number, or -1.
std::vector<int> seamCopies(const Mesh& m) {
  std::vector<int> copy;
  if (!hasUv(m) || m.seamCorners.size() != m.triangles.size() ||
      m.seamU.size() != m.positions.size())
    return copy;
  copy.assign(m.positions.size(), -1);
  int next = static_cast<int>(m.positions.size());
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int v = m.triangles[t][k];
      if ((m.seamCorners[t] >> k & 1) && copy[v] < 0) copy[v] = next++;
    }
  return copy;
}

// Binary little-endian PLY: double x y z, float nx ny nz, float s t (the names Blender reads),
// int triangle lists. UVs are per vertex in PLY: each seam vertex is written twice, the copy
// with the u of the seam's far side, and the seam's corners use the copy.
void writePly(io::AtomicFile& f, const Mesh& m) {
  const bool normals = hasNormals(m), uv = hasUv(m);
  const std::vector<int> copy = seamCopies(m);
  const std::vector<int> vertices = fileVertices(m, io::Format::Ply);
  std::string header = "ply\nformat binary_little_endian 1.0\ncomment skelmorph\n";
  header += "element vertex " + std::to_string(vertices.size()) + "\n";
  header += "property double x\nproperty double y\nproperty double z\n";
  if (normals) header += "property float nx\nproperty float ny\nproperty float nz\n";
  if (uv) header += "property float s\nproperty float t\n";
  header += "element face " + std::to_string(m.triangles.size()) + "\n";
  header += "property list uchar int vertex_indices\nend_header\n";
  f.write(header);
  Records r(f);
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const int v = vertices[i];
    for (int k = 0; k < 3; ++k)
      r.put(m.positions[v][k]);
    if (normals)
      for (int k = 0; k < 3; ++k)
        r.put(m.normals[v][k]);
    if (uv) {
      r.put(i < m.positions.size() ? m.uv[v].x() : m.seamU[v]);
      r.put(m.uv[v].y());
    }
    r.endRecord();
  }
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    r.put(std::uint8_t(3));
    for (int k = 0; k < 3; ++k) {
      const int v = m.triangles[t][k];
      r.put(std::int32_t(!copy.empty() && (m.seamCorners[t] >> k & 1) ? copy[v] : v));
    }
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

void writeMesh(const std::string& path, const Mesh& mesh, const io::Interrupter* interrupter) {
  const io::Format format = requireMeshFormat(path);
  checkIndices(mesh, path);
  // Written straight into the atomic file, every write checked (a full disk or a size limit
  // is an error, not a truncated file), then synced and renamed into place. No lock: the
  // frames of a run write in parallel.
  io::AtomicFile file(path, interrupter);
  if (format == io::Format::Obj) writeObj(file, mesh);
  if (format == io::Format::Ply) writePly(file, mesh);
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
    const std::vector<int> copy = seamCopies(mesh);
    out.resize(out.size() +
               std::size_t(std::count_if(copy.begin(), copy.end(), [](int c) { return c >= 0; })));
    for (std::size_t v = 0; v < copy.size(); ++v)
      if (copy[v] >= 0) out[std::size_t(copy[v])] = static_cast<int>(v);
  }
  return out;
}

io::Format requireMeshFormat(const std::string& path) {
  return io::requireFormat(
      path, {io::Format::Obj, io::Format::Ply, io::Format::Off, io::Format::Stl}, "mesh");
}

}  // namespace skin
