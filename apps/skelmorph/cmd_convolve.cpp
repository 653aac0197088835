// skelmorph convolve CURVE... --radius R --voxel H: a convolution surface as VDB and mesh.
#include <cmath>
#include <cstdio>
#include <exception>
#include <future>
#include <iostream>

#include "app.h"
#include "skelmorph/io/atomic_file.h"
#include "skelmorph/io/error.h"
#include "skelmorph/io/format.h"
#include "skelmorph/skin/mesh_io.h"
#include "skelmorph/vdb/convolution.h"
#include "skelmorph/vdb/vdb_io.h"
#include "skelmorph/vdb/velocity.h"

namespace skelmorph::app {

void addConvolveCommand(CLI::App& root) {
  struct Args {
    std::vector<std::string> curves;
    std::string vdb, mesh;
    double radius = 0, voxel = 0, adaptivity = 0, lambda = 0;
    int frame = 0;
    std::string velocity = "velocity";
    skin::Precision precision = skin::Precision::Float;
    DccOptions dcc;
  };
  auto args = std::make_shared<Args>();
  const vdb::ConvolutionOptions defaults;
  args->lambda = defaults.lambda;
  CLI::App* cmd = root.add_subcommand(
      "convolve", "Blend curves into one convolution implicit surface: OpenVDB grids and a mesh");
  cmd->add_option("CURVE", args->curves, "skeleton curves (.xyz or .obj); they blend")->required();
  cmd->add_option("--radius", args->radius, "surface radius around each curve (world units)")
      ->required();
  cmd->add_option("--voxel", args->voxel, "voxel size (world units)")->required();
  cmd->add_option("--adaptivity", args->adaptivity, "mesh adaptivity in [0, 1]")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--lambda", args->lambda,
                  "kernel support over radius, > 1: more blending, more bulge at joints")
      ->capture_default_str();
  cmd->add_option("--frame", args->frame, "frame number stored in the grids' metadata")
      ->capture_default_str();
  cmd->add_option("-o,--output", args->vdb, "VDB file with grids 'surface' and 'density'");
  cmd->add_option("--mesh", args->mesh, "mesh of the surface: .obj, .ply, .off or .stl");
  addEnumOption(cmd, "--precision", args->precision, skin::kPrecisionNames,
                "binary PLY positions: float (32-bit, as DCC tools write PLY) or double");
  cmd->add_option("--velocity", args->velocity,
                  "name of the .vdb's velocity grid (zero: the curves do not move here)")
      ->capture_default_str();
  addDccOptions(cmd, args->dcc);
  cmd->footer(
      "Example:\n  skelmorph convolve trunk.xyz branch.xyz --radius 0.1 --voxel 0.01 "
      "-o tree.vdb --mesh tree.obj\n");
  cmd->callback([args]() {
    if (!(args->radius > 0) || !std::isfinite(args->radius))
      throw io::InputError("--radius must be a positive number of world units");
    if (!(args->voxel > 0) || !std::isfinite(args->voxel))
      throw io::InputError("--voxel must be a positive number of world units");
    vdb::requireAdaptivity(args->adaptivity, "--adaptivity");
    vdb::requireVelocityName(args->velocity, "--velocity");
    if (args->vdb.empty() && args->mesh.empty())
      throw io::InputError("nothing to write: give -o OUT.vdb and/or --mesh OUT.obj");
    // Every output is checked before any work: a bad --mesh must not leave a .vdb behind.
    if (!args->vdb.empty()) io::requireFormat(args->vdb, {io::Format::Vdb}, "grid");
    if (!args->mesh.empty()) skin::requireMeshFormat(args->mesh);
    for (const std::string* out : {&args->vdb, &args->mesh})
      if (!out->empty()) io::requireWritableOutput(*out);  // a folder missing: exit 1, no file
    std::vector<vdb::ConvolutionCurve> curves;
    for (std::size_t k = 0; k < args->curves.size(); ++k)
      curves.push_back({readCurveArg(args->curves[k], args->dcc.object(k, args->curves.size())),
                        morph::ScalarField::constant(args->radius), 1.0});
    vdb::ConvolutionOptions o;
    o.voxelSize = args->voxel;
    o.lambda = args->lambda;
    o.frame = args->frame;
    o.interrupter = signalInterrupter();
    const vdb::ConvolutionGrids grids = vdb::convolve(curves, o);
    const morph::UpAxis up = args->dcc.upAxis();
    // The .vdb is encoded on a thread of its own (OpenVDB's writer is serial) while the mesh
    // is made on the others. The mesh is written once the .vdb is: a failed .vdb (a full
    // disk) leaves no mesh, as when one was written after the other.
    std::future<void> vdbWritten;
    if (!args->vdb.empty())  // the curves do not move: a velocity of zero
      vdbWritten = std::async(std::launch::async, [&] {
        vdb::VelocityOptions vo;
        vo.name = args->velocity;
        vo.frame = args->frame;
        vo.interrupter = signalInterrupter();
        vdb::writeConvolution(args->vdb, grids, {}, vo, up, signalInterrupter());
      });
    skin::Mesh mesh;
    std::exception_ptr meshFailed;
    if (!args->mesh.empty()) {
      try {
        mesh = vdb::meshLevelSet(*grids.surface, args->adaptivity, 0.0, signalInterrupter());
      } catch (...) {
        meshFailed = std::current_exception();
      }
    }
    if (vdbWritten.valid()) vdbWritten.get();
    // The call writes both files or neither: a mesh stopped or failed after the .vdb was in
    // place takes the .vdb away again (docs/reliability.md).
    try {
      if (meshFailed) std::rethrow_exception(meshFailed);
      if (!args->mesh.empty())
        skin::writeMesh(args->mesh, mesh, signalInterrupter(), up, args->precision);
    } catch (...) {
      if (!args->vdb.empty()) std::remove(args->vdb.c_str());
      throw;
    }
    std::cout << "surface: " << grids.surface->activeVoxelCount()
              << " active voxels, density: " << grids.density->activeVoxelCount()
              << " active voxels";
    if (!args->mesh.empty())
      std::cout << ", mesh: " << mesh.vertexCount() << " vertices, " << mesh.triangleCount()
                << " triangles";
    std::cout << "\n";
    keepUntilExit(grids.surface);  // freed by the process's end, not leaf by leaf
    keepUntilExit(grids.density);
  });
}

}  // namespace skelmorph::app