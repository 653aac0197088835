// The tube of one curve after another (the frames of an animation, a live object in a DCC)
// into buffers kept between builds: only the vertices are written again when the faces are
// those of the build before, and the caller is told which parts changed.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "skelmorph/morph/curve.h"
#include "skelmorph/skin/mesh.h"
#include "skelmorph/skin/profile.h"
#include "skelmorph/skin/tube.h"

namespace skelmorph::skin {

/// Builds tubes into one Mesh it keeps: each build's mesh is buildTube(curve, options()), bit
/// for bit (with TubeParts::Positions its positions and faces). The faces (triangles and seam
/// flags) are written only when they may differ from the last build's: on the first build, after a
/// failed one, or when the point count or an option that shapes them (the profile's points, caps,
/// capRings of round caps, closed) changed. With the same sizes nothing is allocated: the mesh's
/// buffers stay where they are.
class TubeBuilder {
 public:
  /// `parts`: what each build writes (TubeParts::Positions: the positions and faces alone,
  /// the mesh's normals, uv and seams empty).
  explicit TubeBuilder(TubeOptions options = {}, TubeParts parts = TubeParts::All)
      : options_(std::move(options)), parts_(parts) {}

  /// The options of the next build; they may be changed between builds.
  TubeOptions& options() { return options_; }
  const TubeOptions& options() const { return options_; }
  /// What each build writes.
  TubeParts parts() const { return parts_; }

  /// Builds the tube of `curve` (buildTube's checks and exceptions; after one the mesh is
  /// unusable and the next build writes everything). Returns topologyChanged().
  bool build(const morph::Curve& curve);

  /// The last build's tube (empty before the first build).
  const Mesh& mesh() const { return mesh_; }
  /// The last build wrote the faces (triangles, seamCorners); false: they are the build
  /// before's, only the vertices were written.
  bool topologyChanged() const { return topologyChanged_; }
  /// The last build's texture coordinates (uv, seamU, seamV) differ from the build before's
  /// in a bit, or the faces changed. World-unit v is arc length along the skeleton: a curve
  /// that stretches moves it.
  bool uvChanged() const { return uvChanged_; }

 private:
  /// What fixes the faces (tube.cpp: the strips depend on the point count, the profile size
  /// and closed; the caps on caps, capRings and the profile's points).
  struct Faces {
    std::size_t points = 0;
    std::vector<Vec2> profile;
    Caps caps = Caps::None;
    int capRings = 0;  ///< 0 unless caps are round
    bool closed = false;
    bool operator==(const Faces& o) const {
      return points == o.points && profile == o.profile && caps == o.caps &&
             capRings == o.capRings && closed == o.closed;
    }
  };
  Faces facesOf(const morph::Curve& curve) const;

  TubeOptions options_;
  TubeParts parts_ = TubeParts::All;
  Mesh mesh_;
  std::optional<Faces> faces_;  ///< those of mesh_ (none: mesh_ unusable)
  std::vector<Eigen::Vector2f> lastUv_;
  std::vector<float> lastSeamU_, lastSeamV_;
  bool topologyChanged_ = false, uvChanged_ = false;
};

}  // namespace skelmorph::skin
