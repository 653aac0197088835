#include "skelmorph/skin/tube_builder.h"

#include <cstring>

namespace skelmorph::skin {
namespace {

// `to` = `from`, reporting whether a bit differed (no allocation when the sizes agree).
template <class T>
bool copyIfChanged(const std::vector<T>& from, std::vector<T>& to) {
  if (from.size() == to.size() &&
      (from.empty() || std::memcmp(from.data(), to.data(), from.size() * sizeof(T)) == 0))
    return false;
  to = from;
  return true;
}

}  // namespace

TubeBuilder::Faces TubeBuilder::facesOf(const morph::Curve& curve) const {
  Faces f;
  f.points = curve.points.size();
  f.profile = options_.profile.points();
  f.caps = options_.caps;
  f.capRings = options_.caps == Caps::Round ? options_.capRings : 0;
  f.closed = options_.closed;
  return f;
}

bool TubeBuilder::build(const morph::Curve& curve) {
  Faces faces = facesOf(curve);
  const bool same = faces_ && *faces_ == faces;
  faces_.reset();  // until this build is done: a throw leaves the mesh unusable
  if (same)
    buildTubeVertices(curve, options_, mesh_, parts_);
  else
    buildTube(curve, options_, mesh_, parts_);
  faces_ = std::move(faces);
  topologyChanged_ = !same;
  const bool uv = copyIfChanged(mesh_.uv, lastUv_);
  const bool seamU = copyIfChanged(mesh_.seamU, lastSeamU_);
  const bool seamV = copyIfChanged(mesh_.seamV, lastSeamV_);
  uvChanged_ = topologyChanged_ || uv || seamU || seamV;
  return topologyChanged_;
}

}  // namespace skelmorph::skin
