// What DCC tools read: point caches, the velocity grid, PLY seams, up axes, the per-sequence
// caches of a scene. Oracles: files read back, the central difference of the curves.
#include <gtest/gtest.h>

#include "temp_files.h"

#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <openvdb/io/File.h>

#include "fixtures.h"
#include "skelmorph/io/error.h"
#include "skelmorph/morph/frames.h"
#include "skelmorph/morph/shapes.h"
#include "skelmorph/morph/timeline.h"
#include "skelmorph/preview/mesh_read.h"
#include "skelmorph/scene/caches.h"
#include "skelmorph/scene/evaluate.h"
#include "skelmorph/scene/outputs.h"
#include "skelmorph/skin/mesh_io.h"
#include "skelmorph/skin/point_cache.h"
#include "skelmorph/skin/tube.h"
#include "skelmorph/vdb/convolution.h"
#include "skelmorph/vdb/velocity.h"

using namespace skelmorph;
using fixtures::slurp;
using fixtures::TempDir;

namespace {

namespace fs = std::filesystem;
using morph::Vec3;

skin::Mesh seamTube() {
  const std::vector<Vec3> pts = fixtures::knotLike(25);
  skin::TubeOptions o;
  o.radius = morph::ScalarField::constant(0.2);
  o.profile = skin::Profile::circle(10);
  o.caps = skin::Caps::Round;
  o.uvUnits = skin::UvUnits::Normalized;
  return skin::buildTube(morph::Curve{pts, morph::computeFrames(pts, morph::FrameType::Rpaf)}, o);
}

TEST(PointCache, Pc2AndMddRoundTripWithTheirHeaders) {
  TempDir dir{"dcc"};
  skin::PointCacheInfo info;
  info.points = 5;
  info.frames = 3;
  info.first = 7;
  info.fps = 25;
  auto frame = [](int k, std::vector<Vec3>& p) {
    for (int i = 0; i < 5; ++i)
      p.push_back(Vec3(i, k, 0.5 * i * k - 1));
  };
  for (const char* name : {"c.pc2", "c.MDD"}) {
    skin::writePointCache(dir.file(name), info, frame);
    const skin::PointCache c = skin::readPointCache(dir.file(name));
    EXPECT_EQ(c.info.points, 5);
    EXPECT_EQ(c.info.frames, 3);
    EXPECT_EQ(c.info.first, 7) << name;
    ASSERT_EQ(c.xyz.size(), 45u);
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < 5; ++i) {
        EXPECT_EQ(c.xyz[3 * (5 * k + i) + 1], float(k));
        EXPECT_EQ(c.xyz[3 * (5 * k + i) + 2], float(0.5 * i * k - 1));
      }
  }
  const std::string pc2 = slurp(dir.file("c.pc2"));
  ASSERT_EQ(pc2.size(), 32u + 45 * 4);
  EXPECT_EQ(std::memcmp(pc2.data(), "POINTCACHE2\0\1\0\0\0\5\0\0\0", 20), 0);
  float start = 0, rate = 0;
  std::memcpy(&start, pc2.data() + 20, 4);
  std::memcpy(&rate, pc2.data() + 24, 4);
  EXPECT_EQ(start, 7.0f);
  EXPECT_EQ(rate, 1.0f);
  const std::string mdd = slurp(dir.file("c.MDD"));
  ASSERT_EQ(mdd.size(), 8u + 3 * 4 + 45 * 4);
  EXPECT_EQ(std::memcmp(mdd.data(), "\0\0\0\3\0\0\0\5", 8), 0);  // big endian
  // A frame of another size: an error, and no file left.
  auto bad = [](int k, std::vector<Vec3>& p) { p.assign(k == 2 ? 4 : 5, Vec3::Zero()); };
  EXPECT_THROW(skin::writePointCache(dir.file("bad.pc2"), info, bad), io::InputError);
  EXPECT_FALSE(fs::exists(dir.file("bad.pc2")));
  EXPECT_THROW(skin::writePointCache(dir.file("c.abc"), info, frame), io::InputError);
}

