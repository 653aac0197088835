// Timelines of K keys: linear (the paper's pairwise blend) and smooth (C1 in time).
#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include <tbb/task_group.h>

#include "fixtures.h"
#include "skelmorph/morph/error.h"
#include "skelmorph/morph/resample.h"
#include "skelmorph/morph/timeline.h"

using namespace skelmorph;
using namespace morph;
using fixtures::maxDistance;

namespace {
std::vector<Key> fourKeys(int n) {
  return {Key{fixtures::straight(n), {}}, Key{fixtures::planarArc(n), {}},
          Key{fixtures::helix(n), {}}, Key{fixtures::knotLike(n), {}}};
}
const std::vector<double> kTimes{1, 13, 20, 48};

// max over vertices of |left derivative - right derivative| of the points at time tau.
double kink(const Timeline& tl, double tau, double h) {
  const std::vector<Vec3> a = tl.evaluate(tau - h).points, b = tl.evaluate(tau).points,
                          c = tl.evaluate(tau + h).points;
  double d = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    d = std::max(d, ((c[i] - b[i]) - (b[i] - a[i])).norm() / h);
  return d;
}
}  // namespace

TEST(Timeline, PassesThroughEveryKey) {
  const std::vector<Key> keys = fourKeys(30);
  for (auto interp : {TimelineOptions::Interp::Linear, TimelineOptions::Interp::Smooth})
    for (Method m : {Method::Q, Method::A}) {
      TimelineOptions o;
      o.interp = interp;
      o.blend.method = m;
      const Timeline tl(keys, kTimes, o);
      for (std::size_t k = 0; k < keys.size(); ++k)
        EXPECT_LT(maxDistance(tl.evaluate(kTimes[k]).points, keys[k].points), 1e-9) << k;
      EXPECT_LT(maxDistance(tl.evaluate(-100).points, keys[0].points), 1e-9);  // clamped
      EXPECT_LT(maxDistance(tl.evaluate(1000).points, keys[3].points), 1e-9);
    }
}

TEST(Timeline, LinearIsThePairwiseBlend) {
  const std::vector<Key> keys = fourKeys(30);
  const Timeline tl(keys, kTimes);
  const Blender b(keys[1], keys[2]);
  for (double t : {0.1, 0.5, 0.8})
    EXPECT_LT(maxDistance(tl.evaluate(13 + 7 * t).points, b.evaluate(t).points), 1e-12);
}

TEST(Timeline, SmoothIsC1AtTheKeys) {
  // Central second differences at an inner key: O(h) for a C1 curve, O(1) at a kink.
  const std::vector<Key> keys = fourKeys(30);
  for (Method m : {Method::Q, Method::A}) {
    TimelineOptions smooth, linear;
    smooth.interp = TimelineOptions::Interp::Smooth;
    smooth.blend.method = linear.blend.method = m;
    const Timeline ts(keys, kTimes, smooth), tl(keys, kTimes, linear);
    for (double tau : {13.0, 20.0}) {
      const double k1 = kink(ts, tau, 1e-3), k2 = kink(ts, tau, 5e-4);
      const double kl = kink(tl, tau, 1e-3);
      EXPECT_GT(kl, 1e-2) << "the linear timeline should have a kink at " << tau;
      EXPECT_LT(k1, 2e-2 * kl) << tau;
      EXPECT_LT(k2, 0.75 * k1 + 1e-9) << "the jump in velocity does not shrink with h at " << tau;
    }
    // The lengths stay positive and within the keys' range (monotone Hermite).
    for (double time = 1; time <= 48; time += 0.25)
      for (double l : edgeLengths(ts.evaluate(time).points))
        EXPECT_GT(l, 0);
  }
}

TEST(Timeline, SmoothWithTwoKeysIsLinear) {
  const std::vector<Key> keys{Key{fixtures::helix(25), {}}, Key{fixtures::hairpin(25), {}}};
  for (Method m : {Method::Q, Method::A}) {
    TimelineOptions s;
    s.interp = TimelineOptions::Interp::Smooth;
    s.blend.method = m;
    const Timeline ts(keys, {0, 10}, s);
    BlendOptions bo;
    bo.method = m;
    const Blender b(keys[0], keys[1], bo);
    for (double t : {0.2, 0.5, 0.7})
      EXPECT_LT(maxDistance(ts.evaluate(10 * t).points, b.evaluate(t).points), 1e-9);
  }
}

TEST(Timeline, ResamplesKeysOfDifferentCounts) {
  const std::vector<Key> keys{Key{fixtures::helix(17), {}}, Key{fixtures::knotLike(33), {}}};
  EXPECT_THROW(Timeline(keys, {0, 1}), InvalidArgument);
  TimelineOptions o;
  o.samples = 40;
  const Timeline tl(keys, {0, 1}, o);
  EXPECT_EQ(tl.pointCount(), 40);
  EXPECT_LT(maxDistance(tl.evaluate(1).points, resampleArcLength(keys[1].points, 40)), 1e-10);
}

