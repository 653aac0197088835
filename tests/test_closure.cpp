// Closed skeleton loops (issue 16): the closure of blended loops (morph/closure.h) and what
// survives of the paper's claims for them.
#include <gtest/gtest.h>

#include <cmath>

#include "morph/blend.h"
#include "morph/closure.h"
#include "morph/error.h"
#include "morph/resample.h"
#include "morph/shapes.h"
#include "morph/timeline.h"

using namespace morph;

namespace {
Vec3 tangent(const Quat& q) {
  return q * Vec3::UnitX();
}
double maxEdge(const std::vector<Vec3>& p) {
  double m = 0;
  for (std::size_t i = 0; i + 1 < p.size(); ++i)
    m = std::max(m, (p[i + 1] - p[i]).norm());
  return m;
}
BlendOptions closedQ() {
  BlendOptions o;
  o.closed = true;
  return o;
}
}  // namespace

// A ring becoming a trefoil: closed at every t, the keys back at t = 0 and 1, the length
// within the closure gap of the paper's linear law, frames that close across the seam.
TEST(Closure, RingToTrefoilStaysClosed) {
  const std::vector<Vec3> ring = ringCurve(2.0, 120), knot = trefoilCurve(2.0, 120);
  for (Method method : {Method::Q, Method::A}) {
    BlendOptions o = closedQ();
    o.method = method;
    BlendOptions open = o;
    open.closed = false;
    const Blender closed({ring, {}}, {knot, {}}, o), plain({ring, {}}, {knot, {}}, open);
    const double L0 = polylineLength(ring), L1 = polylineLength(knot);
    for (double t : {0.0, 0.1, 0.3, 0.5, 0.7, 0.9, 1.0}) {
      const Curve c = closed.evaluate(t), u = plain.evaluate(t);
      ASSERT_TRUE(isClosed(c.points)) << t;
      const double gap = (u.points.back() - u.points.front()).norm();
      if (t == 0.0 || t == 1.0) {
        const std::vector<Vec3>& key = t == 0.0 ? ring : knot;
        for (std::size_t i = 0; i < key.size(); ++i)
          EXPECT_LT((c.points[i] - key[i]).norm(), 1e-9) << t << " " << i;
      } else {
        EXPECT_GT(gap, 1e-6) << "the open blend should not close by itself at t = " << t;
      }
      // Length: the open blend's is (1 - t) L0 + t L1 exactly; the closure moves it by <= gap.
      EXPECT_LE(std::abs(polylineLength(c.points) - ((1 - t) * L0 + t * L1)), gap + 1e-9) << t;
      // Frames follow the closed edges and the seam keeps only its share of the roll.
      for (std::size_t i = 0; i < c.frames.size(); ++i)
        ASSERT_LT((tangent(c.frames[i]) - (c.points[i + 1] - c.points[i]).normalized()).norm(),
                  1e-9);
      // (its share of tau, the joint's length over L; tau unwrapped from t = 0 stays within
      // 3 pi here): of the order of an edge over the length, not of a radian.
      EXPECT_LE(std::abs(seamRoll(c)),
                3 * M_PI * maxEdge(c.points) / polylineLength(c.points) + 1e-9)
          << t;
    }
  }
}

// The closure commutes with rigid motions (the paper's rigid invariance survives).
TEST(Closure, RigidInvariance) {
  const std::vector<Vec3> a = ringCurve(1.5, 60), b = trefoilCurve(1.8, 60);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const Vec3 T(0.3, -2, 5);
  auto moved = [&](const std::vector<Vec3>& p) {
    std::vector<Vec3> out;
    for (const Vec3& q : p)
      out.push_back(R * q + T);
    return out;
  };
  const Blender plain({a, {}}, {b, {}}, closedQ()),
      rigid({moved(a), {}}, {moved(b), {}}, closedQ());
  for (double t : {0.25, 0.5, 0.8}) {
    const Curve c = plain.evaluate(t), m = rigid.evaluate(t);
    for (std::size_t i = 0; i < c.points.size(); ++i)
      EXPECT_LT((R * c.points[i] + T - m.points[i]).norm(), 1e-9);
    for (std::size_t i = 0; i < c.frames.size(); ++i)
      EXPECT_LT((R * c.frames[i].toRotationMatrix() - m.frames[i].toRotationMatrix()).norm(), 1e-9);
  }
}

