// Adapted frames (paper section 3) and the intrinsic encoding (section 6, preprocessing).
#include <gtest/gtest.h>

#include "fixtures.h"
#include "skelmorph/morph/error.h"
#include "skelmorph/morph/frames.h"
#include "skelmorph/morph/intrinsic.h"
#include "skelmorph/morph/rotation.h"

using namespace skelmorph;
using namespace morph;
using fixtures::testCurves;

TEST(Frames, AdaptedOnEveryEdge) {
  for (const auto& c : testCurves()) {
    for (FrameType type : {FrameType::Rpaf, FrameType::Frenet}) {
      const std::vector<Quat> R = computeFrames(c.points, type);
      ASSERT_EQ(R.size(), c.points.size() - 1);
      for (std::size_t i = 0; i < R.size(); ++i) {
        const Vec3 T = (c.points[i + 1] - c.points[i]).normalized();
        EXPECT_LT((firstColumn(R[i]) - T).norm(), 1e-12) << c.name << " edge " << i;
        EXPECT_NEAR(R[i].norm(), 1.0, 1e-14);
      }
    }
  }
}

TEST(Frames, RpafDoesNotTwistAndStartsFrenetAtTheFirstBend) {
  for (const auto& c : testCurves()) {
    const std::vector<Quat> R = computeFrames(c.points, FrameType::Rpaf);
    for (std::size_t i = 0; i + 1 < R.size(); ++i) {
      // Eq. 9: the progression is a rotation about an axis orthogonal to the tangent, so the
      // x component of its quaternion (the angular velocity along T) is zero.
      const Quat r = R[i].conjugate() * R[i + 1];
      EXPECT_NEAR(r.x(), 0.0, 1e-12) << c.name << " joint " << i;
    }
    // The first bend's binormal is the third axis of the frame there.
    for (std::size_t i = 0; i + 2 < c.points.size(); ++i) {
      const Vec3 t0 = (c.points[i + 1] - c.points[i]).normalized();
      const Vec3 t1 = (c.points[i + 2] - c.points[i + 1]).normalized();
      if (t0.cross(t1).norm() > 1e-6) {
        const Vec3 b = t0.cross(t1).normalized();
        EXPECT_LT((R[i].toRotationMatrix().col(2) - b).norm(), 1e-9) << c.name;
        break;
      }
    }
  }
}

TEST(Frames, FrenetBinormalIsTheEdgeCrossProduct) {
  const std::vector<Vec3> pts = fixtures::knotLike(40);
  const std::vector<Quat> F = computeFrames(pts, FrameType::Frenet);
  for (std::size_t i = 0; i + 2 < pts.size(); ++i) {
    const Vec3 t0 = (pts[i + 1] - pts[i]).normalized(), t1 = (pts[i + 2] - pts[i + 1]).normalized();
    EXPECT_LT((F[i].toRotationMatrix().col(2) - t0.cross(t1).normalized()).norm(), 1e-10);
  }
}

TEST(Frames, StraightCurveHasADeterministicFrame) {
  // No bend: the binormal is the world axis least aligned with T, made orthogonal.
  const std::vector<Vec3> pts{Vec3(0, 0, 0), Vec3(1, 0.2, 0.1), Vec3(2, 0.4, 0.2)};
  const Eigen::Matrix3d m = initialFrame(pts).toRotationMatrix();
  const Vec3 T = Vec3(1, 0.2, 0.1).normalized();
  const Vec3 expected = (Vec3::UnitZ() - T.z() * T).normalized();
  EXPECT_LT((m.col(2) - expected).norm(), 1e-14);
  for (const Quat& R : computeFrames(pts, FrameType::Rpaf))
    EXPECT_LT((R.coeffs() - initialFrame(pts).coeffs()).norm(), 1e-14);
}

TEST(Intrinsic, EncodeThenReconstructGivesTheKeyBack) {
  for (const auto& c : testCurves())
    for (FrameType type : {FrameType::Rpaf, FrameType::Frenet}) {
      const Intrinsic k = encode(c.points, type);
      const Curve back = reconstruct(k);
      const double L = polylineLength(c.points);
      EXPECT_LT(fixtures::maxDistance(back.points, c.points), 1e-12 * L) << c.name;
      for (std::size_t i = 0; i < k.alpha.size(); ++i) {
        EXPECT_NEAR(k.alpha[i], turningAngles(c.points)[i], 1e-9) << c.name;
        if (i > 0) {
          EXPECT_LE(std::abs(k.theta[i] - k.theta[i - 1]), M_PI + 1e-12);
        }
        const Quat again = swingQuat(k.alpha[i], k.theta[i]) * rotX(k.phi[i]);
        EXPECT_LT(again.angularDistance(k.q[i]), 1e-7) << c.name;
      }
    }
}

TEST(Intrinsic, HelixThetaIsAPrimitiveOfTorsion) {
  // Constant torsion: theta_{i+1} - theta_i is the same at every joint and equals (minus)
  // the dihedral angle; alpha is constant.
  const std::vector<Vec3> pts = fixtures::helix(60);
  const Intrinsic k = encode(pts);
  const double step = k.theta[1] - k.theta[0];
  EXPECT_GT(std::abs(step), 1e-3);
  for (std::size_t i = 1; i < k.theta.size(); ++i) {
    EXPECT_NEAR(k.theta[i] - k.theta[i - 1], step, 1e-10);
    EXPECT_NEAR(k.alpha[i], k.alpha[0], 1e-12);
  }
  EXPECT_NEAR(std::abs(step), std::abs(dihedralAngles(pts)[0]), 1e-10);
}

TEST(Intrinsic, ThetaIsDefinedOnStraightStretches) {
  const std::vector<Vec3> pts = fixtures::straightInBent(41);
  const Intrinsic k = encode(pts);
  for (std::size_t i = 0; i < k.alpha.size(); ++i) {
    EXPECT_TRUE(std::isfinite(k.theta[i]));
    if (k.alpha[i] == 0.0 && i > 0) {
      EXPECT_EQ(k.theta[i], k.theta[i - 1]) << i;  // carried
    }
  }
  const Intrinsic s = encode(fixtures::straight(10));
  for (double th : s.theta)
    EXPECT_EQ(th, 0.0);
}

TEST(Intrinsic, ReversalIsHandledDeterministically) {
  // A 180 degree reversal at point 2: binormal undefined, alpha = pi about the carried axis.
  const std::vector<Vec3> pts{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 1, 0), Vec3(1.5, 0.5, 0),
                              Vec3(1.5, 0.5, 1)};
  const Intrinsic a = encode(pts), b = encode(pts);
  EXPECT_NEAR(a.alpha[1], M_PI, 1e-12);
  EXPECT_EQ(a.theta[1], a.theta[0]);
  for (std::size_t i = 0; i < a.q.size(); ++i)
    EXPECT_EQ(a.q[i].coeffs(), b.q[i].coeffs());
  EXPECT_LT(fixtures::maxDistance(reconstruct(a).points, pts), 1e-12);
}

TEST(Intrinsic, RollAndTwistBakingKeepTheGeometry) {
  const std::vector<Vec3> pts = fixtures::knotLike(40);
  const Intrinsic k = encode(pts, FrameType::Rpaf, ScalarField{{0.0, 1.0}, {0.0, 4 * M_PI}});
  const Curve base = reconstruct(k);
  for (const Intrinsic& v : {rolled(k, 1.3), bakeTwist(k)}) {
    const Curve c = reconstruct(v);
    EXPECT_LT(fixtures::maxDistance(c.points, base.points), 1e-11);
  }
  // Baking moves the twist into the frames: the same frames as R_i rotX(twist_i).
  const Curve baked = reconstruct(bakeTwist(k));
  for (std::size_t i = 0; i < baked.frames.size(); ++i)
    EXPECT_LT(baked.frames[i].angularDistance(base.frames[i]), 1e-7);
  EXPECT_NEAR(k.twist.back(), 4 * M_PI * (1 - 0.5 * k.length.back() / k.totalLength()), 1e-12);
}
