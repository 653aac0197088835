#include <charconv>
#include <csignal>
#include <cstdlib>

#include "app.h"
#include "morph/curve_io.h"
#include "morph/error.h"

namespace app {
namespace {
volatile std::sig_atomic_t gInterrupted = 0;
extern "C" void onInterrupt(int) {
  if (gInterrupted) std::_Exit(130);
  gInterrupted = 1;
}
bool parseInt(const std::string& s, int& v) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
}
}  // namespace

void installInterruptHandler() {
  std::signal(SIGINT, onInterrupt);
}
bool interrupted() {
  return gInterrupted != 0;
}

std::vector<morph::Vec3> readCurveArg(const std::string& path) {
  try {
    std::vector<morph::Vec3> points = morph::readPolyline(path);
    morph::validatePolyline(points, path.c_str());
    return points;
  } catch (const morph::Error& e) {
    throw BadInput(e.what());
  }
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
    if (!parseInt(range, first)) throw BadInput(usage);
    last = first;
  } else if (!parseInt(range.substr(0, dash), first) || !parseInt(range.substr(dash + 1), last)) {
    throw BadInput(usage);
  }
  if (!parseInt(stepText, step) || step < 1) throw BadInput(usage + " (STEP must be >= 1)");
  if (last < first) throw BadInput("--frames '" + text + "': LAST is before FIRST");
  std::vector<int> frames;
  for (long f = first; f <= last; f += step)
    frames.push_back(static_cast<int>(f));
  return frames;
}

}  // namespace app
