// Axial deformation ([LCJ94]: F. Lazarus, S. Coquillart, P. Jancene, "Axial deformations: an
// intuitive deformation technique", CAD 26(8), 1994), on the moving frames of [Lazarus 1995]:
// a mesh is bound once to a rest curve and follows any curve of the same point count, each
// vertex keeping its place along the curve (scaled with its edge's length change) and its
// offset in the curve's local frame. docs/deform.md states the method and its rules.
//
// The sweep: on edge i (P_i to P_{i+1}, unit tangent T_i, frame R_i) at fraction u in [0, 1]
// the place is C(u) = P_i + u e_i; its cutting plane has the normal n(u) = (1 - u) b_i +
// u b_{i+1}, with b_j the joint bisectors normalize(T_{j-1} + T_j) (an open curve's ends take
// T_0 and T_{n-1}; a closed loop's joint 0 joins edge n-1 to edge 0); its frame is
// F(u) = M(T_i -> n(u)) R_i X(u), M the minimal rotation and X(u) a roll about the local x
// axis interpolated from the roll that makes F(0) the joint frame J_i to the one that makes
// F(1) J_{i+1} (J_j halfway between the frames of its two edges turned onto b_j). Planes and
// frames are continuous across joints, so the map tears and folds nowhere the mesh has room.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "skelmorph/io/interrupter.h"
#include "skelmorph/morph/curve.h"

