// Blend shapes in intrinsic space (morph/mix.h): the paper's claims for two keys, generalised
// to K keys with weights, over random curves.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "fixtures.h"
#include "skelmorph/morph/blend.h"
#include "skelmorph/morph/error.h"
#include "skelmorph/morph/intrinsic.h"
#include "skelmorph/morph/mix.h"
#include "skelmorph/morph/rotation.h"

using namespace skelmorph;
using morph::Vec3;

namespace {

std::vector<morph::Key> randomKeys(std::mt19937& rng, int K, int n) {
  std::vector<morph::Key> keys;
  for (int k = 0; k < K; ++k)
    keys.push_back({fixtures::randomCurve(rng, n, 0.8), {}});
  return keys;
}

std::vector<double> randomWeights(std::mt19937& rng, int K, double spread = 1.0) {
  std::uniform_real_distribution<double> u(-0.3 * spread, 1.0);
  std::vector<double> w(K);
  for (double& x : w)
    x = u(rng);
  const double sum = std::accumulate(w.begin(), w.end(), 0.0);
  for (double& x : w)
    x += (1 - sum) / K;
  return w;
}

morph::BlendOptions withMethod(morph::Method m) {
  morph::BlendOptions o;
  o.method = m;
  return o;
}

}  // namespace

TEST(Mix, OneHotWeightsGiveThatKey) {
  std::mt19937 rng(11);
  for (morph::Method method : {morph::Method::Q, morph::Method::A})
    for (int trial = 0; trial < 5; ++trial) {
      const auto keys = randomKeys(rng, 4, 30);
      const morph::Mixer mix(keys, withMethod(method));
      for (std::size_t k = 0; k < keys.size(); ++k) {
        std::vector<double> w(keys.size(), 0.0);
        w[k] = 1;
        const double L = morph::polylineLength(keys[k].points);
        EXPECT_LT(fixtures::maxDistance(mix.evaluate(w).points, keys[k].points), 1e-12 * L)
            << "key " << k;
      }
    }
}

TEST(Mix, TwoKeysAreThePapersBlend) {
  std::mt19937 rng(12);
  for (morph::Method method : {morph::Method::Q, morph::Method::A})
    for (morph::TwistMode twist : {morph::TwistMode::Separate, morph::TwistMode::Global})
      for (morph::Roll roll : {morph::Roll::Frenet, morph::Roll::Minimal})
        for (int trial = 0; trial < 4; ++trial) {
          auto keys = randomKeys(rng, 2, 40);
          keys[1].twist = morph::ScalarField{{0, 1}, {0.2, 1.3}};
          morph::BlendOptions o = withMethod(method);
          o.twistMode = twist;
          o.roll = roll;
          const morph::Blender blender(keys[0], keys[1], o);
          const morph::Mixer mix(keys, o);
          const double L = std::max(morph::polylineLength(keys[0].points),
                                    morph::polylineLength(keys[1].points));
          for (double t : {0.0, 0.17, 0.5, 0.83, 1.0}) {
            const morph::Curve a = blender.evaluate(t), b = mix.evaluate({1 - t, t});
            EXPECT_LT(fixtures::maxDistance(a.points, b.points), 1e-12 * L) << "t " << t;
            double frames = 0;
            for (std::size_t i = 0; i < a.frames.size(); ++i)
              frames = std::max(frames, a.frames[i].angularDistance(b.frames[i]));
            EXPECT_LT(frames, 1e-12) << "t " << t;
          }
        }
}

TEST(Mix, DoesNotDependOnTheOrderOfTheKeys) {
  std::mt19937 rng(13);
  for (morph::Method method : {morph::Method::Q, morph::Method::A})
    for (int trial = 0; trial < 5; ++trial) {
      auto keys = randomKeys(rng, 4, 25);
      const std::vector<double> w = randomWeights(rng, 4);
      const morph::Curve a = morph::Mixer(keys, withMethod(method)).evaluate(w);
      std::vector<int> order{2, 0, 3, 1};
      std::vector<morph::Key> permuted;
      std::vector<double> pw;
      for (int k : order) {
        permuted.push_back(keys[k]);
        pw.push_back(w[k]);
      }
      const morph::Curve b = morph::Mixer(permuted, withMethod(method)).evaluate(pw);
      EXPECT_LT(fixtures::maxDistance(a.points, b.points), 1e-12 * morph::polylineLength(a.points));
    }
}

