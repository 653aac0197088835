// skelmorph blend A B --t T: one blended curve between two key curves; skelmorph blend K0 K1
// [K2 ...] --weights w0,w1[,...]: the keys mixed by weights in intrinsic space (morph/mix.h).
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <optional>

#include "app.h"
#include "skelmorph/io/error.h"
#include "skelmorph/morph/blend.h"
#include "skelmorph/morph/curve_io.h"
#include "skelmorph/morph/mix.h"

namespace skelmorph::app {

namespace {

// What both forms take from the command line.
struct BlendArgs {
  std::vector<std::string> keys;
  std::string out;
  std::optional<double> t;
  std::string weightsText;      // --weights as given: w0,w1,...
  std::vector<double> weights;  // parsed by parseWeights
  int samples = 0;
  double twist = 0;
  morph::BlendOptions options;  // the defaults --help shows
  DccOptions dcc;
};

void blendTwo(const BlendArgs& args) {
  morph::KeyPair keys = morph::matchKeys(readCurveArg(args.keys[0], args.dcc.object(0, 2)),
                                         readCurveArg(args.keys[1], args.dcc.object(1, 2)),
                                         args.samples, args.keys[0], args.keys[1], "--samples N");
  if (args.twist != 0) keys.key1.twist = morph::ScalarField::constant(args.twist);
  // Two closed keys (last point = first, as files spell loops) blend into closed curves.
  morph::BlendOptions options = args.options;
  options.closed = keys.closed;
  const morph::Curve c = morph::blend(keys.key0, keys.key1, *args.t, options);
  morph::writePolyline(args.out, c.points, args.dcc.upAxis());
}

// "w0,w1,...": every field a number (CLI11's delimiter drops empty fields: "0.5,,0.5" was
// taken as two weights); a field that is empty or no number is named by its position.
std::vector<double> parseWeights(const std::string& text) {
  if (text.empty())
    throw io::InputError("--weights: empty; expected one weight per key, w0,w1,...");
  std::vector<double> out;
  std::size_t start = 0, count = 1;
  for (char c : text)
    count += c == ',';
  for (std::size_t field = 1; field <= count; ++field) {
    const std::size_t end = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, end - start);
    const std::string at =
        "--weights '" + text + "': field " + std::to_string(field) + " of " + std::to_string(count);
    if (item.empty()) throw io::InputError(at + " is empty; expected a number");
    char* stop = nullptr;
    errno = 0;
    const double v = std::strtod(item.c_str(), &stop);
    if (stop != item.c_str() + item.size() || item.find_first_of(" \t") != std::string::npos)
      throw io::InputError(at + " ('" + item + "') is not a number");
    if (errno == ERANGE && !std::isfinite(v))
      throw io::InputError(at + " ('" + item + "') is beyond the doubles");
    out.push_back(v);
    start = end + 1;
  }
  return out;
}

void mixKeys(const BlendArgs& args) {
  const std::size_t K = args.keys.size();
  if (args.weights.size() != K)
    throw io::InputError("--weights has " + std::to_string(args.weights.size()) + " values for " +
                         std::to_string(K) + " keys");
  std::vector<std::vector<morph::Vec3>> points;
  for (std::size_t k = 0; k < K; ++k)
    points.push_back(readCurveArg(args.keys[k], args.dcc.object(k, K)));
  morph::BlendOptions options = args.options;
  options.closed = morph::mixOfLoops(points, args.keys, args.samples);  // loops mix as loops
  std::vector<morph::Key> keys =
      morph::matchKeyList(std::move(points), args.samples, args.keys, "--samples N");
  if (args.twist != 0) keys[1].twist = morph::ScalarField::constant(args.twist);
  const morph::Curve c = morph::Mixer(keys, options).evaluate(args.weights);
  morph::writePolyline(args.out, c.points, args.dcc.upAxis());
}

}  // namespace

void addBlendCommand(CLI::App& root) {
  auto args = std::make_shared<BlendArgs>();
  CLI::App* cmd = root.add_subcommand(
      "blend", "Blend key curve A into key curve B at time t, or mix key curves by weights");
  cmd->add_option("KEYS", args->keys,
                  "key curves (.xyz or .obj): A and B for --t (A at t = 0, B at t = 1), or "
                  "two or more for --weights")
      ->required()
      ->expected(2, -1);
  CLI::Option* t = cmd->add_option("--t", args->t, "blend time in [0, 1] of two keys")
                       ->check(CLI::Range(0.0, 1.0));
  CLI::Option* w = cmd->add_option("--weights", args->weightsText,
                                   "one weight per key, summing to 1 (any sign: above 1 or below "
                                   "0 extrapolates): a mix in intrinsic space");
  t->excludes(w);
  w->excludes(t);
  addEnumOption(cmd, "--method", args->options.method, morph::kMethodNames,
                "q: slerp of the frame progressions (linear angular velocity); a: lerp of "
                "turning and binormal angles (curvature, torsion)");
  cmd->add_option("--samples", args->samples,
                  "resample the keys to N points by arc length (default: use the points as "
                  "given; the keys must then have the same count)")
      ->check(CLI::Range(2, morph::kMaxCurvePoints));
  cmd->add_option(
         "--twist", args->twist,
         "constant twist (radians) about the tangent added to the second key's frames (B, or K1)")
      ->capture_default_str();
  addEnumOption(cmd, "--twist-mode", args->options.twistMode, morph::kTwistModeNames,
                "separate: twist interpolated apart, geometry unchanged; global: the twisted "
                "progression is interpolated (paper 5.1)");
  addEnumOption(cmd, "--frame", args->options.frame, morph::kFrameTypeNames,
                "adapted frame of both keys: rpaf or frenet");
  addEnumOption(
      cmd, "--roll", args->options.roll, morph::kRollNames,
      "frenet: both keys start with the Frenet frame at their first bend; minimal: "
      "roll the second key (with --weights: every key) to minimise the deformation measure "
      "against the first");
  cmd->add_option("-o,--output", args->out, "output curve (.xyz or .obj), written atomically")
      ->required();
  addDccOptions(cmd, args->dcc);
  cmd->footer(
      "Example:\n  skelmorph blend segment.xyz spiral.obj --t 0.5 --samples 40 -o mid.obj\n"
      "  skelmorph blend rest.xyz curl.xyz wave.xyz --weights 0.5,0.3,0.2 --samples 60 -o mix.obj\n"
      "  skelmorph blend key.xyz key.xyz --t 0.5 --twist 3.141592653589793 --twist-mode global "
      "-o straight.xyz\n");
  cmd->callback([args, w]() {
    if (!std::isfinite(args->twist))
      throw io::InputError("--twist must be a finite angle in radians");
    if (w->count() > 0) args->weights = parseWeights(args->weightsText);
    if (w->count() == 0) {
      if (!args->t) throw io::InputError("give --t T (two keys) or --weights w0,w1,... (a mix)");
      if (args->keys.size() != 2)
        throw io::InputError("--t blends two keys; " + std::to_string(args->keys.size()) +
                             " were given (mix more with --weights)");
      blendTwo(*args);
    } else {
      mixKeys(*args);
    }
  });
}

}  // namespace skelmorph::app
