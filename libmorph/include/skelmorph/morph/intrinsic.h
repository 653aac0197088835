// The intrinsic form of a key curve ([Lazarus 1995] sections 2 and 6): first point and
// frame, edge lengths (gamma_i = (|e_i|, 0, 0)) and the frame progression
// r_i = R_i^{-1} R_{i+1} as quaternions q_i and as angles alpha_i, theta_i, phi_i.
// Encode each key once, evaluate blends many times.
#pragma once

#include <vector>

#include "skelmorph/morph/curve.h"
#include "skelmorph/morph/field.h"
#include "skelmorph/morph/frames.h"

namespace skelmorph::morph {

/// Intrinsic form of a polyline with n edges: n - 1 joints, or n for a closed loop (the last
/// joint the seam's, from edge n-1 back to edge 0; closure.h).
/// q_i = S(alpha_i, theta_i) * rotX(phi_i) with S the swing of eq. 10 (see swingQuat):
/// for an RPAF phi_i = 0; for a Frenet frame theta_i = 0 and phi_i is the torsion angle.
/// theta is unwrapped along the curve (|theta_{i+1} - theta_i| <= pi) and, where alpha is
/// 0 or pi, carried from the last defined value (the first defined one at the start, 0
/// for a curve with no bend).
struct Intrinsic {
  Vec3 P0 = Vec3::Zero();      ///< first point (world units)
  Quat R0 = Quat::Identity();  ///< frame of edge 0
  std::vector<double> length;  ///< |e_i|, n values (world units)
  std::vector<Quat> q;         ///< progressions r_i, one a joint, w >= 0 not enforced
  std::vector<double> alpha;   ///< turning angles, radians in [0, pi], one a joint
  std::vector<double> theta;   ///< binormal angles of eq. 10, radians, unwrapped
  std::vector<double> phi;     ///< twist of the progression about T, radians
  std::vector<double> twist;   ///< twist field value on each edge (radians), n values
  FrameType frame = FrameType::Rpaf;
  bool closed = false;  ///< a loop: its frames close (closedFrames) and the seam is a joint

  double totalLength() const;
};

/// Encodes a polyline (validated first) with the given frame; `twist`, if not empty, is
/// sampled at the edge midpoints (normalised arc length) into Intrinsic::twist.
/// With `closed` the points must close (isClosed) and the key is encoded as a loop: frames
/// from closedFrames(points, frame, turns), n joints.
Intrinsic encode(const std::vector<Vec3>& points, FrameType frame = FrameType::Rpaf,
                 const ScalarField& twist = {}, bool closed = false, int turns = 0);

/// A closed key's frames with `turns` more whole turns of roll spread along the loop
/// (R_i -> R_i rotX(2 pi turns s_i / L), s_i the arc length of edge i's middle from edge 0's):
/// the same loop, framed with another winding. Identity for open keys or turns = 0.
Intrinsic wound(const Intrinsic& key, int turns);

/// The same key with every frame turned by a constant roll rho (radians) about its tangent:
/// R_i -> R_i rotX(rho), q_i -> rotX(-rho) q_i rotX(rho), theta_i -> theta_i - rho.
Intrinsic rolled(const Intrinsic& key, double rho);

/// The same loop started at vertex c (0 <= c < n): every per-edge and per-joint value turned
/// by c (edge c first, the seam joint the one into edge c), P0 and R0 vertex c's and edge c's.
/// theta is unwrapped again from the new first joint, its value taken within pi of
/// `thetaNear`. Throws InvalidArgument for an open key or c out of range.
Intrinsic fromVertex(const Intrinsic& key, std::size_t c, double thetaNear = 0.0);
/// Paper 5.1, global twist: the key with its twist field baked into the frames,
/// R_i -> R_i rotX(twist_i), so the twisted progression rotX(-twist_i) q_i rotX(twist_{i+1})
/// is what a blend interpolates; theta_i -> theta_i - twist_i, phi_i -> phi_i + twist_{i+1} -
/// twist_i (twist_n = twist_0 across a loop's seam), and the twist field becomes 0.
Intrinsic bakeTwist(const Intrinsic& key);

/// Rebuilds points and frames (eqs. 1 and 8); frames include the twist field
/// (R_i rotX(twist_i)) when `withTwist` is set.
Curve reconstruct(const Intrinsic& key, bool withTwist = true);

/// The paper's deformation measure in its discrete form for the Q method: the sum over i
/// of the geodesic distances on the 3-sphere between q_{0,i} and q_{1,i} (radians).
double deformationMeasure(const Intrinsic& k0, const Intrinsic& k1);

/// The constant roll rho of k1's frames (radians, in (-pi, pi]) that minimises
/// deformationMeasure(k0, rolled(k1, rho)). Every local minimum of a 720-point grid is
/// refined by bisection on the sign of the measure's derivative; equal minima (symmetric
/// keys) go to the smallest |rho|, then to the positive one.
double minimalRoll(const Intrinsic& k0, const Intrinsic& k1);

}  // namespace skelmorph::morph