TEST(Mix, EdgeLengthsAndMethodAsAnglesAreTheWeightedSums) {
  std::mt19937 rng(14);
  for (int trial = 0; trial < 6; ++trial) {
    const auto keys = randomKeys(rng, 3, 30);
    const std::vector<double> w = randomWeights(rng, 3, 0.5);
    for (morph::Method method : {morph::Method::Q, morph::Method::A}) {
      const morph::Curve c = morph::Mixer(keys, withMethod(method)).evaluate(w);
      const std::vector<double> got = morph::edgeLengths(c.points);
      double worst = 0, total = 0, expectedTotal = 0;
      for (std::size_t i = 0; i < got.size(); ++i) {
        double expected = 0;
        for (std::size_t k = 0; k < keys.size(); ++k)
          expected += w[k] * morph::edgeLengths(keys[k].points)[i];
        worst = std::max(worst, std::abs(got[i] - expected) / expected);
        total += got[i];
        expectedTotal += expected;
      }
      EXPECT_LT(worst, 1e-12);
      EXPECT_NEAR(total, expectedTotal, 1e-12 * expectedTotal);
      if (method != morph::Method::A) continue;
      // The turning angles are the weighted sums of the keys' (all within [0, pi] here).
      const std::vector<double> alpha = morph::turningAngles(c.points);
      double worstAngle = 0;
      for (std::size_t i = 0; i < alpha.size(); ++i) {
        double expected = 0;
        for (std::size_t k = 0; k < keys.size(); ++k)
          expected += w[k] * morph::turningAngles(keys[k].points)[i];
        if (expected > 0 && expected < M_PI)
          worstAngle = std::max(worstAngle, std::abs(alpha[i] - expected));
      }
      EXPECT_LT(worstAngle, 1e-9);
    }
  }
}

// Paper section 4: the in-between does not depend on where the keys sit, only on their
// shapes and their common placement: one rigid motion of every key moves the mix alike.
TEST(Mix, RigidMotionsOfTheKeysMoveTheMixAlike) {
  std::mt19937 rng(15);
  for (morph::Method method : {morph::Method::Q, morph::Method::A})
    for (int trial = 0; trial < 5; ++trial) {
      auto keys = randomKeys(rng, 3, 30);
      const std::vector<double> w = randomWeights(rng, 3);
      const morph::Curve a = morph::Mixer(keys, withMethod(method)).evaluate(w);
      const fixtures::Rigid g = fixtures::randomRigid(rng);
      for (morph::Key& k : keys)
        k.points = g.apply(k.points);
      const morph::Curve b = morph::Mixer(keys, withMethod(method)).evaluate(w);
      EXPECT_LT(fixtures::maxDistance(g.apply(a.points), b.points),
                1e-9 * (1 + morph::polylineLength(a.points)));
    }
}

TEST(Mix, ExtrapolatesAndRefusesAnEdgeOfZeroLength) {
  const std::vector<Vec3> straight = fixtures::straight(20), arc = fixtures::planarArc(20);
  const morph::Mixer mix({{straight, {}}, {arc, {}}});
  // 1.5 of the arc: it bends further than the arc, lengths extrapolated linearly.
  const morph::Curve c = mix.evaluate({-0.5, 1.5});
  const auto turns = morph::turningAngles(c.points), arcTurns = morph::turningAngles(arc);
  const double turn = std::accumulate(turns.begin(), turns.end(), 0.0);
  EXPECT_GT(turn, 1.4 * std::accumulate(arcTurns.begin(), arcTurns.end(), 0.0));
  // Keys of lengths 1 and 3 per edge: weights (2.5, -1.5) give 2.5 - 4.5 = -2 per edge.
  std::vector<Vec3> longer = straight;
  for (Vec3& p : longer)
    p *= 3;
  const morph::Mixer scaled({{straight, {}}, {longer, {}}});
  try {
    scaled.evaluate({2.5, -1.5});
    FAIL() << "a negative edge length was accepted";
  } catch (const morph::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("edge 0"), std::string::npos) << e.what();
  }
  EXPECT_THROW(mix.evaluate({0.5, 0.6}), morph::InvalidArgument);  // sum 1.1
  EXPECT_THROW(mix.evaluate({1.0}), morph::InvalidArgument);       // one weight for two keys
  EXPECT_THROW(mix.evaluate({NAN, 1.0}), morph::InvalidArgument);
}

