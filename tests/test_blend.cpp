// The claims of [Lazarus 1995] as tests, over the shared test curves and random curves.
#include <gtest/gtest.h>

#include "fixtures.h"
#include "skelmorph/morph/blend.h"
#include "skelmorph/morph/error.h"
#include "skelmorph/morph/intrinsic.h"
#include "skelmorph/morph/resample.h"
#include "skelmorph/morph/rotation.h"
#include "skelmorph/morph/shapes.h"

using namespace skelmorph;
using namespace morph;
using fixtures::maxAbsDiff;
using fixtures::maxDistance;
using fixtures::testCurves;

namespace {

struct Variant {
  std::string name;
  BlendOptions options;
};

std::vector<Variant> variants() {
  std::vector<Variant> out;
  for (Method m : {Method::Q, Method::A})
    for (FrameType f : {FrameType::Rpaf, FrameType::Frenet})
      for (Roll r : {Roll::Frenet, Roll::Minimal}) {
        BlendOptions o;
        o.method = m;
        o.frame = f;
        o.roll = r;
        std::string name = std::string(m == Method::Q ? "Q" : "A") +
                           (f == FrameType::Rpaf ? "/rpaf" : "/frenet") +
                           (r == Roll::Frenet ? "/frenet-roll" : "/minimal-roll");
        out.push_back({name, o});
      }
  return out;
}

// Every ordered pair of the shared curves plus random curves, all with 40 points.
std::vector<std::pair<std::string, std::pair<Key, Key>>> keyPairs() {
  std::vector<std::pair<std::string, std::pair<Key, Key>>> out;
  const auto curves = testCurves(40);
  for (const auto& a : curves)
    for (const auto& b : curves)
      out.push_back({a.name + "->" + b.name, {{a.points, {}}, {b.points, {}}}});
  std::mt19937 rng(2024);
  for (int k = 0; k < 6; ++k) {
    Key a{fixtures::randomCurve(rng, 40), {}}, b{fixtures::randomCurve(rng, 40), {}};
    out.push_back({"random" + std::to_string(k), {a, b}});
  }
  return out;
}

double lengthOf(const Key& k) {
  return polylineLength(k.points);
}

}  // namespace

TEST(Blend, EndsAreTheKeys) {
  for (const Variant& v : variants())
    for (const auto& [name, keys] : keyPairs()) {
      const Blender b(keys.first, keys.second, v.options);
      const double tol = 1e-10 * std::max(lengthOf(keys.first), lengthOf(keys.second));
      EXPECT_LT(maxDistance(b.evaluate(0.0).points, keys.first.points), tol)
          << v.name << " " << name;
      EXPECT_LT(maxDistance(b.evaluate(1.0).points, keys.second.points), tol)
          << v.name << " " << name;
    }
}

TEST(Blend, LengthIsLinearInTime) {
  // Section 2.2: L(Gamma_t) = (1 - t) L(Gamma_0) + t L(Gamma_1).
  for (const Variant& v : variants())
    for (const auto& [name, keys] : keyPairs()) {
      const Blender b(keys.first, keys.second, v.options);
      const double L0 = lengthOf(keys.first), L1 = lengthOf(keys.second);
      for (double t : {0.1, 0.25, 0.5, 0.8, 0.95})
        EXPECT_NEAR(polylineLength(b.evaluate(t).points), (1 - t) * L0 + t * L1,
                    1e-10 * std::max(L0, L1))
            << v.name << " " << name << " t=" << t;
    }
}

TEST(Blend, ShapeIndependentOfKeyPlacement) {
  // Section 6: the geometry is independent of the relative position of the keys.
  std::mt19937 rng(11);
  for (const Variant& v : variants())
    for (const auto& [name, keys] : keyPairs()) {
      const Blender ref(keys.first, keys.second, v.options);
      const Key moved0{fixtures::randomRigid(rng).apply(keys.first.points), {}};
      const Key moved1{fixtures::randomRigid(rng).apply(keys.second.points), {}};
      for (const auto& [k0, k1] : {std::pair{moved0, keys.second}, std::pair{keys.first, moved1}}) {
        const Blender b(k0, k1, v.options);
        for (double t : {0.3, 0.7}) {
          const std::vector<Vec3> p = ref.evaluate(t).points, q = b.evaluate(t).points;
          EXPECT_LT(maxAbsDiff(edgeLengths(p), edgeLengths(q)), 1e-9) << v.name << " " << name;
          EXPECT_LT(maxAbsDiff(turningAngles(p), turningAngles(q)), 1e-8) << v.name << " " << name;
          // Dihedral angles are ill-conditioned where a turning angle vanishes; compare them
          // where both planes are well defined.
          const std::vector<double> dp = dihedralAngles(p), dq = dihedralAngles(q),
                                    ap = turningAngles(p);
          for (std::size_t i = 0; i < dp.size(); ++i)
            if (ap[i] > 1e-3 && ap[i + 1] > 1e-3) {
              EXPECT_NEAR(std::remainder(dp[i] - dq[i], 2 * M_PI), 0.0, 1e-7)
                  << v.name << " " << name;
            }
        }
      }
    }
}

