// Scene files: errors with positions, and every scene of scenes/ against what the paper
// says of its figure.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>

#include "fixtures.h"
#include "skelmorph/morph/curve.h"
#include "skelmorph/morph/resample.h"
#include "skelmorph/morph/shapes.h"
#include "skelmorph/scene/clearance.h"
#include "skelmorph/scene/evaluate.h"
#include "skelmorph/scene/outputs.h"
#include "skelmorph/scene/preview.h"
#include "skelmorph/scene/scene.h"
#include "skelmorph/skin/tube.h"

using namespace skelmorph;

using morph::Vec3;
using scene::SceneError;

namespace {

std::string sceneFile(const std::string& name) {
  return std::string(SKELMORPH_SCENES) + "/" + name;
}

// The message of the SceneError that parsing `text` throws ("" when it parses).
std::string errorOf(const std::string& text) {
  try {
    scene::parse(text, "s.toml", ".");
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

const char* kMinimal = R"(version = 1
[[skeleton]]
name = "a"
  [[skeleton.key]]
  frame = 1
  line = { from = [0, 0, 0], to = [1, 0, 0] }
  [[skeleton.key]]
  frame = 5
  arc = { radius = 1, angle = 2 }
)";

}  // namespace

TEST(Scene, ErrorsNameLineColumnAndWhat) {
  struct Case {
    std::string text, says;
  };
  const std::string key1 = "[[skeleton]]\nname = \"a\"\n  [[skeleton.key]]\n  frame = 1\n";
  for (const Case& c : std::vector<Case>{
           {"version = 1\nfoo = 3\n", "s.toml:2:1: unknown key 'foo' in the scene"},
           {"version = 1\n[timeline]\nfsp = 24\n",
            "s.toml:3:1: unknown key 'fsp' in [timeline] (did you mean 'fps'?)"},
           {"version = 1\n[timeline]\nfps = -2\n", "s.toml:3:7: fps is -2; expected > 0"},
           {"version = 1\n[timeline]\nframes = [9, 3]\n",
            "s.toml:3:10: frames: the last frame is before the first"},
           {"version = 2\n", "s.toml:1:11: version 2 is not supported"},
           {"version = 1\n[timeline]\nfps = 30\n",
            "s.toml:1:1: the scene defines no [[skeleton]]; there is nothing to animate"},
           {"[timeline]\n", "needs 'version'"},
           {"version = 1\n[output\n", "s.toml:2:"},
           {"version = 1\n" + key1 + "  line = { from = [0, 0], to = [1, 0, 0] }\n",
            "s.toml:6:19: skeleton 'a' key 0 line from must be [x, y, z]"},
           {"version = 1\n" + key1 + "  circle = 3\n", "s.toml:6:3: unknown key 'circle'"},
           {"version = 1\n" + key1 + "  arc = { radius = 0, angle = 1 }\n",
            "skeleton 'a' key 0 arc radius is 0; expected > 0"},
           {"version = 1\n" + key1 + "  points = [[0, 0, 0], [0, 0, 0]]\n", "coincide"},
           {"version = 1\n" + key1 + "  file = \"no/such.xyz\"\n",
            "s.toml:6:10: ./no/such.xyz: no such file"},
           {"version = 1\n" + key1 +
                "  line = { from = [0, 0, 0], to = [1, 0, 0] }\n  arc = { radius = 1, angle = 1 "
                "}\n",
            "has both 'line' and 'arc'"},
           {std::string(kMinimal) + "[[tube]]\nname = \"t\"\nskeleton = \"b\"\nradius = 1\n",
            "s.toml:12:12: tube 't' skeleton names skeleton 'b', which the scene does not define"},
           {std::string(kMinimal) + "[[tube]]\nname = \"a\"\nskeleton = \"a\"\nradius = 1\n",
            "s.toml:11:8: name 'a' is used twice"},
           {std::string(kMinimal) + "[[tube]]\nname = \"t\"\nskeleton = \"a\"\nradius = -1\n",
            "tube 't' radius is -1; expected > 0"},
           {std::string(kMinimal) +
                "[[convolution]]\nname = \"c\"\nskeletons = [\"a\"]\nradius = 0.1\nvoxel = 0\n",
            "convolution 'c' voxel is 0; expected > 0"},
           {std::string(kMinimal) +
                "  [[skeleton.key]]\n  frame = 3\n  line = { from = [0, 0, 0], to = [1, 0, 0] }\n",
            "key frames must increase"},
       }) {
    EXPECT_NE(errorOf(c.text).find(c.says), std::string::npos)
        << "scene:\n"
        << c.text << "\nmessage: " << errorOf(c.text) << "\nexpected: " << c.says;
  }
  EXPECT_EQ(errorOf(kMinimal), "");
  EXPECT_THROW(scene::load("/no/such/scene.toml"), SceneError);
}

// Every prefix of a real scene (a file cut short by a full disk or a failed copy) and bytes
// that are no text at all: the scene parses, or SceneError names s.toml:line:column.
TEST(Scene, TruncatedAndBinaryScenesFailWithAPosition) {
  std::ifstream in(sceneFile("creature.toml"));
  const std::string full((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(full.size(), 1000u);
  std::size_t refused = 0;
  for (std::size_t cut = 0; cut < full.size(); cut += 7) {
    const std::string e = errorOf(full.substr(0, cut));
    if (e.empty()) continue;
    ++refused;
    unsigned line = 0, column = 0;
    EXPECT_EQ(std::sscanf(e.c_str(), "s.toml:%u:%u: ", &line, &column), 2) << e;
    EXPECT_GE(line, 1u) << e;
  }
  EXPECT_GT(refused, full.size() / 7 / 2);  // most cuts break it
  std::string binary(4096, '\0');
  for (std::size_t i = 0; i < binary.size(); ++i)
    binary[i] = static_cast<char>((i * 2654435761u) >> 13);
  for (const std::string& b : {binary, std::string("version = 1\n") + binary}) {
    const std::string e = errorOf(b);
    EXPECT_EQ(e.rfind("s.toml:", 0), 0u) << e;
  }
}

TEST(Scene, DifferentCountsNeedSamples) {
  const std::string text =
      "version = 1\n[[skeleton]]\nname = \"a\"\n  [[skeleton.key]]\n  frame = 1\n"
      "  line = { from = [0, 0, 0], to = [1, 0, 0], samples = 10 }\n"
      "  [[skeleton.key]]\n  frame = 2\n  line = { from = [0, 0, 0], to = [1, 0, 0], samples = 12 "
      "}\n";
  EXPECT_NE(errorOf(text).find("s.toml:7:3: skeleton 'a' key 1 has 12 points, key 0 has 10"),
            std::string::npos)
      << errorOf(text);
  const std::string fixed =
      std::string(text).insert(text.find("  [[skeleton.key]]"), "samples = 20\n");
  EXPECT_EQ(errorOf(fixed), "");
}

TEST(Scene, KeyPointLimitRefusesBeforeMakingTheCurve) {
  const std::string text =
      "version = 1\n[[skeleton]]\nname = \"a\"\n  [[skeleton.key]]\n  frame = 1\n"
      "  line = { from = [0, 0, 0], to = [1, 0, 0], samples = 60 }\n"
      "  [[skeleton.key]]\n  frame = 2\n  line = { from = [0, 0, 0], to = [2, 0, 0], samples = 60 "
      "}\n";
  scene::Limits small;
  small.keyPoints = 100;
  try {
    scene::parse(text, "s.toml", ".", small);
    FAIL() << "accepted 120 key points with a limit of 100";
  } catch (const scene::SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("s.toml:9:56: skeleton 'a' key 1 line brings the scene's "
                                         "keys to 120 points; the largest scene accepted has 100"),
              std::string::npos)
        << e.what();
  }
  small.keyPoints = 120;
  EXPECT_EQ(scene::parse(text, "s.toml", ".", small).skeletons[0].keys.size(), 2u);
  // Resampling counts too: samples = 30 on the skeleton adds 30 a key.
  const std::string resampled =
      std::string(text).insert(text.find("  [[skeleton.key]]"), "samples = 30\n");
  EXPECT_THROW(scene::parse(resampled, "s.toml", ".", small), scene::SceneError);
  EXPECT_GT(scene::Limits().keyPoints, 2 * static_cast<long long>(morph::kMaxCurvePoints));
}

TEST(Scene, TubeTrianglesOfAFrameAreLimited) {
  const std::string text =
      "version = 1\n[[skeleton]]\nname = \"a\"\nsamples = 101\n  [[skeleton.key]]\n  frame = 1\n"
      "  line = { from = [0, 0, 0], to = [1, 0, 0] }\n"
      "[[tube]]\nname = \"t1\"\nskeleton = \"a\"\nsides = 10\nradius = 0.1\ncaps = \"none\"\n"
      "[[tube]]\nname = \"t2\"\nskeleton = \"a\"\nsides = 10\nradius = 0.1\ncaps = \"none\"\n";
  scene::Limits small;
  small.frameTriangles = 3000;  // each tube has 100 * 10 * 2 = 2000
  try {
    scene::parse(text, "s.toml", ".", small);
    FAIL() << "accepted 4000 tube triangles a frame with a limit of 3000";
  } catch (const scene::SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("s.toml:15:8: tube 't2' brings the tubes of a frame to "
                                         "4000 triangles; the limit is 3000"),
              std::string::npos)
        << e.what();
  }
  small.frameTriangles = 4000;
  EXPECT_EQ(scene::parse(text, "s.toml", ".", small).tubes.size(), 2u);
}

TEST(Scene, TheDemoIsFigureFive) {
  const scene::Scene demo = scene::parse(scene::demoScene(), "demo", ".");
  const scene::Scene file = scene::load(sceneFile("fig5.toml"));
  ASSERT_EQ(demo.skeletons.size(), 1u);
  const auto td = scene::buildTimelines(demo), tf = scene::buildTimelines(file);
  for (int f = demo.first; f <= demo.last; f += 7)
    EXPECT_EQ(scene::evaluate(demo, td, f)[0].points, scene::evaluate(file, tf, f)[0].points);
  // Length linear in time between the keys (section 2.2).
  const auto& k = demo.skeletons[0].keys;
  const double L0 = morph::polylineLength(scene::evaluate(demo, td, k[0].frame)[0].points);
  const double L1 = morph::polylineLength(scene::evaluate(demo, td, k[1].frame)[0].points);
  for (int f = 1; f <= 48; f += 5) {
    const double t = (f - k[0].frame) / (k[1].frame - k[0].frame);
    EXPECT_NEAR(morph::polylineLength(scene::evaluate(demo, td, f)[0].points),
                (1 - t) * L0 + t * L1, 1e-9 * L1);
  }
}

TEST(Scene, PaperFigures) {
  // Figure 5 right: the accelerated blend reaches the keys but not at uniform speed.
  {
    const scene::Scene s = scene::load(sceneFile("fig5_accelerated.toml"));
    const auto tl = scene::buildTimelines(s);
    const scene::Scene u = scene::load(sceneFile("fig5.toml"));
    const auto tu = scene::buildTimelines(u);
    EXPECT_LT(fixtures::maxDistance(scene::evaluate(s, tl, 48)[0].points,
                                    scene::evaluate(u, tu, 48)[0].points),
              1e-9);
    EXPECT_GT(fixtures::maxDistance(scene::evaluate(s, tl, 20)[0].points,
                                    scene::evaluate(u, tu, 20)[0].points),
              0.1);
  }
  // Figure 6: straight at frame 25 (t = 1/2), same length.
  {
    const scene::Scene s = scene::load(sceneFile("fig6_straighten.toml"));
    const auto tl = scene::buildTimelines(s);
    const auto c0 = scene::evaluate(s, tl, 1)[0], c = scene::evaluate(s, tl, 25)[0];
    for (double a : morph::turningAngles(c.points))
      EXPECT_LT(a, 1e-9);
    EXPECT_NEAR(morph::polylineLength(c.points), morph::polylineLength(c0.points), 1e-9);
  }
  // Figure 7: method A interpolates the turning angles linearly.
  {
    const scene::Scene s = scene::load(sceneFile("fig7_method_a.toml"));
    const auto tl = scene::buildTimelines(s);
    const auto a0 = morph::turningAngles(scene::evaluate(s, tl, 1)[0].points);
    const auto a1 = morph::turningAngles(scene::evaluate(s, tl, 9)[0].points);
    const auto a = morph::turningAngles(scene::evaluate(s, tl, 4)[0].points);
    for (std::size_t i = 0; i < a.size(); ++i)
      EXPECT_NEAR(a[i], 0.625 * a0[i] + 0.375 * a1[i], 1e-9);
  }
  // Figures 8 and 10: 40 and 10 points give close shapes.
  {
    const scene::Scene s40 = scene::load(sceneFile("fig8_method_q.toml"));
    const scene::Scene s10 = scene::load(sceneFile("fig10_ten_points.toml"));
    const auto t40 = scene::buildTimelines(s40), t10 = scene::buildTimelines(s10);
    for (int f : {3, 5, 7}) {
      const auto p40 = scene::evaluate(s40, t40, f)[0].points,
                 p10 = scene::evaluate(s10, t10, f)[0].points;
      const auto r40 = morph::resampleArcLength(p40, 50), r10 = morph::resampleArcLength(p10, 50);
      EXPECT_LT(fixtures::maxDistance(r40, r10), 0.08 * morph::polylineLength(p40)) << f;
    }
  }
  // Figures 11 and 12: the twisted first key changes the geometry (global twist) and both
  // methods give different in-betweens; the keys are still the keys.
  {
    const scene::Scene a = scene::load(sceneFile("fig11_twist_a.toml"));
    const scene::Scene q = scene::load(sceneFile("fig12_twist_q.toml"));
    const scene::Scene plain = scene::load(sceneFile("fig8_method_q.toml"));
    const auto ta = scene::buildTimelines(a), tq = scene::buildTimelines(q),
               tp = scene::buildTimelines(plain);
    EXPECT_LT(fixtures::maxDistance(scene::evaluate(q, tq, 9)[0].points,
                                    scene::evaluate(plain, tp, 9)[0].points),
              1e-9);
    EXPECT_GT(fixtures::maxDistance(scene::evaluate(q, tq, 5)[0].points,
                                    scene::evaluate(plain, tp, 5)[0].points),
              0.05);
    EXPECT_GT(fixtures::maxDistance(scene::evaluate(a, ta, 5)[0].points,
                                    scene::evaluate(q, tq, 5)[0].points),
              0.05);
  }
}

TEST(Scene, ChildrenFollowTheirParent) {
  const scene::Scene s = scene::load(sceneFile("creature.toml"));
  const auto tl = scene::buildTimelines(s);
  ASSERT_EQ(s.skeletons[0].name, "trunk");
  for (int f : {1, 20, 50, 96}) {
    const auto curves = scene::evaluate(s, tl, f);
    const auto& trunk = curves[0].points;
    // The arm starts on the trunk, at 70 percent of its length.
    for (std::size_t i = 1; i < curves.size(); ++i) {
      const Vec3 root = curves[i].points.front();
      double best = INFINITY, along = 0, s0 = 0;
      for (std::size_t k = 0; k + 1 < trunk.size(); ++k) {
        const Vec3 e = trunk[k + 1] - trunk[k];
        const double t = std::clamp((root - trunk[k]).dot(e) / e.squaredNorm(), 0.0, 1.0);
        const double d = (root - trunk[k] - t * e).norm();
        if (d < best) best = d, along = s0 + t * e.norm();
        s0 += e.norm();
      }
      EXPECT_LT(best, 1e-9) << s.skeletons[i].name << " frame " << f;
      EXPECT_NEAR(along / morph::polylineLength(trunk), 0.7, 1e-9);
    }
  }
}

TEST(Scene, TentacleTubesKeepTheirTopology) {
  const scene::Scene s = scene::load(sceneFile("tentacles.toml"));
  const auto tl = scene::buildTimelines(s);
  std::vector<std::array<int, 3>> first;
  for (int f : {1, 30, 72}) {
    const auto curves = scene::evaluate(s, tl, f);
    const skin::Mesh m = skin::buildTube(curves[s.tubes[0].skeleton], s.tubes[0].options);
    EXPECT_TRUE(skin::topology(m).closedOrientedManifold());
    if (first.empty()) first = m.triangles;
    EXPECT_EQ(m.triangles, first);
  }
}

TEST(Scene, PreviewCameraIsFixedForTheSequence) {
  scene::Scene s = scene::load(sceneFile("fig5.toml"));
  s.preview.enabled = true;
  const auto tl = scene::buildTimelines(s);
  const preview::Camera a = scene::previewCamera(s, tl), b = scene::previewCamera(s, tl);
  EXPECT_EQ(a.position, b.position);
  EXPECT_EQ(a.target, b.target);
  // Every frame's curve stays inside the picture.
  for (int f = s.first; f <= s.last; f += 3) {
    const std::vector<morph::Curve> curves = scene::evaluate(s, tl, f);
    for (const Vec3& p : curves[0].points) {
      double x, y, d;
      ASSERT_TRUE(preview::Renderer::project(a, s.preview.render, p, x, y, d));
      EXPECT_GE(x, 0);
      EXPECT_LE(x, s.preview.render.width);
      EXPECT_GE(y, 0);
      EXPECT_LE(y, s.preview.render.height);
    }
  }
}

// Keys that are loops make a closed skeleton (every in-between closed, tubes without
// caps); `closed = true` closes a list of points; `closed = false` or one open key keeps the
// blend open.
TEST(Scene, ClosedKeysMakeClosedSkeletons) {
  const std::string text = R"(version = 1
[timeline]
frames = [1, 10]
[[skeleton]]
name = "loop"
samples = 60
  [[skeleton.key]]
  frame = 1
  ring = { radius = 2.0 }
  [[skeleton.key]]
  frame = 10
  points = [[0, 0, 0], [1, 0, 0], [1, 1, 0.2], [0, 1, 0]]
  closed = true
[[skeleton]]
name = "open"
samples = 60
  [[skeleton.key]]
  frame = 1
  figure_eight = { radius = 2.0, lift = 0.3 }
  closed = false
  [[skeleton.key]]
  frame = 10
  trefoil = { radius = 1.0 }
[[tube]]
name = "ring_tube"
skeleton = "loop"
radius = 0.1
sides = 8
[[tube]]
name = "open_tube"
skeleton = "open"
radius = 0.1
sides = 8
)";
  const scene::Scene s = scene::parse(text, "s.toml", ".");
  EXPECT_TRUE(s.skeletons[0].options.blend.closed);
  EXPECT_EQ(s.skeletons[0].keys[1].points.size(), 5u);  // the first point added at the end
  EXPECT_FALSE(s.skeletons[1].options.blend.closed);
  EXPECT_TRUE(s.tubes[0].options.closed);
  EXPECT_FALSE(s.tubes[1].options.closed);
  const scene::Timelines tl = scene::buildTimelines(s);
  for (double f : {1.0, 4.0, 7.5, 10.0}) {
    const std::vector<morph::Curve> c = scene::evaluate(s, tl, f);
    EXPECT_TRUE(morph::isClosed(c[0].points)) << f;
    const skin::Mesh m = skin::buildTube(c[0], s.tubes[0].options);
    const skin::Topology t = skin::topology(m);
    EXPECT_TRUE(t.closedOrientedManifold()) << f;
    EXPECT_EQ(t.euler(), 0) << f;
  }
  EXPECT_FALSE(morph::isClosed(scene::evaluate(s, tl, 5.0)[1].points));
  EXPECT_NE(errorOf("version = 1\n[[skeleton]]\nname = \"a\"\n  [[skeleton.key]]\n  frame = 1\n"
                    "  points = [[0, 0, 0], [1, 0, 0]]\n  closed = true\n")
                .find("a loop needs at least 3"),
            std::string::npos);
}