// Keys of one edge (two points, as `samples = 2` makes them) have no joint: weight fields
// along them (masks, relative blend shapes) mix their lengths alone. The fields' sampling
// pointed past an empty joint row (UBSan in the fuzzed scene parser, a blend-shapes scene of
// samples 2).
TEST(Mix, KeysOfOneEdgeMixTheirLengthsUnderWeightFields) {
  const std::vector<Vec3> one{Vec3(0, 0, 0), Vec3(1, 0, 0)}, three{Vec3(0, 0, 0), Vec3(3, 0, 0)};
  const morph::Mixer mix({{one, {}}, {three, {}}});
  morph::Curve c;
  mix.evaluate({morph::ScalarField::constant(0.5), morph::ScalarField::constant(0.5)}, c);
  ASSERT_EQ(c.points.size(), 2u);
  EXPECT_LT((c.points[1] - Vec3(2, 0, 0)).norm(), 1e-12);
  mix.evaluateRelative({morph::ScalarField::constant(0.25)}, c);  // 0.75 of 1, 0.25 of 3
  ASSERT_EQ(c.points.size(), 2u);
  EXPECT_LT((c.points[0] - Vec3(0, 0, 0)).norm(), 1e-12);
  EXPECT_LT((c.points[1] - Vec3(1.5, 0, 0)).norm(), 1e-12);
}

