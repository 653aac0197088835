// Polyline validation and measures.
#include <gtest/gtest.h>

#include "fixtures.h"
#include "skelmorph/morph/curve.h"
#include "skelmorph/morph/error.h"
#include "skelmorph/morph/shapes.h"

using namespace skelmorph;
using namespace morph;

TEST(Curve, ValidateNamesTheOffendingPoint) {
  std::vector<Vec3> pts = fixtures::helix(10);
  EXPECT_NO_THROW(validatePolyline(pts));
  pts[4].y() = std::nan("");
  try {
    validatePolyline(pts, "key 1");
    FAIL() << "NaN accepted";
  } catch (const InvalidCurve& e) {
    EXPECT_EQ(e.pointIndex(), 4u);
    EXPECT_NE(std::string(e.what()).find("key 1: point 4"), std::string::npos) << e.what();
  }
  pts[4].y() = INFINITY;
  EXPECT_THROW(validatePolyline(pts), InvalidCurve);
}

TEST(Curve, ValidateRejectsTooFewAndCoincidentPoints) {
  EXPECT_THROW(validatePolyline({}), InvalidCurve);
  EXPECT_THROW(validatePolyline({Vec3(1, 2, 3)}), InvalidCurve);
  std::vector<Vec3> pts = fixtures::planarArc(8);
  pts.insert(pts.begin() + 3, pts[3]);
  try {
    validatePolyline(pts);
    FAIL() << "duplicate point accepted";
  } catch (const InvalidCurve& e) {
    EXPECT_EQ(e.pointIndex(), 4u);
    EXPECT_NE(std::string(e.what()).find("points 3 and 4 coincide"), std::string::npos) << e.what();
  }
  std::vector<Vec3> huge(std::size_t(kMaxCurvePoints) + 1);
  for (std::size_t i = 0; i < huge.size(); ++i)
    huge[i] = Vec3(double(i), 0, 0);
  EXPECT_THROW(validatePolyline(huge), InvalidCurve);
  huge.pop_back();
  EXPECT_NO_THROW(validatePolyline(huge));
}

TEST(Curve, MeasuresOfAHelix) {
  // Helix radius 1 and pitch 1 (c = 1/(2 pi)) sampled at parameter step h: chord
  // sqrt(2 - 2 cos h + c^2 h^2); turning angles all equal; dihedral angles all equal.
  const int n = 50;
  const std::vector<Vec3> pts = fixtures::helix(n);
  const double h = 4 * M_PI / (n - 1), c = 1 / (2 * M_PI);
  const double chord = std::sqrt(2 - 2 * std::cos(h) + c * c * h * h);
  for (double l : edgeLengths(pts))
    EXPECT_NEAR(l, chord, 1e-12);
  EXPECT_NEAR(polylineLength(pts), (n - 1) * chord, 1e-10);
  const std::vector<double> alpha = turningAngles(pts), tau = dihedralAngles(pts);
  for (double a : alpha)
    EXPECT_NEAR(a, alpha[0], 1e-12);
  for (double t : tau)
    EXPECT_NEAR(t, tau[0], 1e-12);
  EXPECT_GT(tau[0], 0);  // right-handed helix: positive torsion
}

TEST(Curve, Generators) {
  const std::vector<Vec3> arc = arcCurve(2.0, M_PI, 21);
  for (const Vec3& p : arc)
    EXPECT_NEAR(p.norm(), 2.0, 1e-14);
  EXPECT_THROW(lineCurve(Vec3::Zero(), Vec3::UnitX(), 1), InvalidArgument);
  const std::vector<Vec3> sp = spiralCurve(2.0, 1.0, 3.0, 2.0, 11);
  EXPECT_NEAR(sp.front().norm(), 2.0, 1e-14);
  EXPECT_NEAR(sp.back().head<2>().norm(), 1.0, 1e-14);
  EXPECT_NEAR(sp.back().z(), 3.0, 1e-14);
}