TEST(Blend, MethodALerpsTurningAnglesExactly) {
  // Method A interpolates alpha_i linearly (eq. 10 with alpha and theta lerped).
  BlendOptions o;
  o.method = Method::A;
  for (const auto& [name, keys] : keyPairs()) {
    const Blender b(keys.first, keys.second, o);
    const std::vector<double> a0 = turningAngles(keys.first.points),
                              a1 = turningAngles(keys.second.points);
    for (double t : {0.2, 0.5, 0.9}) {
      const std::vector<double> at = turningAngles(b.evaluate(t).points);
      for (std::size_t i = 0; i < at.size(); ++i)
        EXPECT_NEAR(at[i], (1 - t) * a0[i] + t * a1[i], 1e-9) << name << " joint " << i;
    }
  }
}

TEST(Blend, MethodQStraightensUnderAPiTwist) {
  // Section 5.3: a key blended with itself under a constant twist of pi (global mode, method
  // Q) is at t = 1/2 a straight segment of the same length, along the first edge.
  std::vector<fixtures::TestCurve> curves = testCurves(40);
  std::mt19937 rng(5);
  for (int k = 0; k < 5; ++k)
    curves.push_back({"random", fixtures::randomCurve(rng, 60, 1.2)});
  for (const auto& c : curves) {
    BlendOptions o;
    o.twistMode = TwistMode::Global;
    const Blender b(Key{c.points, {}}, Key{c.points, ScalarField::constant(M_PI)}, o);
    const Curve mid = b.evaluate(0.5);
    const double L = polylineLength(c.points);
    EXPECT_NEAR(polylineLength(mid.points), L, 1e-10 * L) << c.name;
    for (double a : turningAngles(mid.points))
      EXPECT_LT(a, 1e-9) << c.name;
    const Vec3 dir = (c.points[1] - c.points[0]).normalized();
    EXPECT_LT((mid.points.back() - (c.points[0] + L * dir)).norm(), 1e-9 * L) << c.name;
    // The one-call helper does the same.
    EXPECT_LT(maxDistance(straighten(c.points, 1.0).points, mid.points), 1e-12 * L);
    EXPECT_LT(maxDistance(straighten(c.points, 0.0).points, c.points), 1e-10 * L);
  }
}

TEST(Blend, SeparateTwistKeepsTheGeometryGlobalTwistChangesIt) {
  // Section 5.1 and figures 11, 12: the first key twisted from 0 to 4 pi along its length.
  const std::vector<Vec3> a = resampleArcLength(fixtures::knotLike(30), 40);
  const std::vector<Vec3> b = resampleArcLength(fixtures::helix(30), 40);
  const ScalarField twist{{0.0, 1.0}, {0.0, 4 * M_PI}};
  for (Method m : {Method::Q, Method::A}) {
    BlendOptions plain, separate, global;
    plain.method = separate.method = global.method = m;
    global.twistMode = TwistMode::Global;
    const Blender b0(Key{a, {}}, Key{b, {}}, plain);
    const Blender bs(Key{a, twist}, Key{b, {}}, separate);
    const Blender bg(Key{a, twist}, Key{b, {}}, global);
    for (double t : {0.0, 0.3, 0.6, 1.0}) {
      const Curve c0 = b0.evaluate(t), cs = bs.evaluate(t), cg = bg.evaluate(t);
      EXPECT_LT(maxDistance(c0.points, cs.points), 1e-12);
      // Separate: the frames are those of the untwisted blend turned by the lerped twist.
      const double L = polylineLength(a);
      double s = 0;
      for (std::size_t i = 0; i < cs.frames.size(); ++i) {
        const double phi = (1 - t) * 4 * M_PI * (s + 0.5 * (a[i + 1] - a[i]).norm()) / L;
        s += (a[i + 1] - a[i]).norm();
        EXPECT_LT(cs.frames[i].angularDistance(c0.frames[i] * rotX(phi)), 1e-7);
      }
      if (t == 0.0 || t == 1.0) {
        EXPECT_LT(maxDistance(cg.points, t == 0.0 ? a : b), 1e-10);
      } else {
        EXPECT_GT(maxDistance(c0.points, cg.points), 1e-2) << "global twist changed nothing";
        EXPECT_NEAR(polylineLength(cg.points), polylineLength(c0.points), 1e-10);
      }
    }
  }
}

