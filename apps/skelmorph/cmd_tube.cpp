// skelmorph tube CURVE --radius R: a generalized cylinder around one curve.
#include <cmath>
#include <iostream>

#include "app.h"
#include "morph/frames.h"
#include "io/error.h"
#include "skin/mesh_io.h"
#include "skin/tube.h"

namespace app {

void addTubeCommand(CLI::App& root) {
  struct Args {
    std::string curve, out, profile = "circle", caps, uv;
    double radius = 0, rotation = 0;
    int sides = 16, capRings = 8;
    bool limit = false;
  };
  auto args = std::make_shared<Args>();
  const skin::TubeOptions defaults;
  args->sides = defaults.profile.size();
  args->capRings = defaults.capRings;
  args->caps = defaults.caps == skin::Caps::None   ? "none"
               : defaults.caps == skin::Caps::Flat ? "flat"
                                                   : "round";
  args->uv = defaults.uvUnits == skin::UvUnits::World ? "world" : "normalized";
  CLI::App* cmd = root.add_subcommand("tube", "Sweep a cross-section along a curve into a mesh");
  cmd->add_option("CURVE", args->curve, "skeleton curve (.xyz or .obj); RPAF frames")->required();
  cmd->add_option("--radius", args->radius, "tube radius (world units), > 0")->required();
  cmd->add_option("--sides", args->sides, "sides of the circle profile")
      ->check(CLI::Range(3, 100000))
      ->capture_default_str();
  cmd->add_option("--profile", args->profile,
                  "circle, square, or a file of 'y z' lines (a closed polygon, unit scale)")
      ->capture_default_str();
  cmd->add_option("--rotation", args->rotation, "turn the profile about the tangent (radians)")
      ->capture_default_str();
  cmd->add_option("--caps", args->caps, "end caps")
      ->check(CLI::IsMember({"none", "flat", "round"}))
      ->capture_default_str();
  cmd->add_option("--cap-rings", args->capRings, "rings of a round cap")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  cmd->add_option("--uv", args->uv, "texture coordinate units: world or normalized")
      ->check(CLI::IsMember({"world", "normalized"}))
      ->capture_default_str();
  cmd->add_flag("--limit-radius", args->limit,
                "shrink the radius where it exceeds the curve's radius of curvature");
  cmd->add_option("-o,--output", args->out, "mesh file: .obj, .ply, .off or .stl")->required();
  cmd->footer(
      "Example:\n  skelmorph tube spine.xyz --radius 0.2 --sides 24 --caps round -o spine.ply\n");
  cmd->callback([args]() {
    if (!(args->radius > 0) || !std::isfinite(args->radius))
      throw io::InputError("--radius must be a positive number of world units");
    if (!std::isfinite(args->rotation)) throw io::InputError("--rotation must be finite");
    skin::requireMeshFormat(args->out);  // before any work
    skin::TubeOptions o;
    if (args->profile == "circle") {
      o.profile = skin::Profile::circle(args->sides);
      if (args->rotation != 0)
        o.profile = skin::Profile::polygon(o.profile.points(), args->rotation);
    } else if (args->profile == "square") {
      o.profile = skin::Profile::polygon(skin::Profile::square().points(), args->rotation);
    } else {
      o.profile = skin::Profile::fromFile(args->profile, args->rotation);
    }
    o.radius = morph::ScalarField::constant(args->radius);
    o.caps = args->caps == "none"   ? skin::Caps::None
             : args->caps == "flat" ? skin::Caps::Flat
                                    : skin::Caps::Round;
    o.capRings = args->capRings;
    o.uvUnits = args->uv == "world" ? skin::UvUnits::World : skin::UvUnits::Normalized;
    o.limitRadius = args->limit;
    o.onTightBend = [&](const skin::TightBend& b) {
      std::cerr << "skelmorph: warning: " << args->curve << ": tight bend at vertex " << b.vertex
                << " (arc length " << b.arcLength << "): radius times curvature is "
                << b.radiusCurvature << ", the rings cross inside the bend";
      if (args->limit)
        std::cerr << "; radius limited to " << b.limitedTo;
      else
        std::cerr << " (--limit-radius shrinks it there)";
      std::cerr << "\n";
    };
    const std::vector<morph::Vec3> points = readCurveArg(args->curve);
    const morph::Curve curve{points, morph::computeFrames(points, morph::FrameType::Rpaf)};
    skin::writeMesh(args->out, skin::buildTube(curve, o));
  });
}

}  // namespace app
