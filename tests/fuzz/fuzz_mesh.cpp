// Fuzz target: the mesh reader of `skelmorph render` (preview::readMesh, OpenMesh) on the
// bytes after the first, written to a scratch file whose extension the first byte picks
// (modulo 4: 0 .obj, 1 .ply, 2 .off, 3 .stl; the seeds use '0' to '3'); then the render
// command's checks (non-finite vertices and no triangles refused) and an 8x8 render of what
// they accept. Anything but an io::InputError is a bug, and so are a mesh whose triangles
// index past its vertices, counts that disagree with the reader's, and an image of the
// wrong size.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_scratch.h"
#include "skelmorph/io/error.h"
#include "skelmorph/preview/mesh_read.h"
#include "skelmorph/preview/render.h"

using namespace skelmorph;

namespace {

void renderMesh(skin::Mesh& m) {
  // As cmd_render.cpp: non-finite vertices and meshes with no triangles are refused.
  for (const skin::Vec3& p : m.positions)
    if (!p.allFinite()) return;
  if (m.triangles.empty()) return;
  if (m.normals.size() != m.positions.size())
    m.normals.assign(m.positions.size(), Eigen::Vector3f::UnitZ());
  skin::Vec3 lo = m.positions.front(), hi = lo;
  for (const skin::Vec3& p : m.positions)
    lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  preview::Renderer r;
  r.addMesh(m);
  preview::RenderOptions o;
  o.width = o.height = 8;
  const preview::Camera camera = preview::frameBounds(lo, hi, 35, 1.0);
  const preview::Image img = r.render(camera, o);
  if (img.width != 8 || img.height != 8 || img.rgba.size() != 64 || img.z.size() != 64)
    fuzz::fail("the render is not 8 x 8 pixels");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  static const fuzz::Scratch scratch;
  static const char* const kNames[] = {"mesh.obj", "mesh.ply", "mesh.off", "mesh.stl"};
  const std::string path = scratch.write(kNames[data[0] % 4], data + 1, size - 1);
  try {
    skin::Mesh m;
    const preview::MeshFileInfo info = preview::readMesh(path, &m);
    if (info.vertices != m.positions.size() || info.faces != m.triangles.size())
      fuzz::fail("readMesh's counts disagree with the mesh it returns");
    if (m.normals.size() != m.positions.size() || m.uv.size() != m.positions.size())
      fuzz::fail("readMesh returns normals or UVs not one per vertex");
    for (const auto& t : m.triangles)
      for (int v : t)
        if (v < 0 || static_cast<std::size_t>(v) >= m.positions.size())
          fuzz::fail("a triangle index is out of range");
    renderMesh(m);
  } catch (const io::InputError&) {  // bad input, said so: fine
  }
  return 0;
}
