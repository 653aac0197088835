// skelmorph blend A B --t T: one blended curve between two key curves.
#include <cmath>

#include "app.h"
#include "skelmorph/io/error.h"
#include "skelmorph/morph/blend.h"
#include "skelmorph/morph/curve_io.h"

namespace skelmorph::app {

void addBlendCommand(CLI::App& root) {
  struct Args {
    std::string a, b, out;
    double t = 0;
    int samples = 0;
    double twist = 0;
    morph::BlendOptions options;  // the defaults --help shows
    DccOptions dcc;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = root.add_subcommand("blend", "Blend key curve A into key curve B at time t");
  cmd->add_option("A", args->a, "first key curve (.xyz or .obj), t = 0")->required();
  cmd->add_option("B", args->b, "second key curve (.xyz or .obj), t = 1")->required();
  cmd->add_option("--t", args->t, "blend time in [0, 1]")->required()->check(CLI::Range(0.0, 1.0));
  addEnumOption(cmd, "--method", args->options.method, morph::kMethodNames,
                "q: slerp of the frame progressions (linear angular velocity); a: lerp of "
                "turning and binormal angles (curvature, torsion)");
  cmd->add_option("--samples", args->samples,
                  "resample both keys to N points by arc length (default: use the points as "
                  "given; both keys must then have the same count)")
      ->check(CLI::Range(2, morph::kMaxCurvePoints));
  cmd->add_option("--twist", args->twist,
                  "constant twist (radians) about the tangent added to the second key's frames")
      ->capture_default_str();
  addEnumOption(cmd, "--twist-mode", args->options.twistMode, morph::kTwistModeNames,
                "separate: twist interpolated apart, geometry unchanged; global: the twisted "
                "progression is interpolated (paper 5.1)");
  addEnumOption(cmd, "--frame", args->options.frame, morph::kFrameTypeNames,
                "adapted frame of both keys: rpaf or frenet");
  addEnumOption(cmd, "--roll", args->options.roll, morph::kRollNames,
                "frenet: both keys start with the Frenet frame at their first bend; minimal: "
                "roll the second key to minimise the deformation measure");
  cmd->add_option("-o,--output", args->out, "output curve (.xyz or .obj), written atomically")
      ->required();
  addDccOptions(cmd, args->dcc);
  cmd->footer(
      "Example:\n  skelmorph blend segment.xyz spiral.obj --t 0.5 --samples 40 -o mid.obj\n"
      "  skelmorph blend key.xyz key.xyz --t 0.5 --twist 3.141592653589793 --twist-mode global "
      "-o straight.xyz\n");
  cmd->callback([args]() {
    morph::KeyPair keys = morph::matchKeys(readCurveArg(args->a, args->dcc.object(0, 2)),
                                           readCurveArg(args->b, args->dcc.object(1, 2)),
                                           args->samples, args->a, args->b, "--samples N");
    if (!std::isfinite(args->twist))
      throw io::InputError("--twist must be a finite angle in radians");
    if (args->twist != 0) keys.key1.twist = morph::ScalarField::constant(args->twist);
    // Two closed keys (last point = first, as files spell loops) blend into closed curves.
    morph::BlendOptions options = args->options;
    options.closed = keys.closed;
    const morph::Curve c = morph::blend(keys.key0, keys.key1, args->t, options);
    morph::writePolyline(args->out, c.points, args->dcc.upAxis());
  });
}

}  // namespace skelmorph::app