// The shipped scenes' self-intersection reports. The ring cannot become a trefoil
// without passing through itself; the coil's default blend folds into itself and "avoid"
// picks a choice that keeps it clear on every frame.
TEST(Scene, SelfIntersectionIsReportedAndAvoided) {
  scene::Scene ring = scene::load(SKELMORPH_SCENES "/ring_trefoil.toml");
  scene::Timelines tl = scene::buildTimelines(ring);
  const std::vector<scene::SkinContact> knot =
      scene::rangeContacts(ring, tl, ring.first, ring.last);
  ASSERT_FALSE(knot.empty());
  for (const scene::SkinContact& c : knot) {
    EXPECT_LT(c.where.clearance, 0);
    EXPECT_EQ(c.skeletonA, "loop");
  }
  bool tube = false;  // the tube's contacts named as such (the convolution's reach is wider)
  for (const scene::SkinContact& c : knot)
    tube = tube ||
           scene::describe(c).find("tube 'loop_tube': skeleton 'loop' s ") != std::string::npos;
  EXPECT_TRUE(tube) << scene::describe(knot.front());
  scene::Scene coil = scene::load(SKELMORPH_SCENES "/avoid.toml");
  tl = scene::buildTimelines(coil);
  EXPECT_FALSE(scene::rangeContacts(coil, tl, coil.first, coil.last).empty());  // the default
  const std::vector<std::string> said = scene::avoidSelfIntersections(coil, tl);
  ASSERT_EQ(said.size(), 1u);
  EXPECT_NE(said[0].find("clear on every frame"), std::string::npos) << said[0];
  EXPECT_TRUE(scene::rangeContacts(coil, tl, coil.first, coil.last).empty());
  EXPECT_EQ(coil.skeletons[0].options.blend.method, morph::Method::A);
  // With no clear choice the scene's is kept and said so: the ring (a knot change).
  ring.skeletons[0].selfIntersection = scene::SelfIntersection::Avoid;
  tl = scene::buildTimelines(ring);
  const std::vector<std::string> none = scene::avoidSelfIntersections(ring, tl);
  ASSERT_EQ(none.size(), 1u);
  EXPECT_NE(none[0].find("no choice of roll, twist mode and method keeps it clear"),
            std::string::npos);
  EXPECT_EQ(ring.skeletons[0].options.blend.method, morph::Method::Q);
}

