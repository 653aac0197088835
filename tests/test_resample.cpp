// Interpolating cubic spline and uniform arc-length resampling.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fixtures.h"
#include "skelmorph/morph/error.h"
#include "skelmorph/morph/quadrature.h"
#include "skelmorph/morph/resample.h"

using namespace skelmorph;
using namespace morph;

TEST(Spline, InterpolatesItsPoints) {
  for (const auto& c : fixtures::testCurves(12)) {
    const CubicSpline s(c.points);
    for (std::size_t k = 0; k < c.points.size(); ++k)
      EXPECT_LT((s.eval(s.knots()[k]) - c.points[k]).norm(), 1e-12) << c.name;
    EXPECT_GE(s.length(), polylineLength(c.points) - 1e-12);  // a curve is longer than its chords
  }
}

TEST(Spline, StraightLineIsExact) {
  const std::vector<Vec3> pts{Vec3(0, 0, 0), Vec3(1, 2, 2), Vec3(1.5, 3, 3), Vec3(3, 6, 6)};
  const CubicSpline s(pts);
  EXPECT_NEAR(s.length(), 9.0, 1e-12);
  const std::vector<Vec3> r = resampleArcLength(pts, 10);
  for (int k = 0; k < 10; ++k)
    EXPECT_LT((r[k] - Vec3(1, 2, 2) * (k / 3.0)).norm(), 1e-12);
}

// The arc-length table's speeds are computed several at a time (detail::splineSpeeds): its
// entries must be, bit for bit, the 8-point rule of derivative(u).norm() on each sub-interval,
// summed in order (what every key's resampling, and so every output file, rests on).
TEST(Spline, ArcLengthIsTheGaussRuleOfTheDerivativesNormBitForBit) {
  for (const auto& c : fixtures::testCurves(40)) {
    const CubicSpline s(c.points);
    const std::vector<double>& u = s.knots();
    double table = 0;
    const auto speed = [&](double x) { return s.derivative(x).norm(); };
    for (std::size_t k = 0; k + 1 < u.size(); ++k) {
      const double sub = (u[k + 1] - u[k]) / CubicSpline::kSub;
      double atFifth = 0;
      for (int j = 0; j < CubicSpline::kSub; ++j) {
        const double u0 = u[k] + j * sub;
        if (j == 4) atFifth = table;
        table += gaussLegendre8(speed, u0, u0 + sub);
      }
      ASSERT_EQ(s.arcLengthAt(u[k + 1]), table) << c.name << " knot " << k + 1;
      const double u4 = u[k] + 4 * sub, mid = u4 + 0.5 * sub;  // inside the fifth sub-interval
      ASSERT_EQ(s.arcLengthAt(mid), atFifth + gaussLegendre8(speed, u4, mid)) << c.name << k;
    }
    EXPECT_EQ(s.length(), table) << c.name;
  }
}

TEST(Spline, ArcLengthInverse) {
  const CubicSpline s(fixtures::knotLike(15));
  for (double f : {0.0, 0.1, 0.37, 0.5, 0.99, 1.0}) {
    const double target = f * s.length();
    EXPECT_NEAR(s.arcLengthAt(s.parameterAtArcLength(target)), target, 1e-10);
  }
}

// Newton converges to the rounding of the arc length itself: a few ulps of the length (the
// search that fell back to bisection whenever its step had converged stopped at 1e-15 of it).
TEST(Spline, ArcLengthInverseToRounding) {
  for (const auto& c : fixtures::testCurves(40)) {
    const CubicSpline s(c.points);
    double worst = 0;
    for (int k = 0; k <= 1000; ++k) {
      const double target = s.length() * k / 1000;
      worst = std::max(worst, std::abs(s.arcLengthAt(s.parameterAtArcLength(target)) - target));
    }
    EXPECT_LE(worst, 4e-16 * s.length()) << c.name;
  }
}

TEST(Resample, UniformInArcLengthAndKeepsEnds) {
  for (const auto& c : fixtures::testCurves(13)) {
    for (int count : {2, 7, 40, 101}) {
      const std::vector<Vec3> r = resampleArcLength(c.points, count);
      ASSERT_EQ(r.size(), static_cast<std::size_t>(count));
      EXPECT_EQ(r.front(), c.points.front());
      EXPECT_EQ(r.back(), c.points.back());
      // Spline arc length between consecutive samples is L / (count - 1).
      const CubicSpline s(c.points);
      const double step = s.length() / (count - 1);
      for (int k = 0; k < count; ++k) {
        const double u = s.parameterAtArcLength(k * step);
        EXPECT_LT((s.eval(u) - r[k]).norm(), 1e-12 * s.length());
        EXPECT_NEAR(s.arcLengthAt(u), k * step, 1e-9 * s.length()) << c.name;
      }
    }
  }
}

TEST(Resample, ApproximatesTheUnderlyingCurve) {
  // 24 points of a circle of radius 2: the spline stays within 1e-3 of the circle and the
  // resampled chords of a circle at equal arc length are equal.
  const std::vector<Vec3> pts = fixtures::planarArc(24);
  const std::vector<Vec3> r = resampleArcLength(pts, 200);
  for (const Vec3& p : r)
    EXPECT_NEAR(p.norm(), 2.0, 1e-3);
  const std::vector<double> l = edgeLengths(r);
  for (double x : l)
    EXPECT_NEAR(x, l[0], 1e-4 * l[0]);
}

TEST(Resample, RejectsBadInput) {
  EXPECT_THROW(resampleArcLength(fixtures::helix(10), 1), InvalidArgument);
  std::vector<Vec3> dup = fixtures::helix(10);
  dup[5] = dup[4];
  EXPECT_THROW(resampleArcLength(dup, 20), InvalidCurve);
  std::vector<Vec3> nan = fixtures::helix(10);
  nan[2].x() = NAN;
  EXPECT_THROW(resampleArcLength(nan, 20), InvalidCurve);
  // Above the largest curve: refused before anything is allocated.
  try {
    resampleArcLength(fixtures::helix(10), kMaxCurvePoints + 1);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("the largest curve accepted"), std::string::npos);
  }
}