// The sum check says what the sum is. A sum of 1.00000001 is not "1.000000";
// weights whose sum overflows, or so large that 1 is lost beside them (3.4e38 and 1 - 3.4e38
// sum to 0 in doubles), are named as such; a sum within 1e-9 of 1 is accepted.
TEST(Mix, TheSumCheckSaysWhatTheSumIs) {
  const morph::Mixer mix({{fixtures::straight(20), {}}, {fixtures::planarArc(20), {}}});
  const auto message = [&](std::vector<double> w) {
    try {
      mix.evaluate(w);
    } catch (const morph::InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string near = message({0.50000001, 0.5});
  EXPECT_NE(near.find("sum to 1.00000001"), std::string::npos) << near;
  const std::string lost = message({1 - 3.4e38, 3.4e38});
  EXPECT_NE(lost.find("sum to 0;"), std::string::npos) << lost;
  EXPECT_NE(lost.find("weights as large as 3.4e+38 cannot sum to 1"), std::string::npos) << lost;
  const std::string over = message({1.7e308, 1.7e308});
  EXPECT_NE(over.find("past the largest double"), std::string::npos) << over;
  EXPECT_EQ(over.find("inf"), std::string::npos) << over;
  EXPECT_EQ(message({0.3, 0.7 + 5e-10}), "accepted");
  const std::string off = message({0.3, 0.7 + 2e-9});
  EXPECT_NE(off.find("sum to 1.000000002"), std::string::npos) << off;
}

// A mask: the second key acts on the second half of the curve only (weights as fields along
// the normalised arc length). The first half is the first key's; the second half bends.
TEST(Mix, AMaskedTargetActsOnItsPartOnly) {
  const std::vector<Vec3> straight = fixtures::straight(41), arc = fixtures::planarArc(41);
  const morph::Mixer mix({{straight, {}}, {arc, {}}});
  const morph::ScalarField base{{0, 0.5, 0.55, 1}, {1, 1, 0, 0}};
  const morph::ScalarField target{{0, 0.5, 0.55, 1}, {0, 0, 1, 1}};
  morph::Curve c;
  mix.evaluate(std::vector<morph::ScalarField>{base, target}, c);
  for (int i = 0; i <= 20; ++i)
    EXPECT_LT((c.points[i] - straight[i]).norm(), 1e-12) << "point " << i;
  const auto turns = morph::turningAngles(c.points), arcTurns = morph::turningAngles(arc);
  for (std::size_t i = 23; i < turns.size(); ++i)
    EXPECT_NEAR(turns[i], arcTurns[i], 1e-9) << "joint " << i;
  const morph::ScalarField half{{0, 1}, {0.5, 0.5}};
  EXPECT_THROW(mix.evaluate(std::vector<morph::ScalarField>{half, target}, c),
               morph::InvalidArgument);  // sums to 1.5 on the second half
}

TEST(Mix, RefusesWhatItCannotMix) {
  EXPECT_THROW(morph::Mixer({}), morph::InvalidArgument);
  EXPECT_THROW(morph::Mixer({{fixtures::straight(10), {}}, {fixtures::straight(12), {}}}),
               morph::InvalidArgument);
  try {
    morph::Mixer({{fixtures::straight(10), {}}, {{Vec3(0, 0, 0), Vec3(0, 0, 0)}, {}}});
    FAIL();
  } catch (const morph::InvalidCurve& e) {
    EXPECT_NE(std::string(e.what()).find("key 1"), std::string::npos) << e.what();
  }
  const morph::Mixer single({{fixtures::helix(15), {}}});
  EXPECT_LT(fixtures::maxDistance(single.evaluate({1.0}).points, fixtures::helix(15)), 1e-12);
}

// Extrapolating weights can turn a joint by more than pi (two keys never do): method A then
// still builds each progression by eq. 10 from the weighted angles. Weights (3, -2) on turns of
// 2.6 and 0.3 rad turn by 7.2, where the blend kernel's sine polynomial (fitted for turns up to
// pi) would miss by 7e-6 L; against the chain rebuilt here from the keys' encoded angles,
// weighted, by swingQuat (the library's sines), within 1e-12 L.
TEST(Mix, MethodAExtrapolatesTurnsBeyondPi) {
  std::vector<Vec3> a, b;
  for (int i = 0; i < 21; ++i) {
    a.push_back(Vec3(std::cos(2.6 * i), std::sin(2.6 * i), 0.3 * i));  // turns of about 2.6
    b.push_back(Vec3(std::cos(0.3 * i), std::sin(0.3 * i), 0.3 * i));  // about 0.3
  }
  const std::vector<double> w = {3.0, -2.0};
  const morph::Curve c = morph::Mixer({{a, {}}, {b, {}}}, withMethod(morph::Method::A)).evaluate(w);
  const morph::Intrinsic ea = morph::encode(a), eb = morph::encode(b);
  morph::Intrinsic want = ea;
  double widest = 0;
  for (std::size_t i = 0; i < ea.length.size(); ++i)
    want.length[i] = w[0] * ea.length[i] + w[1] * eb.length[i];
  for (std::size_t j = 0; j < ea.q.size(); ++j) {
    const double alpha = w[0] * ea.alpha[j] + w[1] * eb.alpha[j];
    const double theta = w[0] * ea.theta[j] + w[1] * eb.theta[j];
    const double phi = w[0] * ea.phi[j] + w[1] * eb.phi[j];
    widest = std::max(widest, alpha);
    want.q[j] = morph::swingQuat(alpha, theta) * morph::rotX(phi);
  }
  ASSERT_GT(widest, 2 * M_PI);  // the case this test is for (7.2 rad)
  want.P0 = c.points[0];        // the first point and frame are the mix's (tested elsewhere)
  want.R0 = c.frames[0];
  const std::vector<Vec3> p = morph::reconstruct(want, false).points;
  const double L = morph::polylineLength(p);
  EXPECT_LT(fixtures::maxDistance(c.points, p), 1e-12 * L)
      << fixtures::maxDistance(c.points, p) / L;
}
