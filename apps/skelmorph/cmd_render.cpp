// skelmorph render FILE.vdb|FILE.obj -o OUT.png|OUT.exr: a preview of one file.
#include <filesystem>

#include <openvdb/io/File.h>

#include "app.h"
#include "skin/convolution.h"
#include "skin/mesh_io.h"
#include "skin/render.h"

namespace app {

void addRenderCommand(CLI::App& root) {
  struct Args {
    std::string in, out;
    skin::RenderOptions options;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd =
      root.add_subcommand("render", "Render a .vdb level set or a mesh file to PNG or EXR");
  cmd->add_option("FILE", args->in, ".vdb (its level sets) or a mesh (.obj, .ply, .off, .stl)")
      ->required();
  cmd->add_option("-o,--output", args->out, "image: .png (8-bit sRGB) or .exr (RGBA, Z, N)")
      ->required();
  cmd->add_option("--width", args->options.width, "pixels")
      ->check(CLI::Range(1, 16384))
      ->capture_default_str();
  cmd->add_option("--height", args->options.height, "pixels")
      ->check(CLI::Range(1, 16384))
      ->capture_default_str();
  cmd->add_option("--samples", args->options.samples, "rays per pixel")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  cmd->footer("Example:\n  skelmorph render out/fig5_blob.0024.vdb -o blob.png --samples 4\n");
  cmd->callback([args]() {
    const std::string ext = std::filesystem::path(args->out).extension().string();
    if (ext != ".png" && ext != ".exr")
      throw BadInput(args->out + ": the image must be .png or .exr");
    if (!std::filesystem::exists(args->in)) throw BadInput(args->in + ": no such file");
    skin::Renderer r;
    Vec3Bounds bounds;
    if (std::filesystem::path(args->in).extension() == ".vdb") {
      openvdb::initialize();
      openvdb::GridPtrVecPtr grids;
      try {
        openvdb::io::File file(args->in);
        file.open();
        grids = file.getGrids();
        file.close();
      } catch (const std::exception& e) {
        throw BadInput(args->in + ": cannot read the VDB file: " + e.what());
      }
      std::size_t levelSets = 0;
      for (const auto& g : *grids) {
        auto f = openvdb::gridPtrCast<openvdb::FloatGrid>(g);
        if (!f || f->getGridClass() != openvdb::GRID_LEVEL_SET) continue;
        const openvdb::CoordBBox box = f->evalActiveVoxelBoundingBox();
        const openvdb::Vec3d lo = f->indexToWorld(box.min()), hi = f->indexToWorld(box.max());
        bounds.add(morph::Vec3(lo.x(), lo.y(), lo.z()));
        bounds.add(morph::Vec3(hi.x(), hi.y(), hi.z()));
        r.addLevelSet(f);
        ++levelSets;
      }
      if (levelSets == 0) throw BadInput(args->in + ": holds no float level set grid");
    } else {
      skin::Mesh m;
      try {
        skin::readMesh(args->in, &m);
      } catch (const morph::Error& e) {
        throw BadInput(e.what());
      }
      if (m.triangles.empty()) throw BadInput(args->in + ": has no triangles");
      if (m.normals.size() != m.positions.size())
        m.normals.assign(m.positions.size(), Eigen::Vector3f::UnitZ());
      for (const auto& p : m.positions)
        bounds.add(p);
      r.addMesh(m);
    }
    const skin::Camera camera = skin::frameBounds(
        bounds.lo, bounds.hi, 35, double(args->options.width) / args->options.height);
    const skin::Image img = r.render(camera, args->options);
    if (ext == ".png")
      skin::writePng(args->out, img);
    else
      skin::writeExr(args->out, img);
  });
}

}  // namespace app