// Blend shapes (docs/blend-shapes.md): the skeleton's key is the base, each shape mixed in with
// its slider's weight at the frame times its mask. Every edge of every frame and half frame of
// scenes/blend_shapes.toml is the weighted sum of the base's and the shapes' edges (the masks
// taken at the base's edge midpoints), frame 1 (all sliders at 0) is the base, and where the
// curl's mask is 0 the curled frames keep the base's points.
TEST(Scene, BlendShapesMixIntoTheKey) {
  const scene::Scene s = scene::load(sceneFile("blend_shapes.toml"));
  const scene::Timelines timelines = scene::buildTimelines(s);
  const scene::Skeleton& sk = s.skeletons.at(0);
  ASSERT_EQ(sk.shapes.size(), 3u);
  const std::vector<Vec3> base = morph::resampleArcLength(sk.keys[0].points, sk.options.samples);
  auto edges = [](const std::vector<Vec3>& p) {
    std::vector<double> l;
    for (std::size_t i = 0; i + 1 < p.size(); ++i)
      l.push_back((p[i + 1] - p[i]).norm());
    return l;
  };
  const std::vector<double> l0 = edges(base);
  const double L = morph::polylineLength(base);
  std::vector<double> mid;  // the base's normalised arc length at each edge's middle
  double at = 0;
  for (double l : l0) {
    mid.push_back((at + 0.5 * l) / L);
    at += l;
  }
  double worst = 0, longest = 0, shortest = 1e300;
  for (double f = s.first; f <= s.last; f += 0.5) {  // sub-frames too: the sliders at f
    const std::vector<double> got = edges(scene::evaluate(s, timelines, f)[0].points);
    ASSERT_EQ(got.size(), l0.size());
    double total = 0;
    for (std::size_t i = 0; i < l0.size(); ++i) {
      double want = l0[i];
      for (const scene::Shape& sh : sk.shapes)
        want += sh.weightAt(f) * sh.mask(mid[i]) * (edges(sh.points)[i] - l0[i]);
      worst = std::max(worst, std::abs(got[i] - want));
      total += got[i];
    }
    longest = std::max(longest, total);
    shortest = std::min(shortest, total);
  }
  EXPECT_LT(worst, 1e-12 * L);
  std::cout << "  blend_shapes.toml: edges within " << worst / L << " L of the weighted sums; "
            << "length " << shortest << " to " << longest << " (base " << L << ")\n";
  const std::vector<Vec3> first = scene::evaluate(s, timelines, s.first)[0].points;
  for (std::size_t i = 0; i < base.size(); ++i)
    EXPECT_LT((first[i] - base[i]).norm(), 1e-12 * L) << i;
  // Frame 48: the curl at 1, the others at 0; its mask is 0 below u = 0.45.
  const scene::Shape& curl = sk.shapes[2];
  ASSERT_EQ(curl.name, "curl");
  ASSERT_EQ(curl.weightAt(48), 1.0);
  const std::vector<Vec3> last = scene::evaluate(s, timelines, 48)[0].points;
  std::size_t kept = 0;
  double moved = 0;
  for (std::size_t i = 0; i < base.size(); ++i)
    if (i < mid.size() && mid[i] < 0.44) {
      EXPECT_LT((last[i] - base[i]).norm(), 1e-12 * L) << i;
      ++kept;
    } else {
      moved = std::max(moved, (last[i] - base[i]).norm());
    }
  EXPECT_GT(kept, 20u);
  EXPECT_GT(moved, 0.1 * L);  // the tip curls
}