// PLY: UVs as s, t per vertex, so every seam vertex is written twice; every face corner's
// UV read back equals the mesh's, and the file's vertex order is fileVertices().
TEST(MeshIo, PlyDuplicatesSeamVerticesAndReadsBackEveryCornerUv) {
  TempDir dir{"dcc"};
  const skin::Mesh m = seamTube();
  const std::vector<int> order = skin::fileVertices(m, io::Format::Ply);
  ASSERT_GT(order.size(), m.vertexCount());
  EXPECT_EQ(skin::fileVertices(m, io::Format::Obj).size(), m.vertexCount());
  EXPECT_TRUE(skin::fileVertices(m, io::Format::Stl).empty());
  skin::writeMesh(dir.file("t.ply"), m);
  const std::string bytes = slurp(dir.file("t.ply"));
  EXPECT_NE(bytes.find("property float s\nproperty float t\n"), std::string::npos);
  EXPECT_NE(bytes.find("property float nx\n"), std::string::npos);
  skin::Mesh back;
  const preview::MeshFileInfo info = preview::readMesh(dir.file("t.ply"), &back);
  ASSERT_EQ(info.vertices, order.size());
  EXPECT_TRUE(info.texcoords);
  EXPECT_TRUE(info.normals);
  ASSERT_EQ(back.triangleCount(), m.triangleCount());
  std::size_t wrong = 0, wrongUv = 0;
  for (std::size_t t = 0; t < m.triangleCount(); ++t)
    for (int k = 0; k < 3; ++k) {
      const int v = back.triangles[t][k];
      wrongUv += (back.uv[v] - m.cornerUv(t, k)).norm() > 1e-6f;
      wrong += (back.positions[v] - m.positions[order[v]]).norm() > 1e-6;  // OpenMesh: floats
    }
  EXPECT_EQ(wrong, 0u);
  EXPECT_EQ(wrongUv, 0u);
}

TEST(UpAxis, YUpTurnsPointsNormalsAndTransformsAlike) {
  EXPECT_EQ(morph::toUpAxis(Vec3(1, 2, 3), morph::UpAxis::Y), Vec3(1, 3, -2));
  EXPECT_EQ(morph::toUpAxis(Vec3(1, 2, 3), morph::UpAxis::Z), Vec3(1, 2, 3));
  skin::Mesh m = seamTube();
  const skin::Mesh z = m;
  skin::toUpAxis(m, morph::UpAxis::Y);
  EXPECT_NEAR(skin::signedVolume(m), skin::signedVolume(z), 1e-9);  // still outward
  EXPECT_EQ(m.positions[7], morph::toUpAxis(z.positions[7], morph::UpAxis::Y));
  EXPECT_NEAR(
      (m.normals[7] - Eigen::Vector3f(z.normals[7].x(), z.normals[7].z(), -z.normals[7].y()))
          .norm(),
      0, 1e-7);
  openvdb::initialize();
  openvdb::FloatGrid::Ptr g = openvdb::FloatGrid::create();
  g->setTransform(openvdb::math::Transform::createLinearTransform(0.1));
  const openvdb::GridBase::Ptr y = vdb::withUpAxis(g, morph::UpAxis::Y);
  const openvdb::Vec3d w = y->transform().indexToWorld(openvdb::Coord(1, 2, 3));
  EXPECT_NEAR((Vec3(w.x(), w.y(), w.z()) - Vec3(0.1, 0.3, -0.2)).norm(), 0, 1e-12);
  const openvdb::Vec3d w0 = g->transform().indexToWorld(openvdb::Coord(1, 2, 3));  // unchanged
  EXPECT_NEAR((Vec3(w0.x(), w0.y(), w0.z()) - Vec3(0.1, 0.2, 0.3)).norm(), 0, 1e-12);
}

