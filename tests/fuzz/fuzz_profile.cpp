// Fuzz target: the bytes as a profile file (skin::Profile::fromFile, through a scratch file),
// then, for a profile it accepts, the cap triangulation and a short tube with flat and round
// caps. Anything but an io::InputError (skin's and morph's errors derive from it) is a bug,
// and so are an accepted profile of fewer than 3 or more than kMaxProfilePoints points or
// with a non-finite point, a triangulation that is not size() - 2 triangles of valid
// indices, and a tube with a non-finite position or a triangle index out of range.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_scratch.h"
#include "skelmorph/io/error.h"
#include "skelmorph/skin/profile.h"
#include "skelmorph/skin/tube.h"

using namespace skelmorph;

namespace {

void checkTube(const skin::Mesh& m) {
  for (const skin::Vec3& p : m.positions)
    if (!p.allFinite()) fuzz::fail("a tube vertex is not finite");
  for (const auto& t : m.triangles)
    for (int v : t)
      if (v < 0 || static_cast<std::size_t>(v) >= m.positions.size())
        fuzz::fail("a tube triangle index is out of range");
}

void exercise(const skin::Profile& profile) {
  const std::vector<skin::Vec2>& p = profile.points();
  if (p.size() < 3 || p.size() > static_cast<std::size_t>(skin::kMaxProfilePoints))
    fuzz::fail("an accepted profile has fewer than 3 or more than kMaxProfilePoints points");
  for (const skin::Vec2& q : p)
    if (!q.allFinite()) fuzz::fail("an accepted profile has a non-finite point");
  try {
    const std::vector<std::array<int, 3>> tris = skin::triangulatePolygon(p);
    if (tris.size() != p.size() - 2) fuzz::fail("the cap is not size() - 2 triangles");
    for (const auto& t : tris)
      for (int v : t)
        if (v < 0 || static_cast<std::size_t>(v) >= p.size())
          fuzz::fail("a cap triangle index is out of range");
  } catch (const io::InputError&) {  // "could not be triangulated": said so
  }
  const morph::Curve curve{{morph::Vec3(0, 0, 0), morph::Vec3(1, 0, 0), morph::Vec3(2, 0.5, 0.2)},
                           {}};
  skin::TubeOptions o;
  o.profile = profile;
  o.radius = morph::ScalarField::constant(0.1);
  for (skin::Caps caps : {skin::Caps::Flat, skin::Caps::Round}) {
    o.caps = caps;
    o.capRings = 2;
    try {
      checkTube(skin::buildTube(curve, o));
    } catch (const io::InputError&) {
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const fuzz::Scratch scratch;
  const std::string path = scratch.write("profile.txt", data, size);
  skin::Profile profile = skin::Profile::circle(3);
  try {
    profile = skin::Profile::fromFile(path);
  } catch (const io::InputError&) {  // bad input, said so: fine
    return 0;
  }
  exercise(profile);
  return 0;
}
