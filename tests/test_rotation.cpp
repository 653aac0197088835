// Quaternion helpers: slerp on the short arc, swing-twist split, log/exp.
#include <gtest/gtest.h>

#include <random>

#include "skelmorph/morph/rotation.h"

using namespace skelmorph;
using namespace morph;

namespace {
Quat randomQuat(std::mt19937& rng) {
  std::normal_distribution<double> g(0, 1);
  return Quat(g(rng), g(rng), g(rng), g(rng)).normalized();
}
double angleBetween(const Quat& a, const Quat& b) {
  return a.angularDistance(b);
}
}  // namespace

TEST(Rotation, SlerpEndpointsUnitNormAndConstantSpeed) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const Quat a = randomQuat(rng), b = randomQuat(rng);
    const Slerp s(a, b);
    EXPECT_LT(angleBetween(s(0), a), 1e-7);
    EXPECT_LT((s(0).coeffs() - a.coeffs()).norm(), 1e-15);
    EXPECT_LT(angleBetween(s(1), b), 1e-7);
    const double total = angleBetween(a, b);
    for (double t : {0.1, 0.3, 0.5, 0.9}) {
      EXPECT_NEAR(s(t).norm(), 1.0, 1e-14);
      EXPECT_NEAR(angleBetween(a, s(t)), t * total, 1e-9);  // constant angular speed
    }
  }
}

TEST(Rotation, SlerpTakesTheShortArc) {
  std::mt19937 rng(8);
  for (int trial = 0; trial < 50; ++trial) {
    const Quat a = randomQuat(rng), b = randomQuat(rng);
    Quat minusB;
    minusB.coeffs() = -b.coeffs();
    for (double t : {0.25, 0.5, 0.75}) {
      EXPECT_LT(angleBetween(slerp(a, b, t), slerp(a, minusB, t)), 1e-7);
      EXPECT_LE(angleBetween(a, slerp(a, b, t)), angleBetween(a, b) + 1e-12);
    }
  }
}

TEST(Rotation, SlerpNearlyEqualAndIdentical) {
  const Quat a = Quat(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()));
  const Quat b = Quat(Eigen::AngleAxisd(0.7 + 1e-13, Vec3(1, 2, 3).normalized()));
  for (double t : {0.0, 0.5, 1.0}) {
    const Quat r = slerp(a, b, t), same = slerp(a, a, t);
    EXPECT_TRUE(r.coeffs().allFinite());
    EXPECT_TRUE(same.coeffs().allFinite());
    EXPECT_LT((same.coeffs() - a.coeffs()).norm(), 1e-15);
    EXPECT_LT((r.coeffs() - a.coeffs()).norm(), 1e-12);
  }
}

TEST(Rotation, SwingTwistRebuildsTheQuaternion) {
  std::mt19937 rng(9);
  for (int trial = 0; trial < 200; ++trial) {
    const Quat q = randomQuat(rng);
    const SwingTwist st = swingTwist(q, 0.0);
    const Quat back = swingQuat(st.alpha, st.theta) * rotX(st.phi);
    EXPECT_LT(angleBetween(back, q), 1e-7);
    EXPECT_NEAR(st.alpha, std::acos(std::clamp(firstColumn(q).x(), -1.0, 1.0)), 1e-9);
  }
  // A pure swing has no twist, a pure twist no swing.
  const SwingTwist s = swingTwist(swingQuat(0.4, 1.1), 0.0);
  EXPECT_NEAR(s.alpha, 0.4, 1e-14);
  EXPECT_NEAR(s.theta, 1.1, 1e-14);
  EXPECT_NEAR(s.phi, 0.0, 1e-14);
  const SwingTwist t = swingTwist(rotX(0.8), 0.25);
  EXPECT_FALSE(t.axisDefined);
  EXPECT_NEAR(t.alpha, 0.0, 1e-15);
  EXPECT_EQ(t.theta, 0.25);
  EXPECT_NEAR(t.phi, 0.8, 1e-14);
}

TEST(Rotation, SwingQuatIsEquationTen) {
  // The rotation of angle alpha about b = (0, -sin theta, cos theta) maps x to
  // (cos alpha, sin alpha cos theta, sin alpha sin theta).
  for (double alpha : {0.0, 0.3, 1.5, 3.0})
    for (double theta : {-2.0, 0.0, 0.7, 3.1}) {
      const Vec3 T = firstColumn(swingQuat(alpha, theta));
      EXPECT_NEAR(T.x(), std::cos(alpha), 1e-15);
      EXPECT_NEAR(T.y(), std::sin(alpha) * std::cos(theta), 1e-15);
      EXPECT_NEAR(T.z(), std::sin(alpha) * std::sin(theta), 1e-15);
    }
}

TEST(Rotation, LogExpRoundTrip) {
  std::mt19937 rng(10);
  for (int trial = 0; trial < 100; ++trial) {
    const Quat q = randomQuat(rng);
    EXPECT_LT(angleBetween(expMap(logMap(q)), q), 1e-7);
    EXPECT_LE(logMap(q).norm(), M_PI + 1e-12);
  }
  EXPECT_EQ(logMap(Quat::Identity()).norm(), 0.0);
  EXPECT_NEAR(sphereDistance(Quat::Identity(), rotX(1.0)), 0.5, 1e-15);
}