// The velocity grid against the central difference of the curves: at sampled active voxels
// of density, the velocity of the nearest point of the curve (found by brute force here),
// from the timeline differenced at +-1e-3 frames.
TEST(Velocity, MatchesTheCentralDifferenceOfTheCurves) {
  const double fps = 24;
  const std::vector<Vec3> a = morph::arcCurve(1.0, 2.0, 20);
  std::vector<Vec3> b = morph::helixCurve(0.6, 0.5, 1.2, 20);
  for (Vec3& p : b)
    p += Vec3(0.3, -0.2, 0.4);
  const morph::Timeline timeline({{a, {}}, {b, {}}}, {1.0, 25.0});
  const double f = 10;
  const morph::Curve c = timeline.evaluate(f);
  vdb::ConvolutionOptions co;
  co.voxelSize = 0.05;
  const vdb::ConvolutionGrids grids =
      vdb::convolve({{c.points, morph::ScalarField::constant(0.15), 1.0}}, co);
  const vdb::MovingCurve moving{c.points,
                                vdb::centralDifference(timeline.evaluate(f - 0.5).points,
                                                       timeline.evaluate(f + 0.5).points, fps)};
  const openvdb::Vec3SGrid::Ptr v = vdb::velocityGrid(*grids.density, {moving});
  EXPECT_EQ(v->getName(), "velocity");
  EXPECT_EQ(v->activeVoxelCount(), grids.density->tree().activeLeafVoxelCount());
  EXPECT_EQ(v->tree().activeTileCount(), 0u);  // the inside is not voxelised
  const morph::Curve lo = timeline.evaluate(f - 1e-3), hi = timeline.evaluate(f + 1e-3);
  double maxSpeed = 0;
  for (std::size_t i = 0; i < c.points.size(); ++i)
    maxSpeed = std::max(maxSpeed, (hi.points[i] - lo.points[i]).norm() / 2e-3 * fps);
  ASSERT_GT(maxSpeed, 0.5);
  std::size_t n = 0, checked = 0, wrong = 0;
  auto acc = v->getConstAccessor();
  for (auto it = v->cbeginValueOn(); it; ++it) {
    if (n++ % 11 != 0) continue;
    const openvdb::Vec3d w = v->transform().indexToWorld(it.getCoord());
    const Vec3 p(w.x(), w.y(), w.z());
    double best = 1e300, bt = 0;
    std::size_t bs = 0;
    for (std::size_t s = 0; s + 1 < c.points.size(); ++s) {
      const Vec3 e = c.points[s + 1] - c.points[s];
      const double t = std::clamp((p - c.points[s]).dot(e) / e.squaredNorm(), 0.0, 1.0);
      const double d = (c.points[s] + t * e - p).norm();
      if (d < best) best = d, bt = t, bs = s;
    }
    auto speed = [&](std::size_t i) { return Vec3((hi.points[i] - lo.points[i]) / 2e-3 * fps); };
    const Vec3 ref = (1 - bt) * speed(bs) + bt * speed(bs + 1);
    const openvdb::Vec3s got = acc.getValue(it.getCoord());
    wrong += (Vec3(got.x(), got.y(), got.z()) - ref).norm() > 0.02 * maxSpeed;
    ++checked;
  }
  EXPECT_GT(checked, 100u);
  EXPECT_EQ(wrong, 0u) << "of " << checked;
  // Nothing moving (convolve): zero everywhere as the background, no band of zeros stored.
  const openvdb::Vec3SGrid::Ptr still = vdb::velocityGrid(*grids.density, {});
  EXPECT_EQ(still->activeVoxelCount(), 0u);
  EXPECT_EQ(still->tree().leafCount(), 0u);
  EXPECT_EQ(still->background(), openvdb::Vec3s(0, 0, 0));
  EXPECT_EQ(still->getConstAccessor().getValue(v->cbeginValueOn().getCoord()),
            openvdb::Vec3s(0, 0, 0));
  EXPECT_EQ(still->getName(), "velocity");
}

