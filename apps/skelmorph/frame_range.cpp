// Arguments shared by the commands: curve files and frame ranges.
#include <charconv>

#include "app.h"
#include "skelmorph/io/error.h"
#include "skelmorph/morph/curve_io.h"

namespace skelmorph::app {
namespace {

bool parseInt(const std::string& s, int& v) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
}

}  // namespace

std::vector<morph::Vec3> readCurveArg(const std::string& path,
                                      const std::optional<std::string>& object) {
  std::vector<morph::Vec3> points = morph::readPolyline(path, object);
  morph::validatePolyline(points, path.c_str());
  return points;
}

std::optional<std::string> DccOptions::object(std::size_t k, std::size_t n) const {
  if (objects.empty()) return std::nullopt;
  if (objects.size() == 1) return objects[0];
  if (objects.size() != n)
    throw io::InputError("--object is given " + std::to_string(objects.size()) + " times for " +
                         std::to_string(n) + " curve inputs; give it once, or once per input");
  return objects[k];
}

morph::UpAxis DccOptions::upAxis() const {
  return up == "y" ? morph::UpAxis::Y : morph::UpAxis::Z;
}

void addDccOptions(CLI::App* cmd, DccOptions& o) {
  // One value an occurrence: `--object A curve.obj` leaves the curve to the positional.
  cmd->add_option("--object", o.objects,
                  "object of an OBJ curve input to read ('o NAME'; '' the unnamed object, the "
                  "lines before the first 'o'): once for all inputs or once per input; default "
                  "the file's only object with a curve")
      ->allow_extra_args(false);
  cmd->add_option("--up", o.up,
                  "up axis of the written files: z (as computed) or y (Houdini, Maya)")
      ->check(CLI::IsMember({"z", "y"}))
      ->capture_default_str();
}

FrameSpec parseFrameSpec(const std::string& text) {
  const std::string usage =
      "--frames '" + text + "': expected FIRST-LAST or FIRST-LAST:STEP or FRAME";
  std::string range = text, stepText = "1";
  if (const std::size_t colon = text.find(':'); colon != std::string::npos) {
    range = text.substr(0, colon);
    stepText = text.substr(colon + 1);
  }
  FrameSpec spec;
  const std::size_t dash = range.find('-', 1);  // a leading '-' is a sign
  if (dash == std::string::npos) {
    if (!parseInt(range, spec.first)) throw io::InputError(usage);
    spec.last = spec.first;
  } else if (!parseInt(range.substr(0, dash), spec.first) ||
             !parseInt(range.substr(dash + 1), spec.last)) {
    throw io::InputError(usage);
  }
  if (!parseInt(stepText, spec.step) || spec.step < 1)
    throw io::InputError(usage + " (STEP must be >= 1)");
  if (spec.last < spec.first) throw io::InputError("--frames '" + text + "': LAST is before FIRST");
  return spec;
}

}  // namespace skelmorph::app