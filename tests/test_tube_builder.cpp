// skin::TubeBuilder: the tube of curve after curve into kept buffers, the same bits as
// skin::buildTube, with the faces written (and reported) only when they change.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "fixtures.h"
#include "skelmorph/morph/blend.h"
#include "skelmorph/morph/closure.h"
#include "skelmorph/morph/frames.h"
#include "skelmorph/skin/error.h"
#include "skelmorph/skin/tube.h"
#include "skelmorph/skin/tube_builder.h"

using namespace skelmorph;
using namespace skin;
using morph::Curve;

namespace {

Curve curveOf(const std::vector<Vec3>& pts) {
  return Curve{pts, morph::computeFrames(pts, morph::FrameType::Rpaf)};
}

template <class T>
bool sameBits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// Every array of the two meshes, bit for bit.
void expectSameBits(const Mesh& a, const Mesh& b, const std::string& what) {
  EXPECT_TRUE(sameBits(a.positions, b.positions)) << what;
  EXPECT_TRUE(sameBits(a.normals, b.normals)) << what;
  EXPECT_TRUE(sameBits(a.uv, b.uv)) << what;
  EXPECT_TRUE(sameBits(a.seamU, b.seamU)) << what;
  EXPECT_TRUE(sameBits(a.seamV, b.seamV)) << what;
  EXPECT_TRUE(sameBits(a.triangles, b.triangles)) << what;
  EXPECT_TRUE(sameBits(a.seamCorners, b.seamCorners)) << what;
}

// Two concave hexagons of the same size whose ear clippings differ (the same vertex and
// triangle counts, other cap faces).
Profile ell(int shift) {
  std::vector<Vec2> p{{-1, -1}, {1, -1}, {1, -0.2}, {-0.2, -0.2}, {-0.2, 1}, {-1, 1}};
  std::rotate(p.begin(), p.begin() + shift, p.end());
  return Profile::polygon(p);
}

morph::Blender helixToKnot(int n) {
  return morph::Blender(morph::Key{fixtures::helix(n), {}}, morph::Key{fixtures::knotLike(n), {}});
}

}  // namespace

namespace {

struct Step {
  Curve curve;
  TubeOptions options;
  std::string what;
};

// Frames of a blend, then a change of point count, of options that keep the faces and of
// options that change them, of the profile (same sizes, other caps), a loop, and back.
std::vector<Step> builderSteps() {
  TubeOptions flat;
  flat.radius = morph::ScalarField::constant(0.1);
  TubeOptions wider = flat;
  wider.radius = morph::ScalarField::constant(0.15);
  wider.uvUnits = UvUnits::Normalized;
  TubeOptions round = flat;
  round.caps = Caps::Round;
  round.capRings = 3;
  TubeOptions ellA = flat, ellB = flat;
  ellA.profile = ell(0);
  ellB.profile = ell(2);
  EXPECT_NE(buildTube(curveOf(fixtures::helix(20)), ellA).triangles,
            buildTube(curveOf(fixtures::helix(20)), ellB).triangles);
  TubeOptions loop = flat;
  loop.closed = true;
  std::vector<Vec3> ring = fixtures::planarArc(40);
  ring.push_back(ring.front());
  const morph::Blender b30 = helixToKnot(30), b45 = helixToKnot(45), b5000 = helixToKnot(5000);
  const std::vector<Step> steps{
      {b30.evaluate(0.0), flat, "t 0"},
      {b30.evaluate(0.3), flat, "t 0.3"},
      {b30.evaluate(0.7), flat, "t 0.7"},
      {b45.evaluate(0.7), flat, "45 points"},
      {b45.evaluate(0.2), wider, "radius and uv units"},
      {b45.evaluate(0.2), round, "round caps"},
      {b45.evaluate(0.5), round, "round caps, t 0.5"},
      {b45.evaluate(0.5), ellA, "concave profile"},
      {b45.evaluate(0.5), ellB, "the other clipping"},
      {Curve{ring, morph::closedFrames(ring, morph::FrameType::Rpaf)}, loop, "a loop"},
      {b5000.evaluate(0.4), flat, "5000 points (in parallel)"},
      {b5000.evaluate(0.6), flat, "5000 points, t 0.6"},
      {b30.evaluate(1.0), flat, "back to 30"},
  };
  return steps;
}

}  // namespace

TEST(TubeBuilder, EveryBuildIsBuildTubeBitForBit) {
  TubeBuilder builder;
  for (const Step& s : builderSteps()) {
    builder.options() = s.options;
    builder.build(s.curve);
    expectSameBits(builder.mesh(), buildTube(s.curve, s.options), s.what);
  }
}

