// A scene's animation prepared once (scene::Timelines), and frames between frames: the
// sub-frames that motion blur and sub-frame simulation evaluate (docs/scene-format.md).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

#include "fixtures.h"
#include "skelmorph/morph/blend.h"
#include "skelmorph/morph/curve.h"
#include "skelmorph/morph/resample.h"
#include "skelmorph/scene/budget.h"
#include "skelmorph/scene/clearance.h"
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
