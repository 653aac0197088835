// Generalized cylinders: a cross-section swept along a skeleton curve and its moving frame
// (the paper's figures sweep a square; [Lazarus 1995] section 6).
#pragma once

#include <functional>
#include <string>

#include "skelmorph/io/interrupter.h"
#include "skelmorph/io/names.h"

#include "skelmorph/morph/curve.h"
#include "skelmorph/morph/field.h"
#include "skelmorph/skin/mesh.h"
#include "skelmorph/skin/profile.h"

namespace skelmorph::skin {

enum class Caps {
  None,   ///< open ends
  Flat,   ///< the end rings closed by a planar cap (a centre fan, or ear clipping)
  Round,  ///< a half sphere of `capRings` rings (scaled profile) and a pole
};

enum class UvUnits {
  World,       ///< u: profile arc length times the radius, v: skeleton arc length
  Normalized,  ///< u in [0, 1] around the profile, v in [0, 1] along the skeleton
};

inline constexpr io::NameTable<Caps, 3> kCapsNames{
    {{Caps::None, "none"}, {Caps::Flat, "flat"}, {Caps::Round, "round"}}};
inline constexpr io::NameTable<UvUnits, 2> kUvUnitsNames{
    {{UvUnits::World, "world"}, {UvUnits::Normalized, "normalized"}}};

/// The most rings a round cap may have (`--cap-rings`, a scene's and the module's
/// `cap_rings`; buildTube refuses more, and fewer than 1: requireCapRings).
inline constexpr int kMaxCapRings = 10'000;

/// Throws InvalidOptions "WHAT must be in [1, 10000], got N" unless 1 <= rings <= kMaxCapRings.
void requireCapRings(int rings, const std::string& what);

/// A place where the tube folds over itself: rings cross inside a bend.
struct TightBend {
  int vertex = 0;              ///< skeleton vertex index
  double arcLength = 0;        ///< arc length of that vertex from the start (world units)
  double radiusCurvature = 0;  ///< r kappa there, > 1 (see TubeOptions::limitRadius)
  double radius = 0;           ///< the radius asked for (world units, times the profile extent)
  double limitedTo = 0;        ///< the radius used when limitRadius is set, else = radius
};

struct TubeOptions {
  Profile profile = Profile::circle(kDefaultSides);  ///< cross-section (default: 16-sided circle)
  /// Radius (world units) over normalised arc length; default 1 everywhere. Values > 0.
  morph::ScalarField radius = morph::ScalarField::constant(1.0);
  Caps caps = Caps::Flat;            ///< default flat
  int capRings = 8;                  ///< rings of a round cap, pole excluded (requireCapRings)
  UvUnits uvUnits = UvUnits::World;  ///< default world units
  /// Where r kappa > 1, shrink the radius at that vertex to just below 1 / kappa.
  bool limitRadius = false;
  /// Called once per tight bend (after the mesh is built), on the calling thread.
  std::function<void(const TightBend&)> onTightBend;
  /// Refuse (before allocating) a tube with more triangles: a tube takes about 41 bytes a
  /// triangle while it is built and written, so the default is about 8 GiB (writeTube, which
  /// holds none of them, keeps the same limit).
  double maxTriangles = 2e8;
  /// A closed loop (the skeleton's last point its first, morph::isClosed): n rings for n
  /// edges, the last strip back to ring 0, no caps (watertight, Euler characteristic 0).
  /// Ring 0 is mitred between the last and the first edge like any joint; the corners of
  /// the last strip on ring 0 take v = the loop's length (Mesh::seamV), so v runs on
  /// across the seam. The frames should close (morph::closedFrames, and closed blends, give such
  /// frames).
  bool closed = false;
  /// Polled while the rings and strips are built (io::Interrupted: `out` is then unusable).
  io::Interrupter* interrupter = nullptr;
};

/// The vertex and triangle counts of the tube over a curve of `points` points (they depend
/// on nothing else but the options' profile size, caps and capRings).
struct TubeSize {
  std::size_t vertices = 0, triangles = 0;
};
TubeSize tubeSize(std::size_t points, const TubeOptions& options);

/// Sweeps the profile along `curve` (at least 2 points; frames as from morph, twist
/// included; empty frames are computed as RPAF). Rings sit at the vertices, oriented by the
/// frame halfway between the two neighbouring edge frames and stretched by 1 / cos(alpha/2)
/// across the bend, so that a joint is mitred and each edge's own cross-section keeps the
/// radius (the stretch is capped at alpha = 170 degrees). Discrete curvature at vertex i:
/// kappa_i = 2 tan(alpha_i / 2) / min(|e_{i-1}|, |e_i|); at r kappa > 1 a ring reaches past the
/// middle of an adjacent edge and crosses its neighbour inside the bend.
/// The vertex count and connectivity depend only on the point count, the profile size, the
/// caps and capRings: every frame of an animated skeleton gives the same topology.
/// Rings are built in parallel (TBB) for long curves.
Mesh buildTube(const morph::Curve& curve, const TubeOptions& options = {});

/// What a build into a kept mesh writes: the whole tube, or its positions and faces alone
/// (normals, uv, seamU and seamV left empty: a live preview that its DCC shades with its own
/// normals and gives no UV map). The positions and faces are the whole build's, bit for bit.
enum class TubeParts { All, Positions };

/// The same into `out`, reusing its buffers: frame after frame of an animation the sizes do
/// not change, so nothing is allocated. `parts`: what is written (above).
void buildTube(const morph::Curve& curve, const TubeOptions& options, Mesh& out,
               TubeParts parts = TubeParts::All);

/// buildTube(curve, options, out, parts) less the strips' triangles and seam flags: `out`
/// holds the tube of a curve of as many points from options that give the same faces (the
/// same profile points, caps, capRings and closed: TubeBuilder tells), built with the same
/// `parts`, whose triangles and seam flags are kept; the vertices (positions, and with
/// TubeParts::All normals, uv, seamU, seamV) are written. The same mesh as buildTube, bit for
/// bit. InvalidOptions when `out`'s sizes are not the tube's.
void buildTubeVertices(const morph::Curve& curve, const TubeOptions& options, Mesh& out,
                       TubeParts parts = TubeParts::All);

}  // namespace skelmorph::skin