TEST(Velocity, ATranslatingCurveMovesEveryVoxelAlike) {
  // Keys 2.4 units apart in y, 24 frames apart at 24 fps: 2.4 units per second.
  const std::vector<Vec3> a = morph::lineCurve(Vec3(0, 0, 0), Vec3(1, 0, 0.5), 10);
  std::vector<Vec3> b = a;
  for (Vec3& p : b)
    p.y() += 2.4;
  const morph::Timeline timeline({{a, {}}, {b, {}}}, {1.0, 25.0});
  const morph::Curve c = timeline.evaluate(5);
  vdb::ConvolutionOptions co;
  co.voxelSize = 0.04;
  const vdb::ConvolutionGrids grids =
      vdb::convolve({{c.points, morph::ScalarField::constant(0.2), 1.0}}, co);
  vdb::VelocityOptions vo;
  vo.name = "vel";
  vo.up = morph::UpAxis::Y;  // the values in the files' axes: (vx, vz, -vy)
  const openvdb::Vec3SGrid::Ptr v = vdb::velocityGrid(
      *grids.density,
      {{c.points,
        vdb::centralDifference(timeline.evaluate(4.5).points, timeline.evaluate(5.5).points, 24)}},
      vo);
  EXPECT_EQ(v->getName(), "vel");
  double err = 0;
  for (auto it = v->cbeginValueOn(); it; ++it)
    err = std::max(err, double((*it - openvdb::Vec3s(0, 0, -2.4f)).length()));
  EXPECT_LT(err, 1e-5);
  EXPECT_GT(v->activeVoxelCount(), 1000);
}

const char* kScene = R"(version = 1
[timeline]
frames = [3, 6]
fps = 30
[output]
velocity = "vel"
mdd = true
[[skeleton]]
name = "s"
  [[skeleton.key]]
  frame = 3
  line = { from = [0, 0, 0], to = [0, 0, 2], samples = 12 }
  [[skeleton.key]]
  frame = 6
  arc = { radius = 1, angle = 2, samples = 12 }
[[tube]]
name = "t"
skeleton = "s"
radius = 0.1
sides = 6
[[convolution]]
name = "c"
skeletons = ["s"]
radius = 0.1
voxel = 0.05
)";

// The caches of a scene: assembled from the frame files, equal to the meshes of every frame;
// refused, naming the file, while a frame is missing.
TEST(SceneCaches, FromTheFrameFilesAndOnlyWhenAllAreThere) {
  TempDir dir{"dcc"};
  const scene::Scene s = scene::parse(kScene, "dcc.toml", ".");
  EXPECT_EQ(s.velocity, "vel");
  const scene::Timelines timelines = scene::buildTimelines(s);
  for (int f = 3; f <= 5; ++f)
    scene::writeFrame(s, timelines, f, dir.path.string(), false);
  try {
    scene::writeCaches(s, dir.path.string());
    FAIL() << "a missing frame was not noticed";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("t.0006.obj"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir.file("t.pc2")));
  scene::writeFrame(s, timelines, 6, dir.path.string(), false);
  EXPECT_EQ(scene::writeCaches(s, dir.path.string()), 2u);
  for (const char* name : {"t.pc2", "t.mdd"}) {
    const skin::PointCache c = skin::readPointCache(dir.file(name));
    ASSERT_EQ(c.info.frames, 4);
    EXPECT_EQ(c.info.first, 3);
    for (int k = 0; k < 4; ++k) {
      skin::Mesh m;
      preview::readMesh(scene::frameName(dir.path.string(), "t", 3 + k, "obj"), &m);
      ASSERT_EQ(std::size_t(c.info.points), m.vertexCount());
      double d = 0;
      for (std::size_t i = 0; i < m.vertexCount(); ++i)
        d = std::max(d, (m.positions[i] - Vec3(c.xyz[3 * (k * c.info.points + i)],
                                               c.xyz[3 * (k * c.info.points + i) + 1],
                                               c.xyz[3 * (k * c.info.points + i) + 2]))
                            .norm());
      EXPECT_LT(d, 1e-6) << name << " frame " << 3 + k;
    }
  }
  // The .vdb holds the velocity grid under its scene name.
  openvdb::io::File vdbFile(scene::frameName(dir.path.string(), "c", 4, "vdb"));
  vdbFile.open(false);
  EXPECT_TRUE(vdbFile.hasGrid("vel"));
  EXPECT_TRUE(vdbFile.hasGrid("surface"));
  EXPECT_TRUE(vdbFile.hasGrid("density"));
  EXPECT_EQ(vdbFile.readGrid("vel")->valueType(), "vec3s");
  vdbFile.close();
}

