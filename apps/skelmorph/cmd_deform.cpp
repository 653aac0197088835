// skelmorph deform MESH --rest REST --to CURVE: the user's own mesh bound to a rest curve and
// carried along a target curve (axial deformation, skin/axial.h); --keys K0 K1 --t T carries
// it along the in-between of two keys, bound to the first key as the blend frames it.
#include <cmath>
#include <iostream>
#include <optional>

#include "app.h"
#include "skelmorph/io/error.h"
#include "skelmorph/io/format.h"
#include "skelmorph/morph/blend.h"
#include "skelmorph/morph/resample.h"
#include "skelmorph/skin/mesh_io.h"
#include "skelmorph/skin/user_mesh_binding.h"

namespace skelmorph::app {

namespace {

struct DeformArgs {
  std::string mesh, out, rest, to, object;
  bool objectGiven = false;
  std::vector<std::string> keys;
  std::optional<double> t;
  int samples = 0;
  skin::AxialOptions axial;     // the defaults --help shows
  std::string falloff = "0";    // as given: world units, or "20%" of the zone
  morph::BlendOptions options;  // for --keys
  morph::UpAxis up = morph::UpAxis::Z;
  skin::Precision precision = skin::Precision::Float;  // a PLY written from another format
};

// The rest and target curves: --rest and --to framed by their own shapes (the binding frames
// a curve given without frames), or the blend of --keys at 0 and at --t with its own frames.
void curvesOf(const DeformArgs& args, morph::Curve& rest, morph::Curve& target) {
  if (!args.keys.empty()) {
    const morph::KeyPair keys =
        morph::matchKeys(readCurveArg(args.keys[0]), readCurveArg(args.keys[1]), args.samples,
                         args.keys[0], args.keys[1], "--samples N");
    morph::BlendOptions options = args.options;
    options.closed = keys.closed;
    const morph::Blender blender(keys.key0, keys.key1, options);
    blender.evaluate(0, rest);
    blender.evaluate(*args.t, target);
    return;
  }
  morph::KeyPair pair = morph::matchKeys(readCurveArg(args.rest), readCurveArg(args.to),
                                         args.samples, args.rest, args.to, "--samples N");
  rest.points = std::move(pair.key0.points);
  target.points = std::move(pair.key1.points);
}

void printSummary(const std::string& mesh, const skin::AxialSummary& s) {
  if (s.ambiguous > 0) {
    std::cerr << "skelmorph: warning: " << mesh << ": " << s.ambiguous
              << " vertices are as near to two places of the rest curve (bound to the first "
                 "along it), e.g. vertex "
              << s.ambiguousFirst.front().vertex << " at arc length "
              << s.ambiguousFirst.front().arc << " and " << s.ambiguousFirst.front().other << "\n";
  }
  if (s.folded > 0) {
    std::cerr << "skelmorph: warning: " << mesh << ": " << s.folded
              << " vertices lie where the rest curve bends tighter than their distance to it "
                 "(curvature times distance >= 1), e.g. vertex "
              << s.foldedFirst.front().vertex << " at arc length " << s.foldedFirst.front().arc
              << "\n";
  }
}

void deform(const DeformArgs& args) {
  const morph::UpAxis up = args.up;
  skin::requireUserMeshFormat(args.mesh, "mesh");
  const io::Format outFormat = skin::requireUserMeshFormat(args.out, "output mesh");
  std::optional<std::string> object;
  if (args.objectGiven) object = args.object;
  const skin::UserMesh mesh = skin::readUserMesh(args.mesh, object, up);
  skin::requireCarried(mesh, outFormat);  // before the work: what PLY and OFF cannot hold
  morph::Curve rest, target;
  curvesOf(args, rest, target);
  const skin::UserMeshBinding binding(mesh, rest, args.axial, nullptr, signalInterrupter());
  printSummary(args.mesh, binding.vertices().summary());
  skin::AxialDeformOptions o;
  o.interrupter = signalInterrupter();
  std::vector<morph::Vec3> positions, normals;
  binding.deform(target, positions, normals, o);
  skin::writeUserMeshAs(mesh, positions, mesh.normals.empty() ? nullptr : &normals, args.out, up,
                        args.precision, signalInterrupter());
}

}  // namespace

void addDeformCommand(CLI::App& root) {
  auto args = std::make_shared<DeformArgs>();
  CLI::App* cmd = root.add_subcommand(
      "deform", "Carry a mesh along a curve: bound to a rest curve, deformed by a target");
  cmd->add_option("MESH", args->mesh, "the mesh (.obj, .ply or .off), any topology")->required();
  CLI::Option* rest =
      cmd->add_option("--rest", args->rest, "rest curve (.xyz or .obj) the mesh is bound to");
  CLI::Option* to = cmd->add_option("--to", args->to, "target curve, as many points as --rest");
  CLI::Option* keys = cmd->add_option("--keys", args->keys,
                                      "two key curves K0 K1: bound to K0, carried to the "
                                      "in-between at --t (method Q or A, as blend)")
                          ->expected(2);
  CLI::Option* t = cmd->add_option("--t", args->t, "blend time in [0, 1] with --keys")
                       ->check(CLI::Range(0.0, 1.0));
  rest->needs(to);
  to->needs(rest);
  keys->needs(t);
  t->needs(keys);
  keys->excludes(rest);
  rest->excludes(keys);
  addEnumOption(cmd, "--method", args->options.method, morph::kMethodNames,
                "with --keys: q (slerp of the progressions) or a (angles)");
  cmd->add_option("--samples", args->samples,
                  "resample both curves to N points by arc length (default: as given; then "
                  "they must have the same count)")
      ->check(CLI::Range(2, morph::kMaxCurvePoints));
  cmd->add_option("--zone", args->axial.zone,
                  "vertices within this distance of the curve follow it (world units; default "
                  "every vertex)");
  cmd->add_option("--falloff", args->falloff,
                  "beyond --zone the weight falls smoothly to 0 over this distance: world units "
                  "(0.25), or a percentage of --zone (20%)")
      ->capture_default_str();
  cmd->add_option("--object", args->object, "the OBJ object of MESH to deform, by its 'o' name")
      ->each([args](const std::string&) { args->objectGiven = true; });
  addEnumOption(cmd, "--up", args->up, morph::kUpAxisNames,
                "axes of the mesh file read and written: z or y");
  addEnumOption(cmd, "--precision", args->precision, skin::kPrecisionNames,
                "PLY positions written from an OBJ or OFF: float or double (a PLY MESH keeps "
                "its own types)");
  cmd->add_option("-o,--output", args->out,
                  "the deformed mesh: .obj, .ply or .off (MESH's own format keeps every byte "
                  "of it but the positions and normals; another is written anew from its "
                  "faces, normals and UVs, docs/deform.md)")
      ->required();
  cmd->footer(
      "Example:\n  skelmorph deform snake.obj --rest straight.xyz --to coil.xyz -o coiled.obj\n"
      "  skelmorph deform snake.obj --keys segment.xyz spiral.obj --t 0.5 --samples 64 "
      "-o mid.obj\n");
  cmd->callback([args]() {
    if (args->keys.empty() && args->rest.empty())
      throw io::InputError("give --rest REST --to CURVE, or --keys K0 K1 --t T");
    if (!(args->axial.zone > 0) || std::isnan(args->axial.zone))
      throw io::InputError("--zone must be a positive distance in world units");
    skin::parseFalloff(args->falloff, args->axial, "--falloff");  // the library's rule
    args->axial = skin::resolveFalloff(args->axial);
    deform(*args);
  });
}

}  // namespace skelmorph::app