namespace skelmorph::skin {

namespace axial {
class EdgeTree;  // libskin/src/axial_search.h
}

/// How a mesh is bound. Weights multiply: zone's, then the caller's per-vertex ones.
struct AxialOptions {
  /// Vertices within this distance of their place on the rest curve follow it fully (world
  /// units, > 0; default infinite: every vertex).
  double zone = std::numeric_limits<double>::infinity();
  /// Beyond `zone` the weight falls from 1 to 0 over this distance by the C1 smoothstep
  /// 1 - (3 t^2 - 2 t^3), t = (distance - zone) / falloff (world units, >= 0; 0: a hard edge).
  /// Vertices past zone + falloff do not move at all.
  double falloff = 0;
  /// true: `falloff` is a fraction of `zone` (a rigger's "20%" is 0.2), not world units; the
  /// zone must then be finite. resolveFalloff() turns it into world units.
  bool falloffOfZone = false;
  /// Two places on the rest curve whose distances to a vertex agree to this relative
  /// tolerance, and that lie apart along the curve (more than (pi / 2) times the distance),
  /// make the vertex ambiguous (default 1e-6; >= 0).
  double ambiguity = 1e-6;
};

/// Reads a falloff as scenes, the command line and the Python module take it: a distance in
/// world units ("0.25", a decimal number as std::from_chars reads it, whatever the locale) or a
/// percentage of the zone ("20%", fraction 0.2; spaces around the number allowed). Sets
/// options.falloff and options.falloffOfZone. Throws InvalidOptions naming `what` for anything
/// else, a negative or non-finite number.
void parseFalloff(const std::string& text, AxialOptions& options,
                  const std::string& what = "falloff");

/// `options` with a falloff given as a fraction of the zone turned into world units (falloff *
/// zone, falloffOfZone false); others as they are. Throws InvalidOptions for a fraction of an
/// infinite zone (no zone given). AxialBinding calls it; so do callers that record the falloff.
AxialOptions resolveFalloff(const AxialOptions& options);

/// A vertex and its place on the rest curve (arc length from point 0, world units).
struct AxialPlace {
  std::size_t vertex = 0;
  double arc = 0;       ///< where it is bound
  double distance = 0;  ///< |x - C|, world units
  /// Ambiguous vertices: the arc of the other place as near; folds: the fold ratio (see
  /// AxialSummary::folded).
  double other = 0;
};

/// What binding found (for `check`): counts and the first few vertices (lowest indices) of
/// each kind. Weight-0 vertices count as `still` only; every other count is of moving vertices.
struct AxialSummary {
  static constexpr std::size_t kListed = 8;  ///< vertices listed of each kind, at most
  std::size_t vertices = 0;
  std::size_t beforeStart = 0, afterEnd = 0;  ///< open curves: bound rigidly to an end frame
  /// Vertices no cutting plane passes through (none in practice; a closed loop's far
  /// outside): bound at the nearest point of the curve, exact at rest and under rigid motions.
  std::size_t offPlane = 0;
  std::size_t still = 0;    ///< weight 0: never moved
  std::size_t partial = 0;  ///< 0 < weight < 1: blended between rest and deformed
  /// Vertices equidistant (AxialOptions::ambiguity) from places apart along the curve: bound
  /// to the one with the smaller arc length.
  std::size_t ambiguous = 0;
  std::vector<AxialPlace> ambiguousFirst;
  /// Vertices whose fold ratio on the rest is >= 1: kappa times the offset towards the centre
  /// of the bend (the discrete, signed form of curvature times distance; docs/deform.md).
  /// There the sweep's planes cross: the vertex lies where the rest itself folds.
  std::size_t folded = 0;
  std::vector<AxialPlace> foldedFirst;
  double maxDistance = 0;  ///< the largest |x - C| of a vertex that moves (world units)
};

/// One curve made ready to deform by (per-edge data): reused from frame to frame, so that
/// deforming allocates nothing. Filled by AxialBinding::pose().
struct AxialPose {
  /// One edge's sweep, precomputed (the layout deform reads; world units).
  struct Edge {
    morph::Vec3 P, e;    // start point, edge vector
    morph::Vec3 b0, db;  // unit bisector at the start, b_{i+1} - b_i
    // F(u) as a quaternion (w, x, y, z), not normalised: A(u) + |n(u)| G(u), where
    // A(u) = (T.n(u), T x n(u)) G(u) = A0 + u A1 + u^2 A2 and G(u) = g0 + u dg = (R_i X)(u),
    // the frame rolled, and |n(u)|^2 = k0 + u k1 + u^2 k2.
    double A0[4] = {}, A1[4] = {}, A2[4] = {};
    double g0[4] = {}, dg[4] = {};
    double k0 = 1, k1 = 0, k2 = 0;
    double en0 = 0, den = 0;    // e . n(0) and its change: the fold test's denominator
    double s0 = 0, length = 0;  // arc length at P, |e|
  };
  std::vector<Edge> edges;
  std::vector<morph::Quat> frames;     // the curve's own frames when it came without any
  std::vector<morph::Vec3> bisectors;  // b_j, one a joint (kept: pose() allocates nothing)
  std::vector<double> rolls;           // rho_j, one a joint
};

/// Per-deform options.
struct AxialDeformOptions {
  /// Optional scale along the target, one value a point (>= 0, finite), linear along each edge
  /// (by arc length): multiplies every offset, cross-sections scaled. nullptr: 1.
  const std::vector<double>* scale = nullptr;
  /// When given, receives the (ascending) indices of the vertices that fold on the target: fold
  /// ratio >= 1 (see AxialSummary::folded). Allocates; nullptr: not looked for.
  std::vector<std::uint32_t>* folds = nullptr;
  /// Polled every block of vertices; a stop throws io::Interrupted.
  const io::Interrupter* interrupter = nullptr;
};

/// A mesh's vertices bound to a rest curve. Binding is O(V log n) (a bounding-volume tree
/// of the edges); deforming is O(V + n), parallel (TBB), writes into the caller's buffers, and
/// gives the same bits whatever the thread count. Movable, not copyable.
class AxialBinding {
 public:
  /// Binds `vertices` (world units) to `rest` (points validated as morph::validatePolyline;
  /// frames adapted to the edges, or empty: framed by its own shape as libmorph frames a key,
  /// an RPAF from the Frenet frame at the first bend, closed loops by closedFrames, so that
  /// rigid motions of a target framed alike move the mesh rigidly). A closed rest
  /// (morph::isClosed) binds as a loop. `normals` (one a vertex, or nullptr) are turned by
  /// deform(); `weights` (one a vertex in [0, 1], or nullptr) multiply the zone's.
  /// Throws InvalidOptions naming the argument and the vertex for a bad size, a value out of
  /// range or not finite; morph::InvalidCurve for a bad rest; io::Interrupted on a stop.
  AxialBinding(const std::vector<morph::Vec3>& vertices, const morph::Curve& rest,
               const AxialOptions& options = {}, const std::vector<morph::Vec3>* normals = nullptr,
               const std::vector<double>* weights = nullptr,
               const io::Interrupter* interrupter = nullptr);

