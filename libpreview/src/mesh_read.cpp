#include "preview/mesh_read.h"

#include <mutex>

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include "io/error.h"
#include "io/input.h"
#include "skin/mesh_io.h"

namespace preview {
namespace {

struct Traits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3f;
  using TexCoord2D = OpenMesh::Vec2f;
  VertexAttributes(OpenMesh::Attributes::Normal | OpenMesh::Attributes::TexCoord2D);
  HalfedgeAttributes(OpenMesh::Attributes::TexCoord2D | OpenMesh::Attributes::PrevHalfedge);
};
using OMesh = OpenMesh::TriMesh_ArrayKernelT<Traits>;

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

}  // namespace

MeshFileInfo readMesh(const std::string& path, skin::Mesh* out) {
  skin::requireMeshFormat(path);
  io::requireRegularFile(path, "mesh");
  quietOpenMesh();
  OMesh om;
  OpenMesh::IO::Options opt;
  opt += OpenMesh::IO::Options::VertexNormal;
  opt += OpenMesh::IO::Options::VertexTexCoord;
  bool ok = false;
  {
    std::lock_guard<std::mutex> lock(openMeshIo());
    ok = OpenMesh::IO::read_mesh(om, path, opt);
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

}  // namespace preview