// The shapes of a loop are loops (docs/blend-shapes.md "Loops"): a ring with a trefoil and a
// flattened, lifted ring as shapes, their sliders animated. Every frame closes (the tube and
// convolution need a loop), the first frame is the ring, and the frame where the trefoil's slider
// reaches 1 alone is the trefoil (to the closure's tolerance: the mix closes along the path from
// the ring); an open shape of a loop is refused.
TEST(Scene, BlendShapesOfALoopAreLoops) {
  const std::string text =
      "version = 1\n[timeline]\nframes = [1, 9]\n[[skeleton]]\nname = \"loop\"\n"
      "  [[skeleton.key]]\n  frame = 1\n  ring = { radius = 2, samples = 61 }\n"
      "  [[skeleton.shape]]\n  name = \"knot\"\n  trefoil = { radius = 2, samples = 61 }\n"
      "  weight = { frames = [1, 5, 9], values = [0, 1, 0] }\n"
      "  [[skeleton.shape]]\n  name = \"oval\"\n"
      "  spline = { points = [[3, 0, 0.5], [0, 1, -0.5], [-3, 0, 0.5], [0, -1, -0.5], [3, 0, "
      "0.5]], "
      "samples = 61 }\n  closed = true\n"
      "  weight = { frames = [1, 5, 9], values = [0, 0, 0.8] }\n";
  const scene::Scene s = scene::parse(text, "loops.toml", ".");
  const scene::Timelines timelines = scene::buildTimelines(s);
  const std::vector<Vec3> ring = morph::ringCurve(2, 60), knot = morph::trefoilCurve(2, 60);
  const double L = morph::polylineLength(knot);
  for (int f = 1; f <= 9; ++f) {
    const morph::Curve c = scene::evaluate(s, timelines, f)[0];
    const std::vector<Vec3>& p = c.points;
    ASSERT_EQ(p.size(), 61u);
    ASSERT_EQ(c.frames.size(), 60u);
    // Closed by the closure, not by copying the first point to the end: every frame's tangent
    // along its edge, the last edge's (into the first point) too.
    for (std::size_t i = 0; i < 60; ++i)
      EXPECT_LT((c.frames[i] * Vec3::UnitX() - (p[i + 1] - p[i]).normalized()).norm(), 1e-9)
          << "frame " << f << " edge " << i;
    const std::vector<Vec3>* want = f == 1 ? &ring : f == 5 ? &knot : nullptr;
    if (want)
      for (std::size_t i = 0; i < p.size(); ++i)
        EXPECT_LT((p[i] - (*want)[i]).norm(), 1e-7 * L) << "frame " << f << " point " << i;
  }
  const std::string open =
      "version = 1\n[timeline]\nframes = [1, 9]\n[[skeleton]]\nname = \"loop\"\n"
      "  [[skeleton.key]]\n  frame = 1\n  ring = { radius = 2, samples = 31 }\n"
      "  [[skeleton.shape]]\n  name = \"arc\"\n  arc = { radius = 1, angle = 2, samples = 31 }\n";
  const std::string e = errorOf(open);
  EXPECT_NE(e.find("shape 'arc' is open and the key is a loop"), std::string::npos) << e;
}

