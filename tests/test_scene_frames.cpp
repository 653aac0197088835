// A scene's animation prepared once (scene::Timelines), and frames between frames: the
// sub-frames that motion blur and sub-frame simulation evaluate (docs/scene-format.md).
#include <gtest/gtest.h>

#include <cstring>

#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>
#include <sstream>
#include <string>

#include "fixtures.h"
#include "skelmorph/morph/blend.h"
#include "skelmorph/morph/curve.h"
#include "skelmorph/morph/resample.h"
#include "skelmorph/scene/budget.h"
#include "skelmorph/scene/clearance.h"
#include "skelmorph/scene/edit.h"
#include "skelmorph/scene/evaluate.h"
#include "skelmorph/scene/outputs.h"
#include "skelmorph/scene/preview.h"
#include "skelmorph/scene/run.h"
#include "skelmorph/skin/tube.h"
#include "temp_files.h"
#include "timelines_counters.h"

using namespace skelmorph;

using morph::Vec3;

namespace {

std::string sceneFile(const std::string& name) {
  return std::string(SKELMORPH_SCENES) + "/" + name;
}

std::string fileText(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// scenes/blend_shapes.toml with a convolution of the tentacle written with its velocity grid
// (.vdb: the frames at f -+ 1/2 too) and a preview: every path of a run that evaluates frames.
scene::Scene blendShapesEverywhere() {
  std::string text = fileText(sceneFile("blend_shapes.toml"));
  const std::size_t vdb = text.find("vdb = false");
  EXPECT_NE(vdb, std::string::npos);
  text.replace(vdb, 11, "vdb = true");
  text +=
      "\n[[convolution]]\nname = \"blob\"\nskeletons = [\"tentacle\"]\nradius = 0.1\n"
      "voxel = 0.1\nmesh = true\n"
      "[preview]\nenabled = true\nname = \"pv\"\nwidth = 16\nheight = 12\nsheet = 2\n";
  scene::Scene s = scene::parse(text, sceneFile("blend_shapes.toml"), sceneFile(""));
  s.last = 4;  // a short run
  return s;
}

}  // namespace

// Each blend-shape skeleton's mixer is built when the animation is prepared and never per
// frame: not by evaluate, the memory budget, the self-intersection checks, a frame in memory
// (a sub-frame too), a frame's files (the velocity grids evaluate f -+ 1/2), the preview's
// camera and sheet, nor by the run beyond its own prepare.
TEST(SceneTimelines, MixersAreBuiltOnceNotPerFrame) {
  const scene::Scene s = blendShapesEverywhere();
  ASSERT_EQ(s.skeletons.size(), 1u);
  ASSERT_EQ(s.skeletons[0].shapes.size(), 3u);
  const std::size_t start = scene::detail::mixersBuilt();
  const scene::PreparedScene p = scene::prepare(s);
  EXPECT_EQ(scene::detail::mixersBuilt() - start, 1u) << "prepare: one skeleton with shapes";
  ASSERT_NE(p.timelines.mixer(0), nullptr);

  const std::size_t prepared = scene::detail::mixersBuilt();
  for (int f = s.first; f <= s.last; ++f)
    EXPECT_EQ(scene::evaluate(p.scene, p.timelines, f).size(), 1u);
  EXPECT_GT(scene::frameBytes(p.scene, p.timelines), 0);
  scene::rangeContacts(p.scene, p.timelines, s.first, s.last);
  EXPECT_EQ(scene::evaluateFrame(p, 2).tubes.size(), 1u);
  EXPECT_EQ(scene::evaluateFrame(p, 2.5).tubes.size(), 1u);
  fixtures::TempDir dir{"timelines"};
  const preview::Camera camera = scene::previewCamera(p.scene, p.timelines);
  const scene::FrameStats stats =
      scene::writeFrame(p.scene, p.timelines, 3, dir.str(), false, &camera, nullptr, &p.deforms);
  EXPECT_GT(stats.written, 0u);
  EXPECT_TRUE(std::filesystem::exists(dir / "blob.0003.vdb"));  // with its velocity grid
  EXPECT_EQ(scene::writeSheets(p.scene, p.timelines, dir.str(), camera), 1u);
  EXPECT_EQ(scene::detail::mixersBuilt(), prepared) << "a mixer was built again for a frame";

  scene::RunOptions o;
  o.out = dir / "run";
  o.threads = 2;
  EXPECT_TRUE(scene::run(s, o).finished());
  EXPECT_EQ(scene::detail::mixersBuilt() - prepared, 1u) << "run: its prepare alone";
}

// Whole frames through the fractional path are the frames they were: evaluateFrame(p, 3.0)
// is frame 3 of the run's files, point for point (the curve, the tube).
TEST(SceneSubFrames, WholeFramesAreTheIntegerFrames) {
  const scene::Scene s = scene::load(sceneFile("fig5.toml"));
  const scene::PreparedScene p = scene::prepare(s);
  for (int f : {s.first, 12, s.last}) {
    const scene::FrameResult r = scene::evaluateFrame(p, double(f));
    EXPECT_EQ(r.frame, f);
    const morph::Curve c = scene::evaluate(p.scene, p.timelines, f)[0];
    EXPECT_EQ(r.curves.at("fig5").points, c.points) << f;
    EXPECT_EQ(r.tubes.at("fig5_tube").positions,
              skin::buildTube(c, p.scene.tubes[0].options).positions)
        << f;
  }
}

// A linear-in-time segment: a straight line keyed at frames 12 and 13 that moves and grows
// along its own direction. Its frames keep the direction, the first point and every edge
// length move linearly in time, so every point of the curve, and every vertex of its tube
// (the same sweep frames, a constant radius), at frame 12.5 is the midpoint of the two keys'.
TEST(SceneSubFrames, ALinearSegmentAtTwelveAndAHalfIsHalfWay) {
  const scene::PreparedScene p =
      scene::prepare(scene::load(std::string(SKELMORPH_TEST_DATA) + "/subframe_bar.toml"));
  const scene::FrameResult a = scene::evaluateFrame(p, 12), b = scene::evaluateFrame(p, 13);
  for (double f : {12.25, 12.5, 12.75}) {
    const double t = f - 12;
    const scene::FrameResult m = scene::evaluateFrame(p, f);
    EXPECT_EQ(m.frame, f);
    const std::vector<Vec3>&ca = a.curves.at("bar").points, &cb = b.curves.at("bar").points,
          &cm = m.curves.at("bar").points;
    ASSERT_EQ(cm.size(), 11u);
    for (std::size_t i = 0; i < cm.size(); ++i)
      EXPECT_LT((cm[i] - ((1 - t) * ca[i] + t * cb[i])).norm(), 1e-12) << f << " point " << i;
    EXPECT_GT((cm[5] - ca[5]).norm(), 0.1) << "the bar moves between frames";
    const std::vector<Vec3>&ta = a.tubes.at("bar_tube").positions,
          &tb = b.tubes.at("bar_tube").positions, &tm = m.tubes.at("bar_tube").positions;
    ASSERT_EQ(tm.size(), ta.size());
    ASSERT_EQ(tm.size(), tb.size());
    double worst = 0;
    for (std::size_t i = 0; i < tm.size(); ++i)
      worst = std::max(worst, (tm[i] - ((1 - t) * ta[i] + t * tb[i])).norm());
    EXPECT_LT(worst, 1e-12) << f << ": tube vertices off the midpoints";
  }
}

// The paper's blend (figure 5: a segment becoming a spiral, method Q, keys at frames 1 and
// 48): the curve at frame 12.5 is the blend of the two keys at the time of frame 12.5,
// t = (12.5 - 1) / (48 - 1), the rule whole frames follow; it lies between frames 12 and 13
// (its length, linear in t, is their mean; it is nearer to each than they are to each other),
// and its tube is the tube of that curve.
TEST(SceneSubFrames, ThePapersBlendAtTwelveAndAHalf) {
  const scene::Scene s = scene::load(sceneFile("fig5.toml"));
  const scene::PreparedScene p = scene::prepare(s);
  const scene::Skeleton& sk = p.scene.skeletons.at(0);
  ASSERT_EQ(sk.keys.size(), 2u);
  auto key = [&](const scene::Key& k) {
    return morph::Key{morph::resampleArcLength(k.points, sk.options.samples), k.twist};
  };
  const morph::Blender blend(key(sk.keys[0]), key(sk.keys[1]), sk.options.blend);
  for (double f : {12.0, 12.5, 13.0}) {
    const double t = (f - sk.keys[0].frame) / (sk.keys[1].frame - sk.keys[0].frame);
    EXPECT_LT(fixtures::maxDistance(scene::evaluateFrame(p, f).curves.at("fig5").points,
                                    blend.evaluate(t).points),
              1e-12)
        << "frame " << f;
  }
  const scene::FrameResult a = scene::evaluateFrame(p, 12), b = scene::evaluateFrame(p, 13),
                           m = scene::evaluateFrame(p, 12.5);
  const std::vector<Vec3>&ca = a.curves.at("fig5").points, &cb = b.curves.at("fig5").points,
        &cm = m.curves.at("fig5").points;
  const double La = morph::polylineLength(ca), Lb = morph::polylineLength(cb),
               Lm = morph::polylineLength(cm);
  EXPECT_NEAR(Lm, 0.5 * (La + Lb), 1e-9 * Lm);
  EXPECT_GT(std::abs(Lb - La), 1e-6) << "the length changes from frame 12 to 13";
  const double ab = fixtures::maxDistance(ca, cb);
  EXPECT_GT(ab, 1e-3);
  EXPECT_LT(fixtures::maxDistance(cm, ca), ab);
  EXPECT_LT(fixtures::maxDistance(cm, cb), ab);
  EXPECT_GT(fixtures::maxDistance(cm, ca), 0.25 * ab);
  EXPECT_GT(fixtures::maxDistance(cm, cb), 0.25 * ab);
  const morph::Curve c = scene::evaluate(p.scene, p.timelines, 12.5)[0];
  EXPECT_EQ(m.tubes.at("fig5_tube").positions,
            skin::buildTube(c, p.scene.tubes[0].options).positions);
  const double tubeAB =
      fixtures::maxDistance(a.tubes.at("fig5_tube").positions, b.tubes.at("fig5_tube").positions);
  EXPECT_LT(
      fixtures::maxDistance(m.tubes.at("fig5_tube").positions, a.tubes.at("fig5_tube").positions),
      tubeAB);
  EXPECT_LT(
      fixtures::maxDistance(m.tubes.at("fig5_tube").positions, b.tubes.at("fig5_tube").positions),
      tubeAB);
}

// A frame that is not a number, infinite, or outside the scene's frames is refused by name,
// with the range, before anything is computed (for a Scene: before it is prepared); the
// scene's first and last frames, and any fraction between, are frames.
TEST(SceneSubFrames, FramesOutsideTheSceneOrNotFiniteAreRefused) {
  const scene::Scene s = scene::load(sceneFile("fig5.toml"));
  const scene::PreparedScene p = scene::prepare(s);
  const double nan = std::numeric_limits<double>::quiet_NaN(),
               inf = std::numeric_limits<double>::infinity();
  struct Case {
    double frame;
    std::string says;
  };
  for (const Case& c :
       {Case{0.5,
             "frame 0.5 is outside the scene's frames 1-48 ([timeline] "
             "frames of " +
                 s.path + ")"},
        Case{48.001, "frame 48.001 is outside the scene's frames 1-48"},
        Case{-1e300, "frame -1e+300 is outside"},
        Case{nan,
             "frame nan is not a frame: expected a number within the "
             "scene's frames 1-48"},
        Case{inf, "frame inf is not a frame"}, Case{-inf, "frame -inf is not a frame"}}) {
    for (int prepared = 0; prepared < 2; ++prepared) {
      try {
        if (prepared)
          scene::evaluateFrame(p, c.frame);
        else
          scene::evaluateFrame(s, c.frame);
        ADD_FAILURE() << "frame " << c.frame << " was evaluated";
      } catch (const scene::FrameSelectionError& e) {
        EXPECT_NE(std::string(e.what()).find(c.says), std::string::npos) << e.what();
        EXPECT_EQ(e.option(), scene::FrameSelectionError::Option::Frames);
      }
    }
  }
  for (double f : {1.0, 1.5, 47.999, 48.0})
    EXPECT_EQ(scene::evaluateFrame(p, f).frame, f);
  // Timelines prepared for another scene (here: none) are refused, not read past their end.
  EXPECT_THROW(scene::evaluate(s, scene::Timelines{}, 12.5), scene::SceneError);
}

// --- A key's points replaced without text (scene/edit.h): the parsed scene's frames --------

namespace {

std::string pointsToml(const std::vector<Vec3>& p) {
  std::ostringstream o;
  o.precision(17);
  o << "[";
  for (std::size_t i = 0; i < p.size(); ++i)
    o << (i ? ", [" : "[") << p[i].x() << ", " << p[i].y() << ", " << p[i].z() << "]";
  return o.str() + "]";
}

// An arm (samples 30, minimal roll) with a hand under it, and another skeleton; tubes on all.
std::string editedText(const std::vector<std::vector<Vec3>>& keys) {
  std::string t =
      "version = 1\n[timeline]\nframes = [1, 9]\n"
      "[[skeleton]]\nname = \"arm\"\nsamples = 30\nroll = \"minimal\"\n"
      "  [[skeleton.key]]\n  frame = 1\n  points = " +
      pointsToml(keys[0]) + "\n  [[skeleton.key]]\n  frame = 5\n  points = " + pointsToml(keys[1]) +
      "\n  [[skeleton.key]]\n  frame = 9\n  points = " + pointsToml(keys[2]) +
      "\n[[skeleton]]\nname = \"hand\"\nparent = \"arm\"\nat = 0.7\n"
      "  [[skeleton.key]]\n  frame = 1\n  points = " +
      pointsToml(keys[3]) + "\n  [[skeleton.key]]\n  frame = 9\n  points = " + pointsToml(keys[4]) +
      "\n[[skeleton]]\nname = \"other\"\n"
      "  [[skeleton.key]]\n  frame = 1\n  line = { from = [3, 0, 0], to = [3, 0, 2] }\n"
      "  [[skeleton.key]]\n  frame = 9\n  arc = { radius = 1, angle = 2 }\n";
  for (const char* sk : {"arm", "hand", "other"})
    t += std::string("[[tube]]\nname = \"") + sk + "_tube\"\nskeleton = \"" + sk +
         "\"\nradius = 0.05\nsides = 6\n";
  return t;
}

std::vector<std::vector<Vec3>> editedKeys() {
  auto wave = [](double a, double b, int n) {
    return fixtures::sampleByParameter(
        [=](double s) { return Vec3(4 * s, a * std::sin(3 * s), b * s * s); }, 0, 1, n);
  };
  return {wave(0.2, 0.1, 25), wave(0.8, -0.3, 41), wave(-0.5, 0.6, 33), wave(0.1, 0.2, 12),
          wave(0.4, -0.2, 12)};
}

bool sameQuats(const std::vector<morph::Quat>& a, const std::vector<morph::Quat>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].coeffs() != b[i].coeffs()) return false;
  return true;
}