// TubeParts::Positions (a live preview shaded by its DCC, no UV map): every build's positions
// and faces are buildTube's bit for bit, and nothing else is written.
TEST(TubeBuilder, PositionsOnlyAreTheWholeBuildsPositions) {
  TubeBuilder builder({}, TubeParts::Positions);
  for (const Step& s : builderSteps()) {
    builder.options() = s.options;
    builder.build(s.curve);
    const Mesh whole = buildTube(s.curve, s.options);
    const Mesh& m = builder.mesh();
    EXPECT_TRUE(sameBits(m.positions, whole.positions)) << s.what;
    EXPECT_TRUE(sameBits(m.triangles, whole.triangles)) << s.what;
    EXPECT_TRUE(sameBits(m.seamCorners, whole.seamCorners)) << s.what;
    EXPECT_TRUE(m.normals.empty() && m.uv.empty() && m.seamU.empty() && m.seamV.empty()) << s.what;
    EXPECT_FALSE(builder.uvChanged() && !builder.topologyChanged()) << s.what;
  }
  // a whole build's mesh is not a positions-only one: its vertices are refused
  Mesh whole = buildTube(builderSteps()[0].curve, builderSteps()[0].options);
  EXPECT_THROW(buildTubeVertices(builderSteps()[0].curve, builderSteps()[0].options, whole,
                                 TubeParts::Positions),
               InvalidOptions);
}

TEST(TubeBuilder, TellsWhenTheFacesAndUvChange) {
  TubeOptions o;
  o.radius = morph::ScalarField::constant(0.1);
  TubeBuilder builder(o);
  const morph::Blender b = helixToKnot(30);
  EXPECT_TRUE(builder.build(b.evaluate(0.0)));  // the first build
  EXPECT_TRUE(builder.uvChanged());
  const Vec3* positions = builder.mesh().positions.data();
  const auto* triangles = builder.mesh().triangles.data();
  EXPECT_FALSE(builder.build(b.evaluate(0.5)));  // another frame: the same faces
  EXPECT_FALSE(builder.topologyChanged());
  EXPECT_TRUE(builder.uvChanged());  // v is arc length, which the blend changes
  EXPECT_EQ(builder.mesh().positions.data(), positions);  // nothing reallocated
  EXPECT_EQ(builder.mesh().triangles.data(), triangles);
  EXPECT_FALSE(builder.build(b.evaluate(0.5)));  // the same curve again: the same UVs
  EXPECT_FALSE(builder.uvChanged());
  builder.options().radius = morph::ScalarField::constant(0.2);  // shapes no face
  builder.options().capRings = 3;                                // not with flat caps
  EXPECT_FALSE(builder.build(b.evaluate(0.5)));
  EXPECT_TRUE(builder.uvChanged());  // world u is the radius times the perimeter
  EXPECT_TRUE(builder.build(helixToKnot(31).evaluate(0.5)));  // another point count
  builder.options().caps = Caps::Round;
  EXPECT_TRUE(builder.build(helixToKnot(31).evaluate(0.5)));
  builder.options().capRings = 4;  // with round caps it does
  EXPECT_TRUE(builder.build(helixToKnot(31).evaluate(0.5)));
  EXPECT_FALSE(builder.build(helixToKnot(31).evaluate(0.6)));
  builder.options().caps = Caps::Flat;
  builder.options().profile = ell(0);
  EXPECT_TRUE(builder.build(helixToKnot(31).evaluate(0.6)));
  const auto before = builder.mesh().triangles;
  builder.options().profile = ell(2);  // as many points, other cap faces
  EXPECT_TRUE(builder.build(helixToKnot(31).evaluate(0.6)));
  EXPECT_NE(builder.mesh().triangles, before);
  // A failed build leaves the mesh unusable: the next one writes (and reports) the faces.
  builder.options().radius = morph::ScalarField::constant(-1.0);
  EXPECT_THROW(builder.build(helixToKnot(31).evaluate(0.6)), InvalidOptions);
  builder.options().radius = morph::ScalarField::constant(0.1);
  EXPECT_TRUE(builder.build(helixToKnot(31).evaluate(0.6)));
  expectSameBits(builder.mesh(), buildTube(helixToKnot(31).evaluate(0.6), builder.options()),
                 "after a failed build");
}

TEST(TubeBuilder, VerticesOnlyRefusesAMeshOfAnotherSize) {
  TubeOptions o;
  Mesh m = buildTube(curveOf(fixtures::helix(20)), o);
  EXPECT_THROW(buildTubeVertices(curveOf(fixtures::helix(21)), o, m), InvalidOptions);
  o.caps = Caps::None;
  EXPECT_THROW(buildTubeVertices(curveOf(fixtures::helix(20)), o, m), InvalidOptions);
}

TEST(TubeBuilder, SweepsAlongTheCurvesOwnFrames) {
  // A Frenet blend's in-betweens carry frames that are not RPAF of their points: the builder
  // sweeps along them (a scene's tube does), bit for bit buildTube of the same curve, and
  // not the tube of the points' RPAF.
  morph::BlendOptions frenet;
  frenet.frame = morph::FrameType::Frenet;
  const morph::Blender b(morph::Key{fixtures::helix(40), {}},
                         morph::Key{fixtures::knotLike(40), {}}, frenet);
  TubeOptions o;
  o.radius = morph::ScalarField::constant(0.1);
  TubeBuilder builder(o);
  for (double t : {0.0, 0.35, 0.8}) {
    const Curve c = b.evaluate(t);
    builder.build(c);
    expectSameBits(builder.mesh(), buildTube(c, o), "frenet t " + std::to_string(t));
    const Mesh rpaf = buildTube(curveOf(c.points), o);
    double far = 0;
    for (std::size_t v = 0; v < rpaf.positions.size(); ++v)
      far = std::max(far, (rpaf.positions[v] - builder.mesh().positions[v]).norm());
    EXPECT_GT(far, 1e-3) << "t " << t << ": the frames given are not the points' RPAF";
  }
}
