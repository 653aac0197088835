// Closed skeleton loops. [Lazarus 1995] states the blend for open curves. A closed key has n
// edges and n joints, the seam joint (from edge n-1 back to edge 0) included, and frames that
// close around the loop; an in-between interpolates all n joints alike, and closeChain()
// makes the interpolated chain close with the least change of its intrinsic quantities
// (docs/closed-loops.md).
#pragma once

#include <vector>

#include "skelmorph/morph/curve.h"
#include "skelmorph/morph/frames.h"

namespace skelmorph::morph {

struct Intrinsic;

/// Weights of the closure's least squares (docs/closed-loops.md).
struct ClosureOptions {
  /// Relative cost of a length change against a bend: a uniform relative length change
  /// epsilon costs epsilon^2 / lengthWeight, a uniform change of the total turning by
  /// theta radians costs theta^2 (default 0.002: lengths are stiff, loops close by bending).
  double lengthWeight = 0.002;
  /// Blends follow one solution from t = 0 (and from t = 1) through this many samples of t, so
  /// that the closure is continuous in t (default 32; 0 closes each t from scratch).
  int continuation = 32;
  int maxIterations = 100;  ///< Gauss-Newton steps at most (default 100; 15 to 50 typical)
};

/// What a loop chain misses by before closing (world units and radians): the position gap
/// |P_n - P_0|, the angle of the rotation the frames' product misses the identity by, the
/// angle between the last tangent and the first, and the twist of that rotation about T_0
/// (lifted: continuous in t, in (-2 pi, 2 pi]). closeChain() reports these with `roll` the
/// twist it took out after closing the shape, and the projection steps it took.
struct Closure {
  double gap = 0;
  double angle = 0;
  double tangent = 0;
  double roll = 0;
  int iterations = 0;
};

/// The corrections closeChain() applies: q_j <- q_j exp(omega_j), l_j <- l_j + delta_j.
/// `roll` is the twist the closure then took out of the frames' product, lifted on the
/// quaternions' double cover (defined up to 4 pi): a closure started from these corrections
/// lifts its own twist nearest to it.
struct LoopCorrection {
  std::vector<Vec3> omega;
  std::vector<double> delta;
  double roll = 0;
};

/// Closes an interpolated loop chain: first point P0 and frame R0 (edge 0), n edge lengths
/// and n joint progressions q (q[i] = R_i^-1 R_{i+1}, q[n-1] the seam joint from edge n-1
/// back to edge 0), n >= 3. The chain closes when the edge vectors sum to zero and the
/// product q_0 ... q_{n-1} is the identity. Of all corrections q_j <- q_j exp(omega_j) and
/// l_i <- l_i + delta_i that close it, the one taken minimises
///   sum_j |omega_j|^2 L / h_j + sum_i delta_i^2 / (lengthWeight l_i L)
/// (h_j the joint's length, half of each edge beside it; L the total), the discrete
/// sum of |delta Omega|^2 ds and of the relative speed change squared, in the spirit of the
/// intrinsic closure of Sederberg, Gao, Wang and Mu (SIGGRAPH 1993). Solved by Gauss-Newton
/// on the 6 closure conditions (the minimum-norm step from the uncorrected chain each time,
/// whose fixed point is the constrained minimum), so it does not depend on which joint is the
/// seam. `length` and `q` are replaced by the closed chain's; `out` gets its n + 1 points
/// (the last one the first) and n frames, R_n = R_0 within rounding.
/// `start` (corrections of a neighbouring chain) makes the search start there, so that it stays
/// on that solution's branch; `solved` receives the corrections found.
/// Throws InvalidCurve when the chain cannot be closed (an edge length would reach zero or
/// the iteration does not converge: keys too far apart for one loop).
Closure closeChain(const Vec3& P0, const Quat& R0, std::vector<double>& length,
                   std::vector<Quat>& q, Curve& out, const ClosureOptions& options = {},
                   const LoopCorrection* start = nullptr, LoopCorrection* solved = nullptr);

/// The vertex a closed blend or mix of loops (K >= 1 keys of n edges each) closes its
/// in-betweens from (Blender::seam(), Mixer): the same vertex of the loops wherever their first
/// point is, so that the in-betweens do not depend on it (docs/closed-loops.md). It is the
/// vertex of the joint where the keys' turning angles alpha change fastest (the largest
/// |sum_k alpha_k,j+1 - alpha_k,j-1|: on a flank, not at a peak or a dip of the bending, so
/// that the seam lies within its neighbours' range); joints that tie (to 1e-9) are told apart
/// by each key's own change, turning angle and next edge's length, then by the joints after
/// them (the least rotation of the joints' signatures, O(n)); keys that look alike from several
/// vertices (a symmetry of all of them) give the first. Throws InvalidArgument for no keys or
/// keys whose joint counts differ.
std::size_t loopSeam(const std::vector<Intrinsic>& keys);

/// A closed curve (n + 1 points, the last the first, and n frames) started again at vertex
/// `seam` of the loop it was closed from: what Blender, Mixer and Timeline close from
/// loopSeam()'s vertex turned back to the keys' own first point.
void backFromSeam(Curve& loop, std::size_t seam);

/// The length-weighted centroid of a closed polyline (sum of l_i (P_i + P_{i+1}) / 2 over L):
/// the same wherever the loop's first point is.
Vec3 loopCentroid(const std::vector<Vec3>& points);

/// Places a closed loop (points and frames, moved rigidly) where it does not depend on which
/// point is first: its centroid at `centroid`, turned by the rotation that best fits it onto
/// (1 - t) shape0 + t shape1 (the keys' points less their centroids, one a vertex; weighted
/// Kabsch with the loop's vertex lengths h_i). At t = 0 and 1 a loop equal to its key stays
/// where it is.
void placeLoop(Curve& loop, const std::vector<Vec3>& shape0, const std::vector<Vec3>& shape1,
               const Vec3& centroid, double t);

/// placeLoop() for a mix of K loops: fitted onto sum_k weights[k] shapes[k] (each the key's
/// points less its centroid), its centroid at `centroid`. One-hot weights on a loop equal to
/// that key leave it where it is.
void placeLoop(Curve& loop, const std::vector<std::vector<Vec3>>& shapes,
               const std::vector<double>& weights, const Vec3& centroid);

/// The residual of a loop chain as closeChain() takes it, without closing it: the gap and the
/// angle of q_0 ... q_{n-1} (iterations 0).
Closure loopResidual(const Vec3& P0, const Quat& R0, const std::vector<double>& length,
                     const std::vector<Quat>& q);

/// The roll rho across the seam of frames R_0..R_{n-1} on a closed polyline: R_0 = M R_{n-1}
/// rotX(rho) with M the minimal rotation from T_{n-1} to T_0, in (-pi, pi]. For an RPAF this
/// is the loop's holonomy.
double seamRoll(const std::vector<Quat>& frames);

/// Frames that close around a closed polyline (isClosed): the frames of `type` (frames.h)
/// rolled by rho s_i / L (s_i the arc length of edge i's middle from edge 0's, rho the
/// seamRoll), so that every joint, the seam's included, carries the share rho h_j / L of the
/// roll: for an RPAF the closed rotation-minimising frame with a uniform twist rate of Wang,
/// Juttler, Zheng and Liu (ACM TOG 27(1), 2008, section 6). `turns` adds that many whole
/// turns to the roll (2 pi turns), spread alike.
std::vector<Quat> closedFrames(const std::vector<Vec3>& points, FrameType type, int turns = 0);

/// The adapted frames of a polyline swept or bound on its own (no blend gave it frames):
/// closedFrames(points, type) when `closed` (a loop; InvalidCurve unless isClosed(points)),
/// else computeFrames(points, type). What a tube of the command line and of the module is
/// swept along.
std::vector<Quat> polylineFrames(const std::vector<Vec3>& points, FrameType type, bool closed);

}  // namespace skelmorph::morph