// A closed loop's tube with up_axis = "y" (Houdini, Maya): every frame's OBJ is the z-up
// file's turned, (x, y, z) written (x, z, -y), vertex for vertex; the closed tube has no cap
// vertices (rings x sides); the point cache holds the y-up frames.
TEST(SceneCaches, ClosedLoopsWithYUpAreTheZUpFilesTurned) {
  const std::string body = R"(
[timeline]
frames = [1, 3]
[[skeleton]]
name = "s"
  [[skeleton.key]]
  frame = 1
  ring = { radius = 1, samples = 16 }
  [[skeleton.key]]
  frame = 3
  trefoil = { radius = 1, samples = 16 }
[[tube]]
name = "t"
skeleton = "s"
radius = 0.1
sides = 6
)";
  TempDir zdir, ydir;
  const scene::Scene z = scene::parse("version = 1\n" + body, "z.toml", ".");
  const scene::Scene y =
      scene::parse("version = 1\n[output]\nup_axis = \"y\"\n" + body, "y.toml", ".");
  ASSERT_EQ(y.up, morph::UpAxis::Y);
  const scene::Timelines tz = scene::buildTimelines(z), ty = scene::buildTimelines(y);
  for (int f = 1; f <= 3; ++f) {
    scene::writeFrame(z, tz, f, zdir.path.string(), false);
    scene::writeFrame(y, ty, f, ydir.path.string(), false);
  }
  EXPECT_EQ(scene::writeCaches(y, ydir.path.string()), 1u);
  const skin::PointCache c = skin::readPointCache(ydir.file("t.pc2"));
  ASSERT_EQ(c.info.frames, 3);
  for (int f = 1; f <= 3; ++f) {
    skin::Mesh mz, my;
    preview::readMesh(scene::frameName(zdir.path.string(), "t", f, "obj"), &mz);
    preview::readMesh(scene::frameName(ydir.path.string(), "t", f, "obj"), &my);
    // 16 samples, the last one the first again: 15 rings of 6 sides, no cap vertices
    ASSERT_EQ(mz.vertexCount(), 15u * 6u) << "frame " << f;
    ASSERT_EQ(my.vertexCount(), mz.vertexCount());
    ASSERT_EQ(std::size_t(c.info.points), my.vertexCount());
    double turned = 0, cached = 0;
    for (std::size_t i = 0; i < mz.vertexCount(); ++i) {
      const Vec3& p = mz.positions[i];
      turned = std::max(turned, (my.positions[i] - Vec3(p.x(), p.z(), -p.y())).norm());
      const float* q = &c.xyz[3 * ((f - 1) * c.info.points + i)];
      cached = std::max(cached, (my.positions[i] - Vec3(q[0], q[1], q[2])).norm());
    }
    EXPECT_LT(turned, 1e-5) << "frame " << f;
    EXPECT_LT(cached, 1e-6) << "frame " << f;
  }
}

TEST(SceneOutputs, UpAxisAndVelocityAreCheckedWhereTheyAreWritten) {
  for (const char* bad : {"up_axis = \"x\"", "velocity = \"density\"", "velocity = \"a b\""}) {
    const std::string text = std::string("version = 1\n[output]\n") + bad +
                             "\n[[skeleton]]\nname = \"s\"\n  [[skeleton.key]]\n  frame = 1\n"
                             "  line = { from = [0, 0, 0], to = [1, 0, 0] }\n";
    try {
      scene::parse(text, "bad.toml", ".");
      FAIL() << bad;
    } catch (const scene::SceneError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("bad.toml:3:", 0), 0u) << e.what();
    }
  }
}

}  // namespace
