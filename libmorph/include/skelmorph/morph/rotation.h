// Unit-quaternion helpers for the moving-frame method of [Lazarus 1995]
// (F. Lazarus, "A Geometrically Based Approach to 3D Skeleton Curve Blending", INRIA RR-2458).
#pragma once

#include "skelmorph/morph/curve.h"

namespace skelmorph::morph {

/// Rotation of `angle` radians about the local x axis (the tangent of an adapted frame).
Quat rotX(double angle);

/// The RPAF progression quaternion q = (cos(alpha/2), sin(alpha/2) b) with
/// b = (0, -sin theta, cos theta), eq. 10 of [Lazarus 1995] (angles in radians).
Quat swingQuat(double alpha, double theta);

/// First column of the rotation of q: the tangent T of a frame stored as q.
Vec3 firstColumn(const Quat& q);

/// Swing-twist split q = S(alpha, theta) * rotX(phi), where S rotates about an axis
/// perpendicular to x (see swingQuat). `thetaHint` is used when the swing axis is
/// undefined (alpha = 0 or pi). Angles in radians, alpha in [0, pi].
struct SwingTwist {
  double alpha = 0, theta = 0, phi = 0;
  bool axisDefined = true;  ///< false where alpha is 0 or pi (theta is the hint)
};
SwingTwist swingTwist(const Quat& q, double thetaHint);

/// Precomputed spherical interpolation from q0 to q1 on the short arc:
/// slerp(t) = cos(t Omega) q0 + sin(t Omega) u, with u the unit quaternion
/// orthogonal to q0 in the plane of q0, q1. Exact at t = 0 and t = 1 up to rounding and
/// safe when q0 and q1 are nearly equal or nearly opposite.
struct Slerp {
  Slerp() = default;
  Slerp(const Quat& q0, const Quat& q1);
  Quat operator()(double t) const;
  Eigen::Vector4d q0{1, 0, 0, 0};  ///< (x, y, z, w) coefficients of q0
  Eigen::Vector4d u{0, 0, 0, 0};   ///< orthogonal direction (x, y, z, w), zero if q1 = +-q0
  double Omega = 0;                ///< angle between q0 and q1 on the 3-sphere, [0, pi/2]
};

/// One-shot slerp on the short arc.
Quat slerp(const Quat& q0, const Quat& q1, double t);

/// Geodesic distance on the unit 3-sphere between +-q0 and +-q1 (radians, [0, pi/2]).
double sphereDistance(const Quat& q0, const Quat& q1);

/// Logarithm of a unit quaternion as a rotation vector (angle * axis, radians), with the
/// short-arc sign (w >= 0) chosen first.
Vec3 logMap(const Quat& q);
/// Exponential of a rotation vector (angle * axis, radians).
Quat expMap(const Vec3& v);

}  // namespace skelmorph::morph