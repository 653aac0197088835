// Arguments shared by the commands: curve files and frame ranges.
#include <charconv>
#include <cstdio>

#include "app.h"
#include "io/error.h"
#include "morph/curve_io.h"
#include "scene/scene.h"

namespace app {
namespace {

bool parseInt(const std::string& s, int& v) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
}

}  // namespace

std::vector<morph::Vec3> readCurveArg(const std::string& path) {
  std::vector<morph::Vec3> points = morph::readPolyline(path);
  morph::validatePolyline(points, path.c_str());
  return points;
}

scene::Scene loadSceneArg(const std::string& path) {
  if (path.empty()) return scene::parse(scene::demoScene(), "<embedded demo>", ".");
  return scene::load(path);
}

std::string gib(double bytes) {
  char buf[32];
  if (bytes >= double(1 << 30))
    std::snprintf(buf, sizeof buf, "%.1f GiB", bytes / double(1 << 30));
  else
    std::snprintf(buf, sizeof buf, "%.1f MiB", bytes / double(1 << 20));
  return buf;
}


std::vector<int> parseFrameRange(const std::string& text) {
  const std::string usage =
      "--frames '" + text + "': expected FIRST-LAST or FIRST-LAST:STEP or FRAME";
  std::string range = text, stepText = "1";
  if (const std::size_t colon = text.find(':'); colon != std::string::npos) {
    range = text.substr(0, colon);
    stepText = text.substr(colon + 1);
  }
  int first = 0, last = 0, step = 1;
  const std::size_t dash = range.find('-', 1);  // a leading '-' is a sign
  if (dash == std::string::npos) {
    if (!parseInt(range, first)) throw io::InputError(usage);
    last = first;
  } else if (!parseInt(range.substr(0, dash), first) || !parseInt(range.substr(dash + 1), last)) {
    throw io::InputError(usage);
  }
  if (!parseInt(stepText, step) || step < 1) throw io::InputError(usage + " (STEP must be >= 1)");
  if (last < first) throw io::InputError("--frames '" + text + "': LAST is before FIRST");
  std::vector<int> frames;
  for (long f = first; f <= last; f += step)
    frames.push_back(static_cast<int>(f));
  return frames;
}

}  // namespace app
