// Interpolating cubic spline through a polyline and uniform arc-length resampling,
// so that keys with different vertex counts can be blended (the paper assumes
// regularly sampled smooth curves, [Lazarus 1995] section 1).
#pragma once

#include <vector>

#include "skelmorph/morph/curve.h"

namespace skelmorph::morph {

/// A C2 cubic spline interpolating the points at chord-length parameters (knots u_k =
/// cumulative chord length, world units), with not-a-knot end conditions (exact for cubics;
/// natural ends would flatten the curvature at the ends). Two points give a segment.
class CubicSpline {
 public:
  /// Throws InvalidCurve (via validatePolyline) for < 2 points, non-finite or coincident points.
  explicit CubicSpline(const std::vector<Vec3>& points);

  /// Position at chord parameter u in [0, knots().back()].
  Vec3 eval(double u) const;
  /// First derivative dP/du at u.
  Vec3 derivative(double u) const;
  /// Arc length of the spline from its start to parameter u (world units).
  double arcLengthAt(double u) const;
  /// Total arc length of the spline (world units).
  double length() const { return cumulative_.back(); }
  /// Parameter u where the arc length from the start equals s (s clamped to [0, length()]).
  double parameterAtArcLength(double s) const;
  /// eval(parameterAtArcLength(s)), bit for bit, without searching the knots again.
  Vec3 pointAtArcLength(double s) const;

  const std::vector<double>& knots() const { return knots_; }

  /// Arc-length table entries per segment: the arc length at the ends of kSub equal
  /// sub-intervals, each by the 8-point Gauss-Legendre rule of |derivative(u)|.
  static constexpr int kSub = 16;

 private:
  int segmentOf(double u) const;
  int segmentNear(double u, int k) const;  // segmentOf(u), searched from segment k
  Vec3 evalIn(int k, double u) const;      // eval and derivative on segment k
  Vec3 derivativeIn(int k, double u) const;
  double parameterAtArcLength(double s, int& seg) const;  // seg: its segment, near u
  double segmentArcLength(int seg, double u0, double u1) const;
  void speeds(int seg, const double* u, double* out, int count) const;
  void subLengths(int seg, double* out) const;  // kSub sub-intervals' arc lengths

  std::vector<double> knots_;
  std::vector<Vec3> a_, b_, c_, d_;  // P(u) = a + b h + c h^2 + d h^3, h = u - knot
  std::vector<double> table_;        // arc length at sub-knots, kSub per segment + 1
  std::vector<double> cumulative_;   // arc length at knots
};

/// Resamples `points` to `count` points equally spaced in arc length along the
/// interpolating cubic spline; the first and last points are kept exactly.
/// Throws InvalidArgument for count < 2 and InvalidCurve for a bad polyline.
std::vector<Vec3> resampleArcLength(const std::vector<Vec3>& points, int count);

}  // namespace skelmorph::morph