TEST(Scene, BlendShapesOfOneTargetAndTheirErrors) {
  const std::string head =
      "version = 1\n[timeline]\nframes = [1, 10]\n[[skeleton]]\nname = \"a\"\n";
  const std::string key =
      "  [[skeleton.key]]\n  frame = 1\n  line = { from = [0, 0, 0], to = [2, 0, 0], samples = 30 "
      "}\n";
  const std::string arc =
      "  [[skeleton.shape]]\n  name = \"bend\"\n  arc = { radius = 1, angle = 2, samples = 30 }\n";
  // An unmasked target at weight 1 is that target.
  const scene::Scene one = scene::parse(head + key + arc + "  weight = 1\n", "s.toml", ".");
  const std::vector<Vec3> target = morph::arcCurve(1, 2, 30);
  const std::vector<Vec3> got = scene::evaluate(one, scene::buildTimelines(one), 5)[0].points;
  ASSERT_EQ(got.size(), target.size());
  const double L = morph::polylineLength(target);
  for (std::size_t i = 0; i < got.size(); ++i)  // one-hot: the target, first point and frame too
    EXPECT_LT((got[i] - target[i]).norm(), 1e-12 * L) << i;
  struct Case {
    std::string text, says;
  };
  for (const Case& c : std::vector<Case>{
           {head + key +
                "  [[skeleton.key]]\n  frame = 5\n  line = { from = [0, 0, 0], to = [1, 0, 0], "
                "samples = 30 }\n" +
                arc,
            "skeleton 'a' has 2 keys and blend shapes"},
           {head + key + arc + arc, "two shapes named 'bend'"},
           {head + key +
                "  [[skeleton.shape]]\n  name = \"b\"\n  line = { from = [0, 0, 0], to = [1, 1, "
                "0], samples = 12 }\n",
            "shape 'b' has 12 points, key 0 has 30"},
           {head + key +
                "  [[skeleton.shape]]\n  name = \"b\"\n  points = [[0, 0, 0], [1, 0, 0], [0, 1, "
                "0], [0, 0, 0]]\n",
            "shape 'b' is closed and the key is open"},
           {head + key + arc + "  weight = { frames = [1, 5], values = [0] }\n", "1 values"},
           {head + key + arc + "  weight = { frames = [5, 1], values = [0, 1] }\n",
            "frames must increase"},
           {head + key + arc + "  mask = { positions = [0, 2], values = [0, 1] }\n",
            "mask position"},
           {head + key +
                "  [[skeleton.shape]]\n  name = \"b c\"\n  line = { from = [0, 0, 0], to = [1, 1, "
                "0] }\n",
            "must be letters"},
       }) {
    const std::string e = errorOf(c.text);
    EXPECT_NE(e.find(c.says), std::string::npos) << c.says << " | got: " << e;
  }
  // A weight that would shrink an edge to nothing on some frame is refused before any run,
  // naming the frame: against a base of length 2, a target of length 6 at weight w makes the
  // edges (2 + 4 w) / 29 long, nothing from w = -0.5 on; the slider -0.9 (f - 1) / 8 passes
  // -0.5 at frame 5.44, so the half frame 5.5 is the first refused.
  const std::string longer =
      "  [[skeleton.shape]]\n  name = \"long\"\n  line = { from = [0, 0, 0], to = [6, 0, 0], "
      "samples = 30 }\n"
      "  weight = { frames = [1, 9], values = [0, -0.9] }\n";
  const scene::Scene bad = scene::parse(head + key + longer, "s.toml", ".");
  try {
    scene::buildTimelines(bad);
    ADD_FAILURE() << "an edge shrunk to nothing was not refused";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("skeleton 'a' at frame 5.5"), std::string::npos)
        << e.what();
  }
}
