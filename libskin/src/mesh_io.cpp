#include "skin/mesh_io.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <sstream>

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/Utils/Endian.hh>

#include "morph/curve_io.h"
#include "skin/error.h"

namespace skin {
namespace {

struct Traits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3f;
  using TexCoord2D = OpenMesh::Vec2f;
  VertexAttributes(OpenMesh::Attributes::Normal | OpenMesh::Attributes::TexCoord2D);
  HalfedgeAttributes(OpenMesh::Attributes::TexCoord2D | OpenMesh::Attributes::PrevHalfedge);
};
using OMesh = OpenMesh::TriMesh_ArrayKernelT<Traits>;

std::string lowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext;
}

// OpenMesh's readers and writers are process-wide singletons with per-call state (file
// names, options): concurrent writes from the frames of a run race on them. Every OpenMesh
// IO call holds this lock; the conversion before it runs in parallel.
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

OMesh toOpenMesh(const Mesh& m) {
  OMesh om;
  om.reserve(m.positions.size(), 3 * m.triangles.size() / 2 + 1, m.triangles.size());
  std::vector<OMesh::VertexHandle> vh(m.positions.size());
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    const Vec3& p = m.positions[v];
    vh[v] = om.add_vertex(OMesh::Point(p.x(), p.y(), p.z()));
    const Eigen::Vector3f& n = m.normals[v];
    om.set_normal(vh[v], OMesh::Normal(n.x(), n.y(), n.z()));
    om.set_texcoord2D(vh[v], OMesh::TexCoord2D(m.uv[v].x(), m.uv[v].y()));
  }
  for (std::size_t f = 0; f < m.triangles.size(); ++f) {
    const auto& t = m.triangles[f];
    const OMesh::FaceHandle fh = om.add_face(vh[t[0]], vh[t[1]], vh[t[2]]);
    if (!fh.is_valid()) throw MeshIoError("triangle " + std::to_string(f) + " is not manifold");
    // Corner texture coordinates on the halfedges that point at each corner.
    for (OMesh::FaceHalfedgeIter h = om.fh_iter(fh); h.is_valid(); ++h) {
      const int v = om.to_vertex_handle(*h).idx();
      const int k = v == t[0] ? 0 : v == t[1] ? 1 : 2;
      const Eigen::Vector2f c = m.cornerUv(f, k);
      om.set_texcoord2D(*h, OMesh::TexCoord2D(c.x(), c.y()));
    }
  }
  return om;
}

}  // namespace

void writeMesh(const std::string& path, const Mesh& mesh) {
  quietOpenMesh();
  const std::string ext = lowerExtension(path);
  OpenMesh::IO::Options opt;
  if (ext == ".obj") {
    opt += OpenMesh::IO::Options::VertexNormal;
    opt += OpenMesh::IO::Options::FaceTexCoord;  // per-corner UVs: the seam stays right
  } else if (ext == ".ply") {
    opt += OpenMesh::IO::Options::Binary;
    opt += OpenMesh::IO::Options::VertexNormal;
    opt += OpenMesh::IO::Options::VertexTexCoord;
  } else if (ext == ".off") {
    opt += OpenMesh::IO::Options::VertexNormal;
  } else if (ext == ".stl") {
    opt += OpenMesh::IO::Options::Binary;
  } else {
    throw MeshIoError(path + ": unknown mesh format '" + ext +
                      "' (expected .obj, .ply, .off or .stl)");
  }
  const OMesh om = toOpenMesh(mesh);
  // OpenMesh writes into memory; the file itself goes through morph::writeFileAtomic, which
  // checks every write (a full disk or a size limit is an error, not a truncated file),
  // syncs, and renames into place.
  std::ostringstream os(std::ios::out | std::ios::binary);
  bool ok = false;
  {
    std::lock_guard<std::mutex> lock(openMeshIo());
    ok = OpenMesh::IO::write_mesh(om, os, ext, opt, 10);
  }
  if (!ok || !os) throw MeshIoError(path + ": cannot encode the mesh as '" + ext + "'");
  try {
    morph::writeFileAtomic(path, os.str());
  } catch (const morph::IoError& e) {
    throw MeshIoError(e.what());
  }
}

MeshFileInfo readMesh(const std::string& path, Mesh* out) {
  quietOpenMesh();
  OMesh om;
  OpenMesh::IO::Options opt;
  opt += OpenMesh::IO::Options::VertexNormal;
  opt += OpenMesh::IO::Options::VertexTexCoord;
  if (!std::filesystem::exists(path)) throw MeshIoError(path + ": no such file");
  if (!OpenMesh::IO::read_mesh(om, path, opt)) throw MeshIoError(path + ": cannot read the mesh");
  MeshFileInfo info;
  info.vertices = om.n_vertices();
  info.faces = om.n_faces();
  info.normals = opt.vertex_has_normal();
  info.texcoords = opt.vertex_has_texcoord() || opt.face_has_texcoord();
  if (out) {
    *out = Mesh{};
    for (const auto& v : om.vertices()) {
      const OMesh::Point p = om.point(v);
      out->positions.push_back(Vec3(p[0], p[1], p[2]));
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

}  // namespace skin