// Frames move continuously in t: the seam roll is taken near the keys' rolls interpolated,
// so it does not jump by 2 pi between frames of an animation.
TEST(Closure, FramesAreContinuousInTime) {
  const std::vector<Vec3> a = ringCurve(2.0, 90), b = trefoilCurve(2.0, 90);
  BlendOptions open = closedQ();
  open.closed = false;
  const Blender blend({a, {}}, {b, {}}, closedQ()), plain({a, {}}, {b, {}}, open);
  Curve prev = blend.evaluate(0.0), prevOpen = plain.evaluate(0.0);
  for (int k = 1; k <= 200; ++k) {
    const Curve c = blend.evaluate(k / 200.0), u = plain.evaluate(k / 200.0);
    double worst = 0, worstOpen = 0;
    for (std::size_t i = 0; i < c.frames.size(); ++i) {
      worst = std::max(worst, c.frames[i].angularDistance(prev.frames[i]));
      worstOpen = std::max(worstOpen, u.frames[i].angularDistance(prevOpen.frames[i]));
    }
    // No jump: a branch change of the seam roll would turn frames by up to pi in one step.
    // (The closed frames do roll faster than the open ones mid-way, up to 0.2 a step where
    // the open blend turns 0.03: the loop's holonomy, i.e. its writhe, changes from the
    // ring's 0 to the trefoil's, and the closure spreads that roll along the loop.)
    EXPECT_LT(worst, std::max(0.3, 3 * worstOpen)) << "t = " << k / 200.0;
    prev = c;
    prevOpen = u;
  }
}

// Keys must both be closed; a timeline resamples closed keys into closed keys and closes
// every frame, linear and smooth.
TEST(Closure, TimelinesAndErrors) {
  const std::vector<Vec3> ring = ringCurve(2.0, 40), knot = trefoilCurve(2.0, 77);
  EXPECT_THROW(Blender({ring, {}}, {arcCurve(2, 3, 41), {}}, closedQ()), InvalidArgument);
  for (auto interp : {TimelineOptions::Interp::Linear, TimelineOptions::Interp::Smooth}) {
    TimelineOptions o;
    o.blend.closed = true;
    o.samples = 64;
    o.interp = interp;
    const Timeline tl({{ring, {}}, {knot, {}}, {ringCurve(1.0, 50), {}}}, {1, 10, 20}, o);
    for (double f : {1.0, 4.5, 10.0, 13.0, 20.0}) {
      const Curve c = tl.evaluate(f);
      EXPECT_EQ(c.points.size(), 64u);
      EXPECT_TRUE(isClosed(c.points)) << f;
    }
  }
  TimelineOptions o;
  o.blend.closed = true;
  EXPECT_THROW(Timeline({{ring, {}}, {lineCurve(Vec3(0, 0, 0), Vec3(1, 0, 0), 41), {}}}, {1, 2}, o),
               InvalidArgument);
  // closeLoop alone: an open curve whose end misses its start by E is closed, its length
  // changed by at most |E|.
  Curve c{arcCurve(1.0, 2 * M_PI - 0.3, 50), {}};
  const double L = polylineLength(c.points);
  const Closure done = closeLoop(c);
  EXPECT_TRUE(isClosed(c.points));
  EXPECT_NEAR(done.gap, 2 * std::sin(0.15), 1e-12);
  EXPECT_LE(std::abs(polylineLength(c.points) - L), done.gap);
}