  /// Prepares `target` (the rest's point count; its frames, or empty for its own shape's)
  /// into `pose`, reusing its storage. Throws morph::InvalidCurve (naming "target curve") for
  /// another point count or bad points, InvalidOptions for frames of another count or not
  /// adapted to the edges (first column off the edge's direction by more than 1e-6).
  void pose(const morph::Curve& target, AxialPose& pose) const;

  /// Writes the deformed positions (and, when `normals` is not nullptr and the binding has
  /// normals, the turned normals) of every vertex, vertexCount() of each. Weight-0 vertices
  /// get their input bits. Throws InvalidOptions for a scale of another size or a bad value.
  void deform(const AxialPose& pose, morph::Vec3* positions, morph::Vec3* normals = nullptr,
              const AxialDeformOptions& options = {}) const;
  /// pose() then deform() into vectors (resized): allocates a pose each call; pose() into a
  /// kept AxialPose and the call above allocate nothing.
  void deform(const morph::Curve& target, std::vector<morph::Vec3>& positions,
              std::vector<morph::Vec3>* normals = nullptr,
              const AxialDeformOptions& options = {}) const;

  std::size_t vertexCount() const { return count_; }
  int pointCount() const { return points_; }
  bool closed() const { return closed_; }
  bool hasNormals() const { return localNormals_ != nullptr; }
  const AxialSummary& summary() const { return summary_; }
  /// Where vertex v is bound: edge, fraction u on it, arc length (world units), weight.
  struct Place {
    int edge = 0;
    double u = 0, arc = 0, weight = 1;
    bool end = false;  ///< bound rigidly to an end frame (open curves, beyond an end)
  };
  Place place(std::size_t v) const;

  /// Per-vertex binding (internal layout, public for the deform kernel's header).
  struct Bound {
    double u;
    double d[3];        // offset in the frame F(u), world units
    std::int32_t edge;  // < 0: -1 - edge, bound rigidly to an end frame
    std::int32_t slot;  // < 0: weight 1; else index into partial_
  };
  struct Partial {
    double weight;
    morph::Vec3 x, n;  // the input position and normal (bits kept for weight 0)
  };

 private:
  void bindAll(const std::vector<morph::Vec3>& vertices, const std::vector<morph::Vec3>* normals,
               const std::vector<double>* weights, const io::Interrupter* interrupter);
  void summarise(const std::vector<morph::Vec3>& vertices, const std::vector<morph::Vec3>* normals,
                 const std::vector<double>* weights, const axial::EdgeTree& tree,
                 const double* distance, const std::uint8_t* flags);
  void deformRange(const AxialPose& pose, std::size_t begin, std::size_t end,
                   morph::Vec3* positions, morph::Vec3* normals, const std::vector<double>* scale,
                   std::vector<std::uint32_t>* folds) const;
  void placeOne(const AxialPose& pose, std::size_t v, double u, const morph::Vec3& o,
                const double qd[4], const morph::Vec3& n, morph::Vec3* positions,
                morph::Vec3* normals, std::vector<std::uint32_t>* folds) const;

  int points_ = 0;
  bool closed_ = false;
  AxialOptions options_;
  AxialPose rest_;
  std::size_t count_ = 0;
  std::unique_ptr<Bound[]> bound_;               // one a vertex
  std::unique_ptr<morph::Vec3[]> localNormals_;  // F(u)^T n, when normals were given
  std::vector<Partial> partial_;
  AxialSummary summary_;
};

}  // namespace skelmorph::skin
