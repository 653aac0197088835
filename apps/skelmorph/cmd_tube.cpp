// skelmorph tube CURVE --radius R: a generalized cylinder around one curve.
#include <cmath>
#include <iostream>

#include "app.h"
#include "skelmorph/io/error.h"
#include "skelmorph/morph/closure.h"
#include "skelmorph/morph/frames.h"
#include "skelmorph/skin/mesh_io.h"
#include "skelmorph/skin/profile.h"
#include "skelmorph/skin/tube.h"
#include "skelmorph/skin/tube_io.h"

namespace skelmorph::app {

void addTubeCommand(CLI::App& root) {
  struct Args {
    std::string curve, out;
    double radius = 0;
    skin::ProfileChoice profile;  // the defaults --help shows
    skin::TubeOptions options;
    skin::Precision precision = skin::Precision::Float;
    DccOptions dcc;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = root.add_subcommand("tube", "Sweep a cross-section along a curve into a mesh");
  cmd->add_option("CURVE", args->curve, "skeleton curve (.xyz or .obj); RPAF frames")->required();
  cmd->add_option("--radius", args->radius, "tube radius (world units), > 0")->required();
  cmd->add_option("--sides", args->profile.sides, "sides of the circle profile")
      ->check(CLI::Range(3, skin::kMaxProfilePoints))
      ->capture_default_str();
  cmd->add_option("--profile", args->profile.name,
                  "circle, square, or a file of 'y z' lines (a closed polygon, unit scale)")
      ->capture_default_str();
  cmd->add_option("--rotation", args->profile.rotation,
                  "turn the profile about the tangent (radians)")
      ->capture_default_str();
  addEnumOption(cmd, "--caps", args->options.caps, skin::kCapsNames, "end caps");
  cmd->add_option("--cap-rings", args->options.capRings, "rings of a round cap")
      ->check(CLI::Range(1, skin::kMaxCapRings))
      ->capture_default_str();
  addEnumOption(cmd, "--uv", args->options.uvUnits, skin::kUvUnitsNames,
                "texture coordinate units: world or normalized");
  cmd->add_flag("--limit-radius", args->options.limitRadius,
                "shrink the radius where it exceeds the curve's radius of curvature");
  cmd->add_option("-o,--output", args->out, "mesh file: .obj, .ply, .off or .stl")->required();
  addEnumOption(cmd, "--precision", args->precision, skin::kPrecisionNames,
                "binary PLY positions: float (32-bit, as DCC tools write PLY) or double");
  addDccOptions(cmd, args->dcc);
  cmd->footer(
      "Example:\n  skelmorph tube spine.xyz --radius 0.2 --sides 24 --caps round -o spine.ply\n");
  cmd->callback([args]() {
    if (!(args->radius > 0) || !std::isfinite(args->radius))
      throw io::InputError("--radius must be a positive number of world units");
    if (!std::isfinite(args->profile.rotation)) throw io::InputError("--rotation must be finite");
    skin::requireMeshFormat(args->out);  // before any work
    skin::TubeOptions o = args->options;
    o.profile = skin::resolveProfile(args->profile);
    o.radius = morph::ScalarField::constant(args->radius);
    o.onTightBend = [&](const skin::TightBend& b) {
      std::cerr << "skelmorph: warning: " << args->curve << ": tight bend at vertex " << b.vertex
                << " (arc length " << b.arcLength << "): radius times curvature is "
                << b.radiusCurvature << ", the rings cross inside the bend";
      if (o.limitRadius)
        std::cerr << "; radius limited to " << b.limitedTo;
      else
        std::cerr << " (--limit-radius shrinks it there)";
      std::cerr << "\n";
    };
    const std::vector<morph::Vec3> points = readCurveArg(args->curve, args->dcc.object(0, 1));
    // A closed curve (last point = first): a tube closed on itself, on frames that close.
    o.closed = morph::isClosed(points);
    const morph::Curve curve{points,
                             morph::polylineFrames(points, morph::FrameType::Rpaf, o.closed)};
    o.interrupter = signalInterrupter();
    // Written as it is swept: the mesh is never held whole (skin/tube_io.h).
    skin::writeTube(args->out, curve, o, args->dcc.upAxis(), args->precision);
  });
}

}  // namespace skelmorph::app