TEST(Blend, SeparateTwistOfBothKeysRollsTheFramesByTheLerpedField) {
  // Section 5.1, separate mode, both keys twisted (open blend, unevenly spaced points): the
  // in-between's points do not depend on the twist, and each frame is the untwisted blend's
  // rolled about its tangent by (1 - t) phi0 + t phi1, phi_k the key's field at the middle of
  // that edge on its own normalised arc length; the ends are the keys' twisted frames.
  std::mt19937 rng(37);
  const std::vector<Vec3> a = fixtures::knotLike(40), b = fixtures::randomCurve(rng, 40);
  const ScalarField twist0{{0.0, 0.4, 1.0}, {0.5, -2.0, 3.0}, ScalarField::Interp::Smooth};
  const ScalarField twist1{{0.2, 0.9}, {-1.0, 5.0}, ScalarField::Interp::Linear};
  auto middles = [](const std::vector<Vec3>& p) {
    std::vector<double> u;
    const double L = polylineLength(p);
    double s = 0;
    for (std::size_t i = 0; i + 1 < p.size(); ++i) {
      const double e = (p[i + 1] - p[i]).norm();
      u.push_back((s + 0.5 * e) / L);
      s += e;
    }
    return u;
  };
  const std::vector<double> u0 = middles(a), u1 = middles(b);
  for (Method m : {Method::Q, Method::A})
    for (FrameType f : {FrameType::Rpaf, FrameType::Frenet}) {
      BlendOptions o;
      o.method = m;
      o.frame = f;
      const std::string name =
          std::string(m == Method::Q ? "Q" : "A") + (f == FrameType::Rpaf ? "/rpaf" : "/frenet");
      const Blender plain(Key{a, {}}, Key{b, {}}, o);
      const Blender twisted(Key{a, twist0}, Key{b, twist1}, o);
      for (double t : {0.0, 0.25, 0.5, 0.8, 1.0}) {
        const Curve c0 = plain.evaluate(t), c = twisted.evaluate(t);
        EXPECT_LT(maxDistance(c.points, c0.points), 1e-12) << name << " t=" << t;
        ASSERT_EQ(c.frames.size(), u0.size());
        for (std::size_t i = 0; i < c.frames.size(); ++i) {
          // The roll of frame i against the untwisted one: a rotation about T (x) alone.
          const Quat rel = (c0.frames[i].conjugate() * c.frames[i]).normalized();
          EXPECT_LT(std::hypot(rel.y(), rel.z()), 1e-9) << name << " t=" << t << " edge " << i;
          const double roll = 2 * std::atan2(rel.x(), rel.w());
          const double want = (1 - t) * twist0(u0[i]) + t * twist1(u1[i]);
          EXPECT_NEAR(std::remainder(roll - want, 2 * M_PI), 0.0, 1e-9)
              << name << " t=" << t << " edge " << i << ": rolled " << roll << ", field " << want;
        }
        if (t == 0.0 || t == 1.0) {
          // The keys themselves, twisted frames included.
          const Curve key = reconstruct(encode(t == 0.0 ? a : b, f, t == 0.0 ? twist0 : twist1));
          EXPECT_LT(maxDistance(c.points, key.points), 1e-10) << name << " t=" << t;
          for (std::size_t i = 0; i < c.frames.size(); ++i)
            EXPECT_LT(c.frames[i].angularDistance(key.frames[i]), 1e-9)
                << name << " t=" << t << " edge " << i;
        }
      }
    }
}

TEST(Blend, SpeedFieldSweepsAlongTheCurve) {
  // Section 5.2: x_{t,i} = (1 - f(t, i)) x_{0,i} + f(t, i) x_{1,i}, f(0) = 0, f(1) = 1.
  for (double a : {0.1, 0.5, 1.0, 3.0, 20.0}) {
    EXPECT_EQ(speedLaw(a, 0.0), 0.0);
    EXPECT_EQ(speedLaw(a, 1.0), 1.0);
    double prev = 0;
    for (int k = 1; k <= 100; ++k) {
      const double f = speedLaw(a, k / 100.0);
      EXPECT_GT(f, prev);
      prev = f;
    }
  }
  const Key seg{lineCurve(Vec3::Zero(), Vec3(0, 0, 4), 40), {}};
  const Key spiral{spiralCurve(2.0, 0.4, 1.5, 2.5, 40), {}};
  BlendOptions o;
  o.speed = ScalarField{{0.0, 1.0}, {8.0, 0.125}};  // the start changes first
  const Blender b(seg, spiral, o);
  EXPECT_LT(maxDistance(b.evaluate(0.0).points, seg.points), 1e-10);
  EXPECT_LT(maxDistance(b.evaluate(1.0).points, spiral.points), 1e-10);
  const Curve mid = b.evaluate(0.5);
  const std::vector<double> l = edgeLengths(mid.points), l0 = edgeLengths(seg.points),
                            l1 = edgeLengths(spiral.points);
  const double L0 = polylineLength(seg.points);
  double s = 0;
  for (std::size_t i = 0; i < l.size(); ++i) {
    const double u = (s + 0.5 * l0[i]) / L0;
    s += l0[i];
    const double fLinear = speedLaw((1 - u) * 8.0 + u * 0.125, 0.5);
    EXPECT_NEAR(l[i], (1 - fLinear) * l0[i] + fLinear * l1[i], 1e-12) << i;
  }
  // Key 0 is straight (q_0 = identity), so slerp turns joint i by exactly f(t, a_i) alpha_1,i,
  // with a_i the field at the joint's normalised arc length on key 0.
  const std::vector<double> at = turningAngles(mid.points), a1 = turningAngles(spiral.points);
  for (std::size_t i = 0; i < at.size(); ++i) {
    const double u = (i + 1.0) / (at.size() + 1.0);
    EXPECT_NEAR(at[i], speedLaw((1 - u) * 8.0 + u * 0.125, 0.5) * a1[i], 1e-9) << i;
  }
  EXPECT_GT(at.front() / a1.front(), 0.8);  // the start has nearly become the spiral
  EXPECT_LT(at.back() / a1.back(), 0.3);    // the end has barely moved
  o.speed.value[1] = 0.0;
  EXPECT_THROW(Blender(seg, spiral, o), InvalidArgument);
}

TEST(Blend, MinimalRollMinimisesTheDeformationMeasure) {
  std::mt19937 rng(17);
  for (int trial = 0; trial < 6; ++trial) {
    const Intrinsic k0 = encode(fixtures::randomCurve(rng, 50)),
                    k1 = encode(fixtures::randomCurve(rng, 50));
    const double rho = minimalRoll(k0, k1);
    const double best = deformationMeasure(k0, rolled(k1, rho));
    for (int j = 0; j < 3600; ++j)
      EXPECT_LE(best, deformationMeasure(k0, rolled(k1, -M_PI + 2 * M_PI * j / 3600)) + 1e-9);
    EXPECT_LE(best, deformationMeasure(k0, k1) + 1e-12);
  }
  // A key against a rolled copy of itself: the roll is undone and the measure is zero.
  const Intrinsic h = encode(fixtures::helix(40));
  const double rho = minimalRoll(h, rolled(h, 0.9));
  EXPECT_NEAR(std::remainder(rho + 0.9, 2 * M_PI), 0.0, 1e-6);
  EXPECT_NEAR(deformationMeasure(h, rolled(rolled(h, 0.9), rho)), 0.0, 1e-5);
}

TEST(Blend, ConvergesAsTheSamplingStepGoesToZero) {
  // Appendix A: blends of the same splines sampled with n and 2n edges approach each other;
  // point k of the coarse blend sits at the arc length of point 2k of the fine one.
  const std::vector<Vec3> ctrl0 = fixtures::knotLike(12), ctrl1 = fixtures::helix(12);
  for (Method m : {Method::Q, Method::A}) {
    BlendOptions o;
    o.method = m;
    std::vector<double> gap;
    for (int n : {10, 20, 40, 80, 160}) {
      const Blender coarse(Key{resampleArcLength(ctrl0, n + 1), {}},
                           Key{resampleArcLength(ctrl1, n + 1), {}}, o);
      const Blender fine(Key{resampleArcLength(ctrl0, 2 * n + 1), {}},
                         Key{resampleArcLength(ctrl1, 2 * n + 1), {}}, o);
      const std::vector<Vec3> c = coarse.evaluate(0.5).points, f = fine.evaluate(0.5).points;
      double d = 0;
      for (int k = 0; k <= n; ++k)
        d = std::max(d, (c[k] - f[2 * k]).norm());
      gap.push_back(d);
    }
    for (std::size_t k = 1; k < gap.size(); ++k)
      EXPECT_LT(gap[k], 0.7 * gap[k - 1]) << k;
    EXPECT_LT(gap.back(), 0.01 * polylineLength(resampleArcLength(ctrl0, 100)));
  }
}

TEST(Blend, TenAndFortySamplesGiveCloseShapes) {
  // Figure 10 against figure 8: the same splines with 10 and 40 points, method Q.
  const std::vector<Vec3> ctrl0 = fixtures::planarArc(8), ctrl1 = fixtures::knotLike(12);
  const Blender b10(Key{resampleArcLength(ctrl0, 10), {}}, Key{resampleArcLength(ctrl1, 10), {}});
  const Blender b40(Key{resampleArcLength(ctrl0, 40), {}}, Key{resampleArcLength(ctrl1, 40), {}});
  for (double t : {0.25, 0.5, 0.75}) {
    const std::vector<Vec3> p10 = b10.evaluate(t).points, p40 = b40.evaluate(t).points;
    const double L = polylineLength(p40);
    // Compare at equal normalised arc length along each polyline.
    const std::vector<Vec3> r10 = resampleArcLength(p10, 91), r40 = resampleArcLength(p40, 91);
    EXPECT_LT(maxDistance(r10, r40), 0.08 * L) << t;
  }
}

TEST(Blend, DegenerateInputs) {
  const Key good{fixtures::helix(10), {}};
  Key nan = good;
  nan.points[6].z() = NAN;
  try {
    Blender(good, nan);
    FAIL();
  } catch (const InvalidCurve& e) {
    EXPECT_EQ(e.pointIndex(), 6u);
    EXPECT_NE(std::string(e.what()).find("key 1"), std::string::npos);
  }
  EXPECT_THROW(Blender(good, Key{{Vec3::Zero()}, {}}), InvalidCurve);
  Key dup = good;
  dup.points[3] = dup.points[2];
  EXPECT_THROW(Blender(dup, good), InvalidCurve);
  EXPECT_THROW(Blender(good, Key{fixtures::helix(11), {}}), InvalidArgument);
  EXPECT_THROW(Blender(good, good).evaluate(NAN), InvalidArgument);

  // A 180 degree reversal blends to finite curves, deterministically.
  const Key reversal{{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0),
                      Vec3(1, 2, 1), Vec3(0, 2, 2), Vec3(0, 1, 3), Vec3(0, 0, 3), Vec3(1, 0, 4)},
                     {}};
  for (Method m : {Method::Q, Method::A}) {
    BlendOptions o;
    o.method = m;
    const Blender b(reversal, good, o), again(reversal, good, o);
    EXPECT_LT(maxDistance(b.evaluate(0.0).points, reversal.points), 1e-12);
    for (double t : {0.25, 0.5, 0.75}) {
      const Curve c = b.evaluate(t);
      for (const Vec3& p : c.points)
        EXPECT_TRUE(p.allFinite());
      EXPECT_EQ(maxDistance(c.points, again.evaluate(t).points), 0.0);
    }
  }
  // Two-point keys: one edge, no joint.
  const Key e0{{Vec3(0, 0, 0), Vec3(1, 0, 0)}, {}}, e1{{Vec3(0, 0, 0), Vec3(0, 3, 0)}, {}};
  const Curve half = blend(e0, e1, 0.5);
  EXPECT_NEAR(polylineLength(half.points), 2.0, 1e-14);
  EXPECT_LT(maxDistance(blend(e0, e1, 1.0).points, e1.points), 1e-14);
  // Two exactly straight keys stay straight.
  const Key s0{lineCurve(Vec3::Zero(), Vec3(1, 2, 3), 12), {}},
      s1{lineCurve(Vec3(5, 0, 0), Vec3(5, 4, 0), 12), {}};
  for (double a : turningAngles(blend(s0, s1, 0.4).points))
    EXPECT_LT(a, 1e-12);
}

TEST(Blend, EvaluateAllocatesNothingWithABuffer) {
  const Blender b(Key{fixtures::helix(1000), {}}, Key{fixtures::knotLike(1000), {}});
  Curve out = b.evaluate(0.1);
  const Vec3* points = out.points.data();
  const Quat* frames = out.frames.data();
  for (double t : {0.2, 0.5, 0.9}) {
    b.evaluate(t, out);
    EXPECT_EQ(out.points.data(), points);
    EXPECT_EQ(out.frames.data(), frames);
  }
}
