// skelmorph render FILE.vdb|FILE.obj -o OUT.png|OUT.exr: a preview of one file.
#include "app.h"
#include "skelmorph/io/error.h"
#include "skelmorph/io/format.h"
#include "skelmorph/preview/mesh_read.h"
#include "skelmorph/preview/render.h"
#include "skelmorph/vdb/vdb_io.h"

namespace skelmorph::app {

void addRenderCommand(CLI::App& root) {
  struct Args {
    std::string in, out;
    preview::RenderOptions options;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd =
      root.add_subcommand("render", "Render a .vdb level set or a mesh file to PNG or EXR");
  cmd->add_option("FILE", args->in, ".vdb (its level sets) or a mesh (.obj, .ply, .off, .stl)")
      ->required();
  cmd->add_option("-o,--output", args->out, "image: .png (8-bit sRGB) or .exr (RGBA, Z, N)")
      ->required();
  cmd->add_option("--width", args->options.width, "pixels (width x height at most 8192 x 8192)")
      ->check(CLI::Range(1, preview::kMaxSide))
      ->capture_default_str();
  cmd->add_option("--height", args->options.height, "pixels")
      ->check(CLI::Range(1, preview::kMaxSide))
      ->capture_default_str();
  cmd->add_option("--samples", args->options.samples, "rays per pixel")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  cmd->footer("Example:\n  skelmorph render out/fig5_blob.0024.vdb -o blob.png --samples 4\n");
  cmd->callback([args]() {
    const io::Format image =
        io::requireFormat(args->out, {io::Format::Png, io::Format::Exr}, "image");
    preview::Renderer r;
    Vec3Bounds bounds;
    if (io::formatOf(args->in) == io::Format::Vdb) {
      for (const openvdb::FloatGrid::Ptr& f : vdb::readLevelSets(args->in)) {
        if (f->tree().activeVoxelCount() == 0) continue;  // an empty level set shows nothing
        const openvdb::CoordBBox box = f->evalActiveVoxelBoundingBox();
        const openvdb::Vec3d lo = f->indexToWorld(box.min()), hi = f->indexToWorld(box.max());
        const morph::Vec3 a(lo.x(), lo.y(), lo.z()), b(hi.x(), hi.y(), hi.z());
        if (!a.allFinite() || !b.allFinite())
          throw io::InputError(args->in + ": level set \"" + f->getName() +
                               "\" reaches beyond the finite numbers");
        bounds.add(a);
        bounds.add(b);
        r.addLevelSet(f);
      }
      if (bounds.empty())
        throw io::InputError(args->in + ": its level sets are empty; there is nothing to render");
    } else {
      skin::Mesh m;
      preview::readMesh(args->in, &m);
      for (std::size_t v = 0; v < m.positions.size(); ++v)
        if (!m.positions[v].allFinite())
          throw io::InputError(args->in + ": vertex " + std::to_string(v + 1) +
                               " is not finite (NaN or infinite coordinates)");
      if (m.triangles.empty()) throw io::InputError(args->in + ": has no triangles");
      if (m.normals.size() != m.positions.size())
        m.normals.assign(m.positions.size(), Eigen::Vector3f::UnitZ());
      for (const auto& p : m.positions)
        bounds.add(p);
      r.addMesh(m);
    }
    const preview::Camera camera = preview::frameBounds(
        bounds.lo, bounds.hi, 35, double(args->options.width) / args->options.height);
    args->options.interrupter = signalInterrupter();
    const preview::Image img = r.render(camera, args->options);
    if (image == io::Format::Png)
      preview::writePng(args->out, img);
    else
      preview::writeExr(args->out, img);
  });
}

}  // namespace skelmorph::app