// Fuzz target: the curve readers (.xyz and .obj) on the same bytes, then the intrinsic
// encoding, reconstruction and blending of whatever they accept. Anything but a morph::Error is a
// bug, and so is a reconstruction that is not finite.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "skelmorph/io/error.h"
#include "skelmorph/morph/blend.h"
#include "skelmorph/morph/curve_io.h"
#include "skelmorph/morph/error.h"
#include "skelmorph/morph/intrinsic.h"

using namespace skelmorph;

namespace {

void requireFinite(const morph::Curve& c) {
  for (const morph::Vec3& p : c.points)
    if (!p.allFinite()) std::abort();
}

// A curve the readers accepted: encode it, rebuild it, and blend it into its mirror image
// with both methods (the mirror has the same point count and edge lengths).
void exercise(const std::vector<morph::Vec3>& points) {
  morph::Intrinsic code;
  try {
    code = morph::encode(points);
  } catch (const io::InputError&) {
    return;  // coincident points and the like: refused with a message
  }
  requireFinite(morph::reconstruct(code));
  std::vector<morph::Vec3> mirror(points);
  for (morph::Vec3& p : mirror)
    p.x() = -p.x();
  for (morph::Method m : {morph::Method::Q, morph::Method::A}) {
    morph::BlendOptions o;
    o.method = m;
    requireFinite(morph::blend({points, {}}, {mirror, {}}, 0.5, o));
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  for (int obj = 0; obj < 2; ++obj) {
    std::istringstream in(text);
    try {
      const std::vector<morph::Vec3> points =
          obj ? morph::readObj(in, "fuzz.obj") : morph::readXyz(in, "fuzz.xyz");
      exercise(points);
    } catch (const io::InputError&) {
    }
  }
  return 0;
}