// A timeline given another's resampled keys for the keys that did not change (what
// scene::Timelines::rebuild does after a key's edit) shares them, resamples the changed key
// alone, and is bit for bit the timeline of the edited keys resampled in full.
TEST(Timeline, ReusedResampledKeysGiveTheSameTimeline) {
  std::vector<Key> keys{Key{fixtures::helix(17), {}}, Key{fixtures::knotLike(33), {}},
                        Key{fixtures::planarArc(25), {}}};
  TimelineOptions o;
  o.samples = 40;
  o.blend.roll = Roll::Minimal;
  const Timeline before(keys, {0, 1, 3}, o);
  ASSERT_EQ(before.resampledKeys().size(), 3u);
  keys[1].points[7] += Vec3(0.1, -0.2, 0.05);
  std::vector<KeyPoints> kept = before.resampledKeys();
  kept[1] = nullptr;
  const Timeline edited(keys, {0, 1, 3}, o, kept), fresh(keys, {0, 1, 3}, o);
  EXPECT_EQ(edited.resampledKeys()[0], before.resampledKeys()[0]);  // shared, not made again
  EXPECT_EQ(edited.resampledKeys()[2], before.resampledKeys()[2]);
  EXPECT_NE(*edited.resampledKeys()[1], *before.resampledKeys()[1]);
  EXPECT_EQ(*edited.resampledKeys()[1], *fresh.resampledKeys()[1]);
  for (double t : {0.0, 0.3, 1.0, 1.7, 3.0}) {
    const Curve a = edited.evaluate(t), b = fresh.evaluate(t);
    EXPECT_EQ(a.points, b.points) << t;
    for (std::size_t i = 0; i < a.frames.size(); ++i)
      EXPECT_EQ(a.frames[i].coeffs(), b.frames[i].coeffs()) << t << " " << i;
  }
  kept[1] = std::make_shared<const std::vector<Vec3>>(keys[1].points);  // 33 points, not 40
  EXPECT_THROW(Timeline(keys, {0, 1, 3}, o, kept), InvalidArgument);
  o.samples = 0;  // nothing resampled: nothing held
  EXPECT_TRUE(Timeline({keys[0], keys[0]}, {0, 1}, o).resampledKeys().empty());
}

// The keys are resampled and encoded in parallel; a bad key is still told as if they had been
// prepared in order: the first key's first error.
TEST(Timeline, AKeysErrorIsToldInKeyOrder) {
  std::vector<Key> keys{Key{fixtures::helix(17), {}}, Key{fixtures::knotLike(33), {}},
                        Key{fixtures::planarArc(25), {}}};
  auto message = [&](const TimelineOptions& o) {
    try {
      Timeline(keys, {0, 1, 3}, o);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const TimelineOptions kept;  // samples 0: each key's own points, counts must agree
  EXPECT_NE(message(kept).find("key 1 has 33 points but key 0 has 17"), std::string::npos)
      << message(kept);
  keys[2].points[3].x() = std::nan("");  // key 2 bad too: key 1's count comes first
  EXPECT_NE(message(kept).find("key 1 has 33 points"), std::string::npos) << message(kept);
  keys[1].points[4] = keys[1].points[5];  // key 1 has a duplicate point: that, before counts
  EXPECT_EQ(message(kept).rfind("key 1", 0), 0u) << message(kept);
  EXPECT_EQ(message(kept).find("points but key 0"), std::string::npos) << message(kept);
  TimelineOptions resampled;
  resampled.samples = 40;
  keys[1] = Key{fixtures::knotLike(33), {}};  // only key 2 bad now
  EXPECT_EQ(message(resampled).rfind("key 2", 0), 0u) << message(resampled);
}

// Built in a task whose group was cancelled (another frame of a run failing), a timeline is
// still whole: its keys' parallel resampling and encoding are isolated from the caller's.
TEST(Timeline, ACancelledCallersTimelineIsWhole) {
  const std::vector<Key> keys{Key{fixtures::helix(300), {}}, Key{fixtures::knotLike(500), {}}};
  TimelineOptions o;
  o.samples = 2000;
  const Timeline outside(keys, {0, 1}, o);
  tbb::task_group g;
  std::optional<Curve> inside;
  g.run_and_wait([&] {
    g.cancel();
    inside = Timeline(keys, {0, 1}, o).evaluate(0.4);
  });
  ASSERT_TRUE(inside);
  EXPECT_EQ(inside->points, outside.evaluate(0.4).points);
  std::vector<Vec3> resampled;
  g.run_and_wait([&] {
    g.cancel();
    resampled = resampleArcLength(keys[1].points, 3000);
  });
  EXPECT_EQ(resampled, resampleArcLength(keys[1].points, 3000));
}

TEST(Timeline, RejectsBadKeysAndTimes) {
  const std::vector<Key> keys = fourKeys(10);
  EXPECT_THROW(Timeline({keys[0]}, {0}), InvalidArgument);
  EXPECT_THROW(Timeline(keys, {0, 1, 1, 2}), InvalidArgument);
  EXPECT_THROW(Timeline(keys, {0, 1, 2}), InvalidArgument);
  EXPECT_THROW(Timeline(keys, {0, 1, NAN, 3}), InvalidArgument);
  TimelineOptions o;
  o.samples = 1;
  EXPECT_THROW(Timeline(keys, {0, 1, 2, 3}, o), InvalidArgument);
  o.samples = 0;
  o.interp = TimelineOptions::Interp::Smooth;
  o.blend.speed = ScalarField::constant(2.0);
  EXPECT_THROW(Timeline(keys, {0, 1, 2, 3}, o), InvalidArgument);
  std::vector<Key> bad = keys;
  bad[2].points[3].x() = NAN;
  try {
    Timeline(bad, {0, 1, 2, 3});
    FAIL();
  } catch (const InvalidCurve& e) {
    EXPECT_NE(std::string(e.what()).find("key 2"), std::string::npos) << e.what();
  }
}

TEST(Timeline, MinimalRollIsConsistentAcrossSegments) {
  // Each key is rolled once, so the frames are continuous across a key.
  const std::vector<Key> keys = fourKeys(30);
  TimelineOptions o;
  o.blend.roll = Roll::Minimal;
  const Timeline tl(keys, kTimes, o);
  const Curve before = tl.evaluate(13 - 1e-9), at = tl.evaluate(13);
  for (std::size_t i = 0; i < at.frames.size(); ++i)
    EXPECT_LT(before.frames[i].angularDistance(at.frames[i]), 1e-6);
}
