// The sweep of one edge at fraction u (skin/axial.h): its place, its frame F(u). Binding and
// deforming call the same inline code, so that a target equal to the rest gives the same
// frames to the bit and the mesh back within rounding.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "skelmorph/skin/axial.h"

namespace skelmorph::skin::axial {

using Edge = AxialPose::Edge;
using morph::Vec3;

/// C(u) = P + u e (world units).
inline Vec3 placeAt(const Edge& E, double u) {
  return E.P + u * E.e;
}

/// F(u) as a quaternion (w, x, y, z), not normalised: M(T -> n(u)) (R X)(u) with the minimal
/// rotation M = (|n| + T.n, T x n) and (R X)(u) = R X(0) + u (R X(1) - R X(0)), expanded per
/// edge into A(u) + |n(u)| (R X)(u) (AxialPose::Edge).
inline void frameQuat(const Edge& E, double u, double q[4]) {
  const double nn = std::sqrt(E.k0 + u * (E.k1 + u * E.k2));
  for (int k = 0; k < 4; ++k)
    q[k] = E.A0[k] + u * (E.A1[k] + u * E.A2[k]) + nn * (E.g0[k] + u * E.dg[k]);
}

/// The rotation matrix of a quaternion that need not be unit (divided by its squared norm).
inline Eigen::Matrix3d rotationOf(const double q[4]) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  const double s = 2 / (w * w + x * x + y * y + z * z);
  const double xx = s * x * x, yy = s * y * y, zz = s * z * z;
  const double xy = s * x * y, xz = s * x * z, yz = s * y * z;
  const double wx = s * w * x, wy = s * w * y, wz = s * w * z;
  Eigen::Matrix3d R;
  R << 1 - (yy + zz), xy - wz, xz + wy,  //
      xy + wz, 1 - (xx + zz), yz - wx,   //
      xz - wy, yz + wx, 1 - (xx + yy);
  return R;
}

/// F(u) as a rotation matrix: its first column is n(u) / |n(u)|.
inline Eigen::Matrix3d frameAt(const Edge& E, double u) {
  double q[4];
  frameQuat(E, u, q);
  return rotationOf(q);
}

/// The fold ratio of an offset o = x - C(u) at u: o . (b_{i+1} - b_i) / (e . n(u)), the
/// discrete kappa times the offset towards the centre of the bend; the sweep folds at >= 1.
inline double foldRatio(const Edge& E, double u, const Vec3& o) {
  return o.dot(E.db) / (E.en0 + u * E.den);
}

}  // namespace skelmorph::skin::axial