// Every curve, frame, tube and deformed mesh of the two frames equal, bit for bit.
void expectSameFrame(const scene::FrameResult& a, const scene::FrameResult& b, double f) {
  ASSERT_EQ(a.curves.size(), b.curves.size());
  for (const auto& [name, c] : a.curves) {
    EXPECT_EQ(c.points, b.curves.at(name).points) << name << " at " << f;
    EXPECT_TRUE(sameQuats(c.frames, b.curves.at(name).frames)) << name << " at " << f;
  }
  ASSERT_EQ(a.tubes.size(), b.tubes.size());
  for (const auto& [name, m] : a.tubes) {
    EXPECT_EQ(m.positions, b.tubes.at(name).positions) << name << " at " << f;
    EXPECT_EQ(m.normals, b.tubes.at(name).normals) << name << " at " << f;
    EXPECT_EQ(m.triangles, b.tubes.at(name).triangles) << name << " at " << f;
  }
  ASSERT_EQ(a.deforms.size(), b.deforms.size());
  for (const auto& [name, m] : a.deforms) {
    EXPECT_EQ(m.positions, b.deforms.at(name).positions) << name << " at " << f;
    EXPECT_EQ(m.normals, b.deforms.at(name).normals) << name << " at " << f;
  }
}

std::string editError(const scene::Scene& s, std::size_t sk, std::size_t key,
                      const std::vector<Vec3>& points, const scene::Limits& limits = {}) {
  try {
    scene::withKeyPoints(s, sk, key, points, limits);
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// A key's points replaced, and the scene prepared again for that skeleton alone, give the
// frames of the scene parsed from the same text (whole and sub-frames, the child placed on
// the edited parent, every tube); the other skeletons' timelines are the very ones prepared
// before, the edited one's and only its are new.
TEST(SceneEdit, KeyPointsGiveTheParsedScenesFrames) {
  std::vector<std::vector<Vec3>> keys = editedKeys();
  const scene::Scene s = scene::parse(editedText(keys), "<edit>", ".");
  const scene::PreparedScene p = scene::prepare(s);
  for (std::size_t key : {0u, 1u, 2u}) {  // each key of the arm, one after the other
    keys[key][key + 3] += Vec3(0.05, -0.2, 0.1);
    keys[key].back() += Vec3(0, 0.1, 0);
  }
  keys[3][4] += Vec3(0.1, 0.1, 0);  // and the hand's key 0
  scene::Scene e = scene::withKeyPoints(s, 0, 0, keys[0]);
  std::shared_ptr<const scene::PreparedScene> q =
      std::make_shared<scene::PreparedScene>(scene::reprepare(p, e, 0));
  EXPECT_EQ(&q->timelines.timeline(1), &p.timelines.timeline(1));  // shared
  EXPECT_EQ(&q->timelines.timeline(2), &p.timelines.timeline(2));
  EXPECT_NE(&q->timelines.timeline(0), &p.timelines.timeline(0));
  // in it, keys 1 and 2 were not resampled again: their points are p's
  const std::vector<morph::KeyPoints>& had = p.timelines.timeline(0).resampledKeys();
  const std::vector<morph::KeyPoints>& now = q->timelines.timeline(0).resampledKeys();
  ASSERT_EQ(now.size(), 3u);
  EXPECT_NE(now[0], had[0]);
  EXPECT_EQ(now[1], had[1]);
  EXPECT_EQ(now[2], had[2]);
  for (std::size_t key : {1u, 2u}) {
    e = scene::withKeyPoints(e, 0, key, keys[key]);
    q = std::make_shared<scene::PreparedScene>(scene::reprepare(*q, e, 0));
  }
  e = scene::withKeyPoints(e, 1, 0, keys[3]);
  const scene::PreparedScene r = scene::reprepare(*q, e, 1);
  EXPECT_EQ(&r.timelines.timeline(0), &q->timelines.timeline(0));
  EXPECT_EQ(&r.timelines.timeline(2), &p.timelines.timeline(2));
  const scene::Scene parsed = scene::parse(editedText(keys), "<edit>", ".");
  for (std::size_t i = 0; i < 2; ++i)
    for (std::size_t k = 0; k < parsed.skeletons[i].keys.size(); ++k) {
      EXPECT_EQ(e.skeletons[i].keys[k].points, parsed.skeletons[i].keys[k].points) << i << k;
      EXPECT_EQ(e.skeletons[i].keys[k].line, parsed.skeletons[i].keys[k].line) << i << k;
    }
  const scene::PreparedScene ref = scene::prepare(parsed);
  for (double f : {1.0, 3.0, 4.5, 5.0, 7.25, 9.0})
    expectSameFrame(scene::evaluateFrame(r, f), scene::evaluateFrame(ref, f), f);
  // the first scene is as it was: its frames are the original text's
  const scene::PreparedScene before =
      scene::prepare(scene::parse(editedText(editedKeys()), "", "."));
  expectSameFrame(scene::evaluateFrame(p, 4.5), scene::evaluateFrame(before, 4.5), 4.5);
}

// A key edited from 0.0 to -0.0 (a DCC's curves give both) is a changed key: resampled
// again, so that the frames are those of the scene prepared from nothing, bit for bit (a
// numeric compare would take -0.0 for 0.0 and keep the old resampled points).
TEST(SceneEdit, AKeyWhoseZerosTurnNegativeIsResampledAgain) {
  std::vector<std::vector<Vec3>> keys = editedKeys();
  const scene::Scene s = scene::parse(editedText(keys), "<edit>", ".");
  const scene::PreparedScene p = scene::prepare(s);
  std::vector<Vec3> negative = s.skeletons[0].keys[0].points;
  ASSERT_EQ(negative[0], Vec3(0, 0, 0));
  negative[0] = Vec3(-0.0, -0.0, -0.0);
  const scene::Scene e = scene::withKeyPoints(s, 0, 0, negative);
  const scene::PreparedScene q = scene::reprepare(p, e, 0), fresh = scene::prepare(e);
  EXPECT_NE(q.timelines.timeline(0).resampledKeys()[0], p.timelines.timeline(0).resampledKeys()[0]);
  for (double f : {1.0, 2.5, 5.0}) {
    const morph::Curve a = q.timelines.timeline(0).evaluate(f),
                       b = fresh.timelines.timeline(0).evaluate(f);
    ASSERT_EQ(a.points.size(), b.points.size());
    EXPECT_EQ(0, std::memcmp(a.points.data(), b.points.data(), a.points.size() * sizeof(Vec3)))
        << "frame " << f;
  }
}

// A key that closes or opens the skeleton makes it a loop (every key closed) or open, its
// tube following, as the parsed text does; with blend shapes, the count and kind rules.
TEST(SceneEdit, AKeyThatClosesTheSkeletonClosesItsTube) {
  std::vector<Vec3> ring;
  for (int i = 0; i <= 24; ++i)
    ring.push_back(Vec3(std::cos(2 * M_PI * (i % 24) / 24), std::sin(2 * M_PI * (i % 24) / 24),
                        0.1 * std::sin(4 * M_PI * i / 24)));
  std::vector<Vec3> open(ring.begin(), ring.end() - 3);
  auto text = [](const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
    return "version = 1\n[timeline]\nframes = [1, 5]\n[[skeleton]]\nname = \"loop\"\n"
           "samples = 20\n  [[skeleton.key]]\n  frame = 1\n  points = " +
           pointsToml(a) + "\n  [[skeleton.key]]\n  frame = 5\n  points = " + pointsToml(b) +
           "\n[[tube]]\nname = \"t\"\nskeleton = \"loop\"\nradius = 0.05\nsides = 5\n";
  };
  std::vector<Vec3> ring2 = ring;
  for (Vec3& v : ring2)
    v *= 1.5;
  const scene::Scene s = scene::parse(text(open, ring2), "<loop>", ".");
  ASSERT_FALSE(s.skeletons[0].options.blend.closed);
  const scene::Scene e = scene::withKeyPoints(s, 0, 0, ring);
  EXPECT_TRUE(e.skeletons[0].keys[0].closed);
  EXPECT_TRUE(e.skeletons[0].options.blend.closed);
  EXPECT_TRUE(e.tubes[0].options.closed);
  const scene::PreparedScene r = scene::reprepare(scene::prepare(s), e, 0);
  const scene::PreparedScene ref = scene::prepare(scene::parse(text(ring, ring2), "<loop>", "."));
  for (double f : {1.0, 2.5, 5.0})
    expectSameFrame(scene::evaluateFrame(r, f), scene::evaluateFrame(ref, f), f);
  const scene::Scene back = scene::withKeyPoints(e, 0, 0, open);  // open again
  EXPECT_FALSE(back.skeletons[0].options.blend.closed);
  EXPECT_FALSE(back.tubes[0].options.closed);
  // blend shapes: of the key's point count (samples 0) and kind
  const std::string shapes =
      "version = 1\n[[skeleton]]\nname = \"face\"\n  [[skeleton.key]]\n  frame = 1\n"
      "  points = " +
      pointsToml(ring) +
      "\n  [[skeleton.shape]]\n  name = \"wide\"\n  points = " + pointsToml(ring2) + "\n";
  const scene::Scene f = scene::parse(shapes, "<face>", ".");
  std::vector<Vec3> cut = ring;  // open, of the same count
  cut.back() += Vec3(0, 0, 0.3);
  EXPECT_NE(editError(f, 0, 0, cut)
                .find("skeleton 'face' key 0 points makes the skeleton open "
                      "and its shape 'wide' is not"),
            std::string::npos)
      << editError(f, 0, 0, cut);
  std::vector<Vec3> fewer(ring.begin(), ring.begin() + 12);
  fewer.push_back(ring.front());
  EXPECT_NE(editError(f, 0, 0, fewer)
                .find("<face>:4:3: skeleton 'face' shape 'wide' has 25 "
                      "points, key 0 has 13"),
            std::string::npos)
      << editError(f, 0, 0, fewer);
}

// What the parser refuses in a key's points is refused, naming the scene, skeleton and key:
// too few points, a repeated point, a value that is not finite, another point count than key 0
// (samples 0), more key points than the limits; and indices that are no skeleton or key.
TEST(SceneEdit, BadPointsAreRefusedAsTheParserRefusesThem) {
  const scene::Scene s = scene::parse(
      "version = 1\n[[skeleton]]\nname = \"a\"\n  [[skeleton.key]]\n  frame = 1\n"
      "  points = [[0, 0, 0], [1, 0, 0], [2, 1, 0]]\n  [[skeleton.key]]\n  frame = 9\n"
      "  points = [[0, 0, 1], [1, 0, 1], [2, 1, 3]]\n",
      "<bad>", ".");
  const std::vector<Vec3> ok{Vec3(0, 0, 0), Vec3(1, 1, 0), Vec3(2, 2, 0)};
  EXPECT_EQ(editError(s, 0, 1, ok), "");
  auto expectError = [&](std::size_t key, const std::vector<Vec3>& pts, const std::string& what) {
    const std::string e = editError(s, 0, key, pts);
    EXPECT_NE(e.find(what), std::string::npos) << e;
    // and the parser says it alike of the same text
    if (key == 1 && std::isfinite(pts[0].x())) {
      const std::string text =
          "version = 1\n[[skeleton]]\nname = \"a\"\n  [[skeleton.key]]\n  frame = 1\n"
          "  points = [[0, 0, 0], [1, 0, 0], [2, 1, 0]]\n  [[skeleton.key]]\n  frame = 9\n"
          "  points = " +
          pointsToml(pts) + "\n";
      try {
        scene::parse(text, "<bad>", ".");
        ADD_FAILURE() << "the parser took " << text;
      } catch (const scene::SceneError& p) {
        EXPECT_NE(std::string(p.what()).find(what), std::string::npos) << p.what();
      }
    }
  };
  expectError(1, {Vec3(0, 0, 0)}, "skeleton 'a' key 1 points");
  expectError(1, {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 0, 0)}, "skeleton 'a' key 1 points");
  expectError(0, {Vec3(0, 0, 0), Vec3(std::nan(""), 0, 0), Vec3(1, 0, 0)},
              "<bad>:4:3: skeleton 'a' key 0 points");
  expectError(1, {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 1, 0), Vec3(3, 1, 0)},
              "skeleton 'a' key 1 has 4 points, key 0 has 3; set samples to resample the keys");
  expectError(0, {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 1, 0), Vec3(3, 1, 0)},
              "skeleton 'a' key 1 has 3 points, key 0 has 4; set samples to resample the keys");
  scene::Limits small;
  small.keyPoints = 6;
  EXPECT_NE(editError(s, 0, 1, {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 1, 0), Vec3(3, 1, 0)}, small)
                .find("brings the scene's keys to 7 points; the largest scene accepted has 6"),
            std::string::npos);
  EXPECT_NE(editError(s, 1, 0, ok).find("skeleton 1 is not one of the scene's 1 skeletons"),
            std::string::npos);
  EXPECT_NE(editError(s, 0, 2, ok).find("skeleton 'a' has 2 keys; there is no key 2"),
            std::string::npos);
}

// A skeleton that avoids self-intersection makes its choice again over the whole animation:
// the coil's edited key 0 (the spiral itself: no fold) keeps the scene's own method q, where
// the helix needed method a; and prepared again it is prepare() of the edited scene.
TEST(SceneEdit, AvoidChoicesAreMadeAgain) {
  const scene::Scene coil = scene::load(SKELMORPH_SCENES "/avoid.toml");
  const scene::PreparedScene p = scene::prepare(coil);
  ASSERT_EQ(p.scene.skeletons[0].options.blend.method, morph::Method::A);
  const scene::Scene e = scene::withKeyPoints(coil, 0, 0, coil.skeletons[0].keys[1].points);
  const scene::PreparedScene r = scene::reprepare(p, e, 0), ref = scene::prepare(e);
  EXPECT_EQ(r.choices, ref.choices);
  EXPECT_EQ(r.scene.skeletons[0].options.blend.method, morph::Method::Q);
  for (double f : {1.0, 8.0, 12.5})
    expectSameFrame(scene::evaluateFrame(r, f), scene::evaluateFrame(ref, f), f);
}
