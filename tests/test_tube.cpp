// Generalized cylinders (skin::buildTube): analytic oracles over the shared test curves.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include <tbb/global_control.h>
#include <tbb/task_group.h>

#include "fixtures.h"
#include "skelmorph/io/error.h"
#include "skelmorph/morph/blend.h"
#include "skelmorph/morph/closure.h"
#include "skelmorph/morph/error.h"
#include "skelmorph/morph/frames.h"
#include "skelmorph/morph/rotation.h"
#include "skelmorph/morph/shapes.h"
#include "skelmorph/preview/mesh_read.h"
#include "skelmorph/skin/error.h"
#include "skelmorph/skin/mesh_io.h"
#include "skelmorph/skin/tube.h"
#include "skelmorph/skin/tube_io.h"

using namespace skelmorph;

using namespace skin;
using morph::Curve;
using morph::Quat;
using preview::MeshFileInfo;
using preview::readMesh;
using preview::readMeshPositions;
namespace fs = std::filesystem;

namespace {
Curve curveOf(const std::vector<Vec3>& pts) {
  return Curve{pts, morph::computeFrames(pts, morph::FrameType::Rpaf)};
}

TubeOptions tubeOptions(double r, Profile profile = Profile::circle(16), Caps caps = Caps::Flat) {
  TubeOptions o;
  o.profile = std::move(profile);
  o.radius = morph::ScalarField::constant(r);
  o.caps = caps;
  return o;
}

// Distance from p to the line through a and b.
double lineDistance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 d = (b - a).normalized();
  return (p - a - (p - a).dot(d) * d).norm();
}
}  // namespace

TEST(Tube, StraightPrismVolume) {
  // A straight tube of M sides with flat caps is a prism: (M/2) sin(2 pi / M) r^2 L.
  const Curve c = curveOf(morph::lineCurve(Vec3(1, 2, 3), Vec3(4, -2, 15), 11));
  const double L = morph::polylineLength(c.points);
  for (int M : {3, 4, 8, 32})
    for (double r : {0.1, 1.0, 2.5}) {
      const Mesh m = buildTube(c, tubeOptions(r, Profile::circle(M)));
      const double expected = 0.5 * M * std::sin(2 * M_PI / M) * r * r * L;
      EXPECT_NEAR(signedVolume(m), expected, 1e-9 * expected) << M << " " << r;
    }
}

TEST(Tube, CappedTubesAreClosedAndOutward) {
  for (const auto& tc : fixtures::testCurves(40))
    for (Caps caps : {Caps::Flat, Caps::Round})
      for (const Profile& p : {Profile::circle(12), Profile::square()}) {
        const Mesh m = buildTube(curveOf(tc.points), tubeOptions(0.03, p, caps));
        const Topology t = topology(m);
        EXPECT_TRUE(t.closedOrientedManifold()) << tc.name;
        EXPECT_EQ(t.euler(), 2) << tc.name;
        EXPECT_GT(signedVolume(m), 0) << tc.name;
        // Roughly the prism volume: area times length.
        const double approx = p.area() * 0.03 * 0.03 * morph::polylineLength(tc.points);
        EXPECT_NEAR(signedVolume(m), approx, 0.1 * approx) << tc.name;
      }
  const Mesh open =
      buildTube(curveOf(fixtures::helix(20)), tubeOptions(0.1, Profile::circle(8), Caps::None));
  EXPECT_EQ(topology(open).boundaryEdges, 16u);
}

TEST(Tube, RingsSitOnTheSkeletonAndNormalsPointAway) {
  for (const auto& tc : fixtures::testCurves(40)) {
    const int M = 10;
    const Mesh m = buildTube(curveOf(tc.points), tubeOptions(0.05, Profile::circle(M), Caps::None));
    for (std::size_t i = 0; i < tc.points.size(); ++i) {
      Vec3 centroid = Vec3::Zero();
      for (int j = 0; j < M; ++j)
        centroid += m.positions[i * M + j] / M;
      EXPECT_LT((centroid - tc.points[i]).norm(), 1e-12) << tc.name << " ring " << i;
      for (int j = 0; j < M; ++j) {
        const Vec3 out = m.positions[i * M + j] - tc.points[i];
        EXPECT_GT(m.normals[i * M + j].cast<double>().dot(out.normalized()), 0.5) << tc.name;
      }
    }
  }
}

TEST(Tube, JointsAreMitred) {
  // At a bend every ring point is at distance r from both neighbouring edges' axes.
  for (double bend : {0.3, 1.0, M_PI / 2, 2.0}) {
    const std::vector<Vec3> pts{Vec3(0, 0, 0), Vec3(1, 0, 0),
                                Vec3(1 + std::cos(bend), std::sin(bend), 0)};
    const Mesh m = buildTube(curveOf(pts), tubeOptions(0.2, Profile::circle(24), Caps::None));
    for (int j = 0; j < 24; ++j) {
      const Vec3& p = m.positions[24 + j];
      EXPECT_NEAR(lineDistance(p, pts[0], pts[1]), 0.2, 1e-12) << bend;
      EXPECT_NEAR(lineDistance(p, pts[1], pts[2]), 0.2, 1e-12) << bend;
    }
  }
}

TEST(Tube, RoundCapIsAHalfSphere) {
  const Curve c = curveOf(morph::lineCurve(Vec3::Zero(), Vec3(0, 0, 3), 4));
  const double r = 0.7;
  TubeOptions o = tubeOptions(r, Profile::circle(96), Caps::Round);
  o.capRings = 48;
  const Mesh m = buildTube(c, o);
  const std::size_t tubeVerts = 4 * 96;
  for (std::size_t v = tubeVerts; v < m.vertexCount(); ++v) {
    const Vec3& p = m.positions[v];
    const Vec3 end = p.z() < 1.5 ? Vec3::Zero() : Vec3(0, 0, 3);
    EXPECT_NEAR((p - end).norm(), r, 1e-12);
    EXPECT_GT(m.normals[v].cast<double>().dot((p - end).normalized()), 0.999);
  }
  // Cylinder plus a sphere, polygonised: within 0.2 percent at this resolution.
  const double expected = M_PI * r * r * 3 + 4.0 / 3 * M_PI * r * r * r;
  EXPECT_NEAR(signedVolume(m), expected, 2e-3 * expected);
}

// A round cap's rings are at the latitudes phi_k = k pi / (2K), k = 1..K - 1,
// then the pole (K = capRings): rings spaced k / (K + 1) also lie on the hemisphere, so the
// test above lets them through; each ring's latitude is checked here, both ends.
TEST(Tube, RoundCapRingsAreAtEqualLatitudes) {
  const Curve c = curveOf(morph::lineCurve(Vec3::Zero(), Vec3(0, 0, 3), 4));
  const double r = 0.7;
  const int M = 12, K = 5;
  TubeOptions o = tubeOptions(r, Profile::circle(M), Caps::Round);
  o.capRings = K;
  const Mesh m = buildTube(c, o);
  std::vector<int> count[2] = {std::vector<int>(K + 1, 0), std::vector<int>(K + 1, 0)};
  for (std::size_t v = 4 * M; v < m.vertexCount(); ++v) {
    const Vec3& p = m.positions[v];
    const int end = p.z() < 1.5 ? 0 : 1;
    const double lift = end == 0 ? -p.z() : p.z() - 3;  // along the outward tangent
    const double k = std::asin(std::clamp(lift / r, -1.0, 1.0)) / (0.5 * M_PI) * K;
    const long nearest = std::lround(k);
    EXPECT_NEAR(k, double(nearest), 1e-9) << "vertex " << v << " at latitude " << k << " / " << K;
    if (nearest >= 1 && nearest <= K) ++count[end][nearest];
  }
  for (int end = 0; end < 2; ++end) {
    for (int k = 1; k < K; ++k)
      EXPECT_EQ(count[end][k], M) << "end " << end << ", ring " << k;
    EXPECT_GE(count[end][K], 1) << "end " << end << ": no pole";
  }
}

TEST(Tube, RadiusFieldScalesTheProfile) {
  const Curve c = curveOf(morph::lineCurve(Vec3::Zero(), Vec3(10, 0, 0), 11));
  TubeOptions o = tubeOptions(1.0, Profile::circle(8), Caps::None);
  o.radius = morph::ScalarField{{0.0, 1.0}, {1.0, 2.0}};
  const Mesh m = buildTube(c, o);
  for (int i = 0; i <= 10; ++i)
    for (int j = 0; j < 8; ++j)
      EXPECT_NEAR((m.positions[i * 8 + j] - c.points[i]).norm(), 1.0 + i / 10.0, 1e-12);
  o.radius.value[1] = 0.0;
  EXPECT_THROW(buildTube(c, o), InvalidOptions);
}

TEST(Tube, TwistTurnsTheSquare) {
  const std::vector<Vec3> pts = morph::lineCurve(Vec3::Zero(), Vec3(0, 0, 5), 6);
  const Mesh plain = buildTube(curveOf(pts), tubeOptions(1.0, Profile::square(), Caps::None));
  for (double phi : {0.3, 1.0, 2.5}) {
    // The twist field of a blend, separate mode: the frames turn by phi, the curve does not.
    const morph::Key k0{pts, morph::ScalarField::constant(phi)};
    const Curve twisted = morph::blend(k0, k0, 0.0);
    const Mesh m = buildTube(twisted, tubeOptions(1.0, Profile::square(), Caps::None));
    for (int i = 0; i < 6; ++i) {
      const Vec3 a = m.positions[i * 4] - pts[i], b = plain.positions[i * 4] - pts[i];
      const double angle = std::atan2(b.cross(a).dot(Vec3::UnitZ()), a.dot(b));
      EXPECT_NEAR(angle, phi, 1e-12) << i;
    }
  }
}

TEST(Tube, TightBendReport) {
  std::vector<TightBend> seen;
  TubeOptions o = tubeOptions(0.4, Profile::circle(12));
  o.onTightBend = [&](const TightBend& b) { seen.push_back(b); };
  buildTube(curveOf(fixtures::hairpin(40)), o);  // the hairpin's bend radius is 0.3
  ASSERT_FALSE(seen.empty());
  for (const TightBend& b : seen) {
    EXPECT_GT(b.radiusCurvature, 1.0);
    EXPECT_EQ(b.limitedTo, b.radius);
  }
  seen.clear();
  o.radius = morph::ScalarField::constant(0.5);
  buildTube(curveOf(fixtures::planarArc(40)), o);  // arc radius 2
  EXPECT_TRUE(seen.empty());
  // Limiting the radius brings r kappa below 1 at each reported vertex.
  o.radius = morph::ScalarField::constant(0.4);
  o.limitRadius = true;
  buildTube(curveOf(fixtures::hairpin(40)), o);
  ASSERT_FALSE(seen.empty());
  for (const TightBend& b : seen) {
    EXPECT_LT(b.limitedTo, b.radius);
    EXPECT_LT(b.limitedTo / b.radius * b.radiusCurvature, 1.0);
  }
}

TEST(Tube, LongCurvesBuildInParallelAlike) {
  // 6000 rings take the TBB path; the result is closed and every ring sits on its vertex.
  const std::vector<Vec3> pts = morph::helixCurve(1.0, 0.3, 40.0, 6000);
  const Mesh m = buildTube(curveOf(pts), tubeOptions(0.02, Profile::circle(6), Caps::Round));
  EXPECT_TRUE(topology(m).closedOrientedManifold());
  EXPECT_EQ(topology(m).euler(), 2);
  for (std::size_t i = 0; i < pts.size(); i += 97) {
    Vec3 centroid = Vec3::Zero();
    for (int j = 0; j < 6; ++j)
      centroid += m.positions[i * 6 + j] / 6.0;
    EXPECT_LT((centroid - pts[i]).norm(), 1e-12);
  }
  Mesh again;
  buildTube(curveOf(pts), tubeOptions(0.02, Profile::circle(6), Caps::Round), again);
  EXPECT_EQ(again.positions, m.positions);
  // One thread: the same mesh, to the bit, as the parallel build.
  Mesh serial;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    buildTube(curveOf(pts), tubeOptions(0.02, Profile::circle(6), Caps::Round), serial);
  }
  EXPECT_EQ(serial.positions, m.positions);
  EXPECT_EQ(serial.normals, m.normals);
  EXPECT_EQ(serial.triangles, m.triangles);
  EXPECT_EQ(serial.seamCorners, m.seamCorners);
}

TEST(Tube, SizeIsKnownBeforehandAndLimited) {
  const Curve c = curveOf(fixtures::helix(30));
  for (Caps caps : {Caps::None, Caps::Flat, Caps::Round})
    for (const Profile& p : {Profile::circle(7), Profile::square()}) {
      const TubeOptions o = tubeOptions(0.1, p, caps);
      const TubeSize size = tubeSize(c.points.size(), o);
      const Mesh m = buildTube(c, o);
      EXPECT_EQ(size.vertices, m.vertexCount());
      EXPECT_EQ(size.triangles, m.triangleCount());
    }
  TubeOptions o = tubeOptions(0.1, Profile::circle(8), Caps::None);
  o.maxTriangles = 29 * 8 * 2 - 1;  // one fewer than the tube needs
  Mesh out;
  try {
    buildTube(c, o, out);
    FAIL() << "a tube above maxTriangles was built";
  } catch (const InvalidOptions& e) {
    EXPECT_NE(std::string(e.what()).find("the tube would have 464 triangles"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(out.triangleCount(), 0u);  // refused before anything was allocated
  o.maxTriangles += 1;
  EXPECT_EQ(buildTube(c, o).triangleCount(), 464u);
}

TEST(Tube, SameTopologyOnEveryFrame) {
  const morph::Blender blender(morph::Key{fixtures::helix(30), {}},
                               morph::Key{fixtures::knotLike(30), {}});
  const Mesh first =
      buildTube(blender.evaluate(0.0), tubeOptions(0.1, Profile::circle(8), Caps::Round));
  for (double t : {0.25, 0.5, 1.0}) {
    const Mesh m =
        buildTube(blender.evaluate(t), tubeOptions(0.1, Profile::circle(8), Caps::Round));
    EXPECT_EQ(m.vertexCount(), first.vertexCount());
    EXPECT_EQ(m.triangles, first.triangles);
  }
}

TEST(Tube, UvFollowArcLength) {
  const Curve c = curveOf(fixtures::planarArc(30));
  const double L = morph::polylineLength(c.points);
  TubeOptions o = tubeOptions(0.2, Profile::circle(8), Caps::None);
  o.uvUnits = UvUnits::Normalized;
  const Mesh n = buildTube(c, o);
  EXPECT_FLOAT_EQ(n.uv.back().y(), 1.0f);
  EXPECT_FLOAT_EQ(n.uv.front().y(), 0.0f);
  EXPECT_FLOAT_EQ(n.uv[3].x(), 3.0f / 8);
  o.uvUnits = UvUnits::World;
  const Mesh w = buildTube(c, o);
  EXPECT_NEAR(w.uv.back().y(), L, 1e-5 * L);
  // The seam: the corners past the last column take u = perimeter * r, not 0.
  const double perimeter = o.profile.perimeter() * 0.2;
  EXPECT_NEAR(w.cornerUv(2 * 7, 1).x(), perimeter, 1e-6);
}

TEST(Profile, ValidationAndOrientation) {
  EXPECT_THROW(Profile::polygon({Vec2(0, 0), Vec2(1, 0)}), InvalidProfile);
  EXPECT_THROW(Profile::polygon({Vec2(0, 0), Vec2(1, 0), Vec2(1, 0), Vec2(0, 1)}), InvalidProfile);
  EXPECT_THROW(Profile::polygon({Vec2(0, 0), Vec2(1, 1), Vec2(1, 0), Vec2(0, 1)}),
               InvalidProfile);  // bow tie
  EXPECT_THROW(Profile::polygon({Vec2(0, 0), Vec2(1, 0), Vec2(2, 0)}), InvalidProfile);
  EXPECT_THROW(Profile::circle(2), InvalidOptions);
  const Profile cw = Profile::polygon({Vec2(0, 1), Vec2(1, 0), Vec2(0, -1), Vec2(-1, 0)});
  EXPECT_NEAR(cw.area(), 2.0, 1e-15);
  EXPECT_NEAR(Profile::square().area(), 2.0, 1e-15);
  // An L-shaped (non-convex) profile: ear clipping gives a closed cap.
  const Profile ell = Profile::polygon({Vec2(-0.5, -0.5), Vec2(0.5, -0.5), Vec2(0.5, -0.1),
                                        Vec2(-0.1, -0.1), Vec2(-0.1, 0.5), Vec2(-0.5, 0.5)});
  EXPECT_FALSE(ell.starShapedAboutOrigin());
  const Mesh m = buildTube(curveOf(fixtures::helix(20)), tubeOptions(0.1, ell));
  EXPECT_TRUE(topology(m).closedOrientedManifold());
  EXPECT_NEAR(signedVolume(m), ell.area() * 0.01 * morph::polylineLength(fixtures::helix(20)),
              0.05 * ell.area() * 0.01 * morph::polylineLength(fixtures::helix(20)));
}

// The writers' own layout, read without OpenMesh: binary sizes from the headers, and every
// OBJ face corner's texture coordinate equal to the mesh's (seam corners included).
TEST(MeshIo, FilesHoldExactlyTheMesh) {
  char tmpl[] = "/tmp/skelmorph-mesh-XXXXXX";
  const fs::path dir = ::mkdtemp(tmpl);
  TubeOptions o = tubeOptions(0.2, Profile::circle(10), Caps::Round);
  o.uvUnits = UvUnits::Normalized;
  const Mesh m = buildTube(curveOf(fixtures::knotLike(25)), o);
  std::size_t seamCorners = 0;
  for (std::uint8_t c : m.seamCorners)
    seamCorners += (c & 1) + (c >> 1 & 1) + (c >> 2 & 1);
  ASSERT_GT(seamCorners, 0u);
  const std::size_t nv = m.vertexCount(), nf = m.triangleCount();

  writeMesh((dir / "t.ply").string(), m);
  std::ifstream ply(dir / "t.ply", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(ply)), std::istreambuf_iterator<char>());
  const std::size_t body = bytes.find("end_header\n") + 11;
  const std::size_t plyVertices = fileVertices(m, io::Format::Ply).size();  // seams twice
  EXPECT_GT(plyVertices, nv);
  EXPECT_NE(bytes.find("element vertex " + std::to_string(plyVertices) + "\n"), std::string::npos);
  // Positions as floats by default (as DCC tools write PLY), as doubles on request.
  EXPECT_NE(bytes.find("property float x\n"), std::string::npos);
  EXPECT_EQ(bytes.size() - body, plyVertices * (3 * 4 + 3 * 4 + 2 * 4) + nf * (1 + 3 * 4));
  float x0f = 0;
  std::memcpy(&x0f, bytes.data() + body, 4);
  EXPECT_EQ(x0f, static_cast<float>(m.positions[0].x()));
  writeMesh((dir / "d.ply").string(), m, nullptr, morph::UpAxis::Z, Precision::Double);
  std::ifstream dply(dir / "d.ply", std::ios::binary);
  const std::string dbytes((std::istreambuf_iterator<char>(dply)),
                           std::istreambuf_iterator<char>());
  const std::size_t dbody = dbytes.find("end_header\n") + 11;
  EXPECT_NE(dbytes.find("property double x\n"), std::string::npos);
  EXPECT_EQ(dbytes.size() - dbody, plyVertices * (3 * 8 + 3 * 4 + 2 * 4) + nf * (1 + 3 * 4));
  double x0 = 0;
  std::memcpy(&x0, dbytes.data() + dbody, 8);
  EXPECT_EQ(x0, m.positions[0].x());  // doubles, bit for bit

  writeMesh((dir / "t.stl").string(), m);
  EXPECT_EQ(fs::file_size(dir / "t.stl"), 84 + 50 * nf);

  writeMesh((dir / "t.obj").string(), m);
  std::ifstream obj(dir / "t.obj");
  std::vector<Eigen::Vector2f> vt;
  std::size_t v = 0, vn = 0, faces = 0, corners = 0, wrong = 0;
  for (std::string line; std::getline(obj, line);) {
    std::istringstream in(line);
    std::string tag;
    in >> tag;
    if (tag == "v") ++v;
    if (tag == "vn") ++vn;
    if (tag == "vt") {
      float u = 0, w = 0;
      in >> u >> w;
      vt.emplace_back(u, w);
    }
    if (tag == "f") {
      for (int k = 0; k < 3; ++k) {
        std::string c;
        in >> c;
        int a = 0, t = 0, n = 0;
        ASSERT_EQ(std::sscanf(c.c_str(), "%d/%d/%d", &a, &t, &n), 3) << line;
        ++corners;
        wrong += a != m.triangles[faces][k] + 1 || n != a || t < 1 || std::size_t(t) > vt.size() ||
                 vt[t - 1] != m.cornerUv(faces, k);
      }
      ++faces;
    }
  }
  EXPECT_EQ(v, nv);
  EXPECT_EQ(vn, nv);
  EXPECT_GT(vt.size(), nv);  // the seam's own coordinates
  EXPECT_EQ(faces, nf);
  EXPECT_EQ(corners, 3 * nf);
  EXPECT_EQ(wrong, 0u);
  fs::remove_all(dir);
}

TEST(MeshIo, EveryFormatRoundTrips) {
  char tmpl[] = "/tmp/skelmorph-mesh-XXXXXX";
  const fs::path dir = ::mkdtemp(tmpl);
  const Mesh m = buildTube(curveOf(fixtures::knotLike(25)),
                           tubeOptions(0.2, Profile::circle(10), Caps::Round));
  for (const char* ext : {".obj", ".ply", ".off", ".stl", ".OBJ"}) {
    const std::string path = (dir / (std::string("tube") + ext)).string();
    writeMesh(path, m);
    Mesh back;
    const MeshFileInfo info = readMesh(path, &back);
    // PLY's UVs are per vertex: its seam vertices are written twice (after the others).
    EXPECT_EQ(info.vertices, std::string(ext) == ".ply" ? fileVertices(m, io::Format::Ply).size()
                                                        : m.vertexCount())
        << ext;
    EXPECT_EQ(info.faces, m.triangleCount()) << ext;
    if (std::string(ext) == ".obj" || std::string(ext) == ".ply") {
      EXPECT_TRUE(info.normals) << ext;
      EXPECT_TRUE(info.texcoords) << ext;
    }
    if (std::string(ext) != ".stl") {  // STL's reader merges and reorders vertices
      double d = 0;
      for (std::size_t v = 0; v < m.vertexCount(); ++v)
        d = std::max(d, (back.positions[v] - m.positions[v]).norm());
      EXPECT_LT(d, 1e-6) << ext;
    }
    EXPECT_NEAR(signedVolume(back), signedVolume(m), 1e-5 * signedVolume(m)) << ext;
  }
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir))
    files += e.is_regular_file();
  EXPECT_EQ(files, 5u);  // no temporaries, no material files
  EXPECT_THROW(writeMesh((dir / "no/such/dir/t.obj").string(), m), io::OutputError);
  EXPECT_THROW(writeMesh((dir / "t.fbx").string(), m), io::InputError);
  try {
    readMesh((dir / "missing.ply").string());
    FAIL();
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.ply"), std::string::npos);
  }
  fs::remove_all(dir);
}

// Large meshes are encoded in chunks on every thread while earlier chunks go to the
// file. The files are those of one thread, byte for byte, in every format; they read back
// to the mesh (the chunks in order, none lost or doubled); a stop in the middle of the
// writing leaves no file.
TEST(MeshIo, LargeMeshesAreWrittenInParallelAlike) {
  char tmpl[] = "/tmp/skelmorph-mesh-XXXXXX";
  const fs::path dir = ::mkdtemp(tmpl);
  // 6000 rings by 12 sides: 72 k vertices and 144 k triangles, 5 and 9 chunks of 16 Ki records.
  const std::vector<Vec3> pts = morph::helixCurve(1.0, 0.3, 40.0, 6000);
  TubeOptions o = tubeOptions(0.02, Profile::circle(12), Caps::Flat);
  o.uvUnits = UvUnits::Normalized;
  const Mesh m = buildTube(curveOf(pts), o);
  ASSERT_GT(m.triangleCount(), 8u << 14);
  auto bytesOf = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  for (const char* ext : {".obj", ".ply", ".off", ".stl"}) {
    const fs::path parallel = dir / (std::string("p") + ext),
                   serial = dir / (std::string("s") + ext);
    writeMesh(parallel.string(), m);
    {
      tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
      writeMesh(serial.string(), m);
    }
    EXPECT_EQ(bytesOf(parallel), bytesOf(serial)) << ext;
    if (std::string(ext) == ".stl") continue;  // STL's reader merges and reorders vertices
    Mesh back;
    const MeshFileInfo info = readMesh(parallel.string(), &back);
    EXPECT_EQ(info.faces, m.triangleCount()) << ext;
    double d = 0;
    for (std::size_t v = 0; v < m.vertexCount(); ++v)
      d = std::max(d, (back.positions[v] - m.positions[v]).norm());
    EXPECT_LT(d, 1e-6) << ext;
    std::size_t wrong = 0;
    for (std::size_t t = 0; t < m.triangleCount(); ++t)
      for (int k = 0; k < 3; ++k)
        wrong +=
            (back.positions[back.triangles[t][k]] - m.positions[m.triangles[t][k]]).norm() > 1e-6;
    EXPECT_EQ(wrong, 0u) << ext;
  }
  // A stop asked after a few of the writer's polls (one a chunk written): Interrupted, no file.
  struct StopAfter : io::Interrupter {
    mutable std::atomic<int> polls{0};
    bool stopRequested() const override { return ++polls > 4; }
  } stop;
  EXPECT_THROW(writeMesh((dir / "stopped.obj").string(), m, &stop), io::Interrupted);
  EXPECT_GT(stop.polls.load(), 4);
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir))
    files += e.is_regular_file();
  EXPECT_EQ(files, 8u);  // the eight above: nothing of the stopped one, no temporary
  fs::remove_all(dir);
}

// writeTube writes, without holding the mesh, what writeMesh writes of buildTube's
// mesh, byte for byte: open tubes with each cap (a centre fan, ear clipping, round caps), a
// closed loop (seamV), both UV units, every format, both axes and both PLY precisions; long
// enough for several chunks of the writers. The same refusals, with the same messages.
TEST(TubeIo, WrittenAsSweptIsTheMeshWrittenByteForByte) {
  char tmpl[] = "/tmp/skelmorph-tubeio-XXXXXX";
  const fs::path dir = ::mkdtemp(tmpl);
  auto bytesOf = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  const std::vector<Vec3> helix = morph::helixCurve(1.0, 0.3, 12.0, 4500);
  const std::vector<Vec3> loop = morph::ringCurve(2.0, 2000);
  const Curve open = curveOf(helix);
  const Curve closed{loop, morph::closedFrames(loop, morph::FrameType::Rpaf)};
  // Not star-shaped about the origin (the square beside it): its flat caps are ear-clipped.
  const Profile offset = Profile::polygon({{0.5, 0.5}, {1.5, 0.5}, {1.5, 1.5}, {0.5, 1.5}});
  ASSERT_FALSE(offset.starShapedAboutOrigin());
  struct Case {
    const char* name;
    const Curve& curve;
    TubeOptions options;
  };
  std::vector<Case> cases{
      {"flat", open, tubeOptions(0.05, Profile::circle(12), Caps::Flat)},
      {"round", open, tubeOptions(0.05, Profile::circle(9), Caps::Round)},
      {"none", open, tubeOptions(0.05, Profile::square(), Caps::None)},
      {"clipped", open, tubeOptions(0.05, offset, Caps::Flat)},
      {"loop", closed, tubeOptions(0.2, Profile::circle(10), Caps::Round)},
  };
  cases[1].options.capRings = 4;
  cases[2].options.uvUnits = UvUnits::Normalized;
  cases[4].options.closed = true;
  std::size_t compared = 0;
  for (const Case& c : cases) {
    const Mesh m = buildTube(c.curve, c.options);
    ASSERT_GT(m.vertexCount(), 1u << 14) << c.name;  // two chunks at least
    for (const char* ext : {".obj", ".ply", ".off", ".stl"})
      for (morph::UpAxis up : {morph::UpAxis::Z, morph::UpAxis::Y})
        for (Precision precision : {Precision::Float, Precision::Double}) {
          if (precision == Precision::Double && std::string(ext) != ".ply") continue;
          const std::string held = (dir / (std::string("held") + ext)).string(),
                            swept = (dir / (std::string("swept") + ext)).string();
          writeMesh(held, m, nullptr, up, precision);
          writeTube(swept, c.curve, c.options, up, precision);
          EXPECT_EQ(bytesOf(held), bytesOf(swept))
              << c.name << ext << (up == morph::UpAxis::Y ? " y-up" : "")
              << (precision == Precision::Double ? " double" : "");
          ++compared;
        }
  }
  EXPECT_EQ(compared, 5u * 10);
  // The tight bends are told alike.
  TubeOptions tight = tubeOptions(1.5);  // past the helix's radius of curvature
  int told = 0, toldHeld = 0;
  tight.onTightBend = [&](const TightBend&) { ++toldHeld; };
  const Mesh bent = buildTube(open, tight);
  tight.onTightBend = [&](const TightBend&) { ++told; };
  writeTube((dir / "bent.ply").string(), open, tight);
  EXPECT_GT(told, 0);
  EXPECT_EQ(told, toldHeld);
  // A radius past single precision: the same refusal, before any file.
  TubeOptions huge = tubeOptions(1e300);
  std::string heldError, sweptError;
  try {
    writeMesh((dir / "h.ply").string(), buildTube(open, huge));
  } catch (const io::InputError& e) {
    heldError = e.what();
  }
  try {
    writeTube((dir / "h.ply").string(), open, huge);
  } catch (const io::InputError& e) {
    sweptError = e.what();
  }
  EXPECT_NE(heldError.find("h.ply: vertex 0 is at ("), std::string::npos) << heldError;
  EXPECT_EQ(sweptError, heldError);
  EXPECT_FALSE(fs::exists(dir / "h.ply"));
  fs::remove_all(dir);
}

// checkMeshValues (the module's tube and TubeBuilder) reads a mesh that fits straight from
// its arrays and names the first bad value by the writers' scan: each kind of value, bad at a
// vertex past the first blocks, is found and named; FLT_MAX itself fits.
TEST(MeshIo, CheckMeshValuesNamesEachKindOfBadValue) {
  const TubeOptions o = tubeOptions(0.2, Profile::circle(64));
  const Mesh good = buildTube(curveOf(fixtures::helix(800)), o);
  ASSERT_GT(good.positions.size(), 40000u);
  ASSERT_FALSE(good.seamU.empty());
  const std::size_t v = good.positions.size() - 7;
  const double nan = std::nan(""), inf = INFINITY, fmax = std::numeric_limits<float>::max();
  EXPECT_NO_THROW(checkMeshValues(good, "t"));
  Mesh edge = good;
  edge.positions[v].y() = -fmax;
  EXPECT_NO_THROW(checkMeshValues(edge, "t"));
  auto message = [](const Mesh& m) {
    try {
      checkMeshValues(m, "t");
    } catch (const io::InputError& e) {
      return std::string(e.what());
    }
    return std::string("nothing refused");
  };
  const std::string at = "vertex " + std::to_string(v);
  for (double bad : {nan, inf, 3.5e38}) {
    Mesh m = good;
    m.positions[v].z() = bad;
    EXPECT_NE(message(m).find("t: " + at + " is at ("), std::string::npos) << message(m);
  }
  Mesh m = good;
  m.normals[v].x() = nan;
  EXPECT_EQ(message(m).find("t: the normal of " + at + " is not finite"), 0u) << message(m);
  m = good;
  m.uv[v].y() = inf;
  EXPECT_EQ(message(m).find("t: the texture coordinate of " + at), 0u) << message(m);
  m = good;
  m.seamU[v] = nan;
  EXPECT_EQ(message(m).find("t: the texture coordinate of " + at), 0u) << message(m);
  m = good;  // in a cancelled caller's context too (its scan is isolated: no block skipped)
  m.positions[v].x() = nan;
  tbb::task_group g;
  std::string inCancelled;
  g.run_and_wait([&] {
    g.cancel();
    inCancelled = message(m);
  });
  EXPECT_NE(inCancelled.find("t: " + at + " is at ("), std::string::npos) << inCancelled;
  m = good;  // the first bad one of two, wherever the blocks are scanned
  m.normals[v].x() = nan;
  m.normals[5].z() = inf;
  EXPECT_EQ(message(m).find("t: the normal of vertex 5 is not finite"), 0u) << message(m);
}

// What does not fit single precision is refused and no file is left (OBJ,
// OFF and STL check before the file is made, PLY as it encodes, its temporary then removed):
// a radius of 1e300 (positions), 1e38 (world-unit UVs past FLT_MAX), a NaN position.
TEST(MeshIo, NonFiniteOrHugeValuesAreRefusedBeforeWriting) {
  char tmpl[] = "/tmp/skelmorph-huge-XXXXXX";
  const fs::path dir = ::mkdtemp(tmpl);
  const Curve c = curveOf(fixtures::helix(10));
  TubeOptions o = tubeOptions(1e300);
  o.uvUnits = UvUnits::World;
  const Mesh huge = buildTube(c, o);
  for (const char* name : {"h.obj", "h.ply", "h.off", "h.stl"}) {
    const std::string path = (dir / name).string();
    try {
      writeMesh(path, huge);
      ADD_FAILURE() << name << " written";
    } catch (const io::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path + ": vertex 0 is at ("), std::string::npos)
          << e.what();
    }
  }
  // A bad value comes before a path that cannot be written, in PLY (checked as it encodes)
  // as in the others.
  for (const char* name : {"no/such/h.ply", "no/such/h.obj"})
    EXPECT_THROW(writeMesh((dir / name).string(), huge), io::InputError) << name;
  o = tubeOptions(1e38);
  o.uvUnits = UvUnits::World;
  EXPECT_THROW(writeMesh((dir / "u.obj").string(), buildTube(c, o)), io::InputError);
  o.uvUnits = UvUnits::Normalized;  // the same radius with UVs in [0, 1] fits
  EXPECT_NO_THROW(writeMesh((dir / "u.obj").string(), buildTube(c, o)));
  Mesh nan = buildTube(c, tubeOptions(0.1));
  nan.positions[7].y() = NAN;
  EXPECT_THROW(writeMesh((dir / "n.ply").string(), nan), io::InputError);
  // Which is named: the first bad position, else the first bad normal, else the first bad
  // texture coordinate (PLY checks them as it encodes, in parallel chunks; OBJ before).
  nan.positions[7].y() = 0;
  nan.uv[3].x() = NAN;
  nan.normals[5].z() = NAN;
  for (const char* name : {"n.ply", "n.obj"}) {
    const std::string path = (dir / name).string();
    try {
      writeMesh(path, nan);
      ADD_FAILURE() << name << " written";
    } catch (const io::InputError& e) {
      EXPECT_EQ(std::string(e.what()), path +
                                           ": the normal of vertex 5 is not finite; nothing "
                                           "is written (is a radius too large?)");
    }
  }
  nan.positions[nan.positions.size() - 1].x() = NAN;  // the last vertex, the last chunk
  EXPECT_THROW(
      try { writeMesh((dir / "n.ply").string(), nan); } catch (const io::InputError& e) {
        EXPECT_NE(std::string(e.what()).find(
                      ": vertex " + std::to_string(nan.positions.size() - 1) + " is at (nan"),
                  std::string::npos)
            << e.what();
        throw;
      },
      io::InputError);
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir))
    files += e.path().filename() == "u.obj" ? 0 : 1;
  EXPECT_EQ(files, 0u);  // nothing else, no temporaries
  fs::remove_all(dir);
}

// OpenMesh's OBJ reader drops, without a word, a vertex whose coordinate does not parse as a
// float (NaN, 1e39, a missing one): the vertices after it shift and, before this check, a point
// cache said "has 61 vertices". readMesh refuses it, naming the file and the line.
TEST(MeshIo, ObjVerticesOpenMeshWouldDropAreRefusedByLine) {
  char tmpl[] = "/tmp/skelmorph-objv-XXXXXX";
  const fs::path dir = ::mkdtemp(tmpl);
  const std::string path = (dir / "v.obj").string();
  const std::pair<const char*, const char*> cases[] = {
      {"v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n", "v.obj: line 2: vertex 2 has coordinate 'nan'"},
      {"# c\nv 0 0 0\nv 1 0 0\nv 0 1e39 0\nf 1 2 3\n", "line 4: vertex 3 has coordinate '1e39'"},
      {"v 0 0 0\nv 1 0 0\nv 0 1\nf 1 2 3\n", "line 3: vertex 3 has fewer than 3 coordinates"},
      {"v 0 0 0\nv 1 0 0\nv 0 -inf 0\nf 1 2 3\n", "vertex 3 has coordinate '-inf'"},
      // OpenMesh reads "0" of it and drops the vertex; strtof alone would take 8.
      {"v 0 0 0\nv 0x1p3 0 0\nv 0 1 0\nf 1 2 3\n", "line 2: vertex 2 has coordinate '0x1p3'"},
      // OpenMesh refuses the whole file at a texture coordinate it cannot read.
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0\nf 1 2 3\n", "line 4: a texture coordinate (vt) with"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt nan 0\nf 1 2 3\n", "line 4: texture coordinate 'nan'"},
  };
  for (const auto& [text, message] : cases) {
    std::ofstream(path) << text;
    for (int positionsOnly = 0; positionsOnly < 2; ++positionsOnly)  // point caches read so
      try {
        positionsOnly ? (void)readMeshPositions(path) : (void)readMesh(path);
        ADD_FAILURE() << text;
      } catch (const io::InputError& e) {
        EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
      }
  }
  std::ofstream(path) << "v 0 0 0 1\nv +1 0 0\nv 0 1e-40 3e38\t\r\nf 1 2 3\n";  // w, +, tiny
  Mesh back;
  EXPECT_EQ(readMesh(path, &back).vertices, 3u);
  EXPECT_EQ(readMeshPositions(path), back.positions);  // 1e-40: a subnormal float, alike
  EXPECT_EQ(back.positions[2].y(), double(1e-40f));
  // A line that starts with \v or \f is no vertex to OpenMesh (it trims spaces, tabs and line
  // ends only, then skips a line that starts with another space); CRLF, tabs, w, colours are.
  std::ofstream(path) << "v 0 0 0\n\vv 5 5 5\n\fv 6 6 6\n\t v 1 0 0\r\nv 0 1 0 1 0.5 0.5\n"
                         "vt 0.5 0.5 0\nf 1 2 3\n";
  EXPECT_EQ(readMesh(path, &back).vertices, 3u);
  EXPECT_EQ(readMeshPositions(path), back.positions);
  fs::remove_all(dir);
}

// The point caches' reader (readMeshPositions) gives the positions of OpenMesh's reader, in
// the file's order, caps (and a PLY's seam copies) included, bit for bit; an OBJ's are the
// written doubles rounded once to single precision (the text is their shortest round trip).
TEST(MeshIo, PointCachePositionsAreTheMeshReadersOwn) {
  char tmpl[] = "/tmp/skelmorph-pos-XXXXXX";
  const fs::path dir = ::mkdtemp(tmpl);
  const std::vector<Vec3> pts = morph::helixCurve(1.0, 0.3, 4.0, 300);
  for (const Caps caps : {Caps::Flat, Caps::Round}) {
    TubeOptions o = tubeOptions(0.05, Profile::circle(9), caps);
    o.uvUnits = UvUnits::Normalized;  // UVs that wrap: the writers copy the seam's vertices
    const Mesh m = buildTube(curveOf(pts), o);
    for (const char* ext : {".obj", ".ply"}) {
      const std::string path = (dir / (std::string("t") + ext)).string();
      writeMesh(path, m, nullptr, morph::UpAxis::Z, Precision::Double);
      Mesh back;
      readMesh(path, &back);
      const std::vector<Vec3> positions = readMeshPositions(path);
      const bool obj = std::string(ext) == ".obj";
      if (obj)  // OBJ copies the seam's texture coordinates (vt), PLY its vertices
        ASSERT_EQ(positions.size(), m.vertexCount());
      else
        ASSERT_GT(positions.size(), m.vertexCount());
      EXPECT_EQ(positions, back.positions) << ext;
      std::size_t rounded = 0;
      for (std::size_t v = 0; obj && v < m.vertexCount(); ++v)
        for (int k = 0; k < 3; ++k)
          rounded += positions[v][k] == double(float(m.positions[v][k]));
      if (obj) EXPECT_EQ(rounded, 3 * m.vertexCount());
    }
  }
  fs::remove_all(dir);
}

// Profiles have a point limit, and the simplicity check finds the same
// first crossing as all pairs would, in near-linear time (a fine non-star profile with a cap
// triangulated by ear clipping is quick; all pairs took about 20 s at 1e5 points).
TEST(Profile, CrossingsAndLimitsAtScale) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int round = 0; round < 40; ++round) {
    std::vector<Vec2> p(8 + round);
    for (Vec2& q : p)
      q = Vec2(u(rng), u(rng));
    long ra = -1, rc = -1;  // the first crossing by all pairs
    const std::size_t m = p.size();
    for (std::size_t a = 0; a < m && ra < 0; ++a)
      for (std::size_t c = a + 2; c < m && ra < 0; ++c) {
        if (a == 0 && c == m - 1) continue;
        const Vec2 A = p[a], B = p[a + 1], C = p[c], D = p[(c + 1) % m];
        auto cr = [](const Vec2& x, const Vec2& y) { return x.x() * y.y() - x.y() * y.x(); };
        const double d1 = cr(B - A, C - A), d2 = cr(B - A, D - A), d3 = cr(D - C, A - C),
                     d4 = cr(D - C, B - C);
        if ((d1 > 0) != (d2 > 0) && (d3 > 0) != (d4 > 0) && d1 && d2 && d3 && d4)
          ra = long(a), rc = long(c);
      }
    try {
      Profile::polygon(p);
      EXPECT_LT(ra, 0) << "round " << round;
    } catch (const InvalidProfile& e) {
      if (ra >= 0) {
        EXPECT_NE(std::string(e.what()).find("profile edges " + std::to_string(ra) + " and " +
                                             std::to_string(rc) + " cross"),
                  std::string::npos)
            << e.what();
      }
    }
  }
  // A fine gear, not star-shaped about the origin (shifted off it): simple, capped.
  const int n = 20000;  // 1e5 takes about 1 s (and minutes under ASan)
  std::vector<Vec2> gear(n);
  for (int j = 0; j < n; ++j) {
    const double a = 2 * M_PI * j / n, r = 1 + 0.05 * (j % 2);
    gear[j] = Vec2(r * std::cos(a) + 1.2, r * std::sin(a));
  }
  const Profile g = Profile::polygon(gear);
  EXPECT_FALSE(g.starShapedAboutOrigin());
  EXPECT_EQ(triangulatePolygon(g.points()).size(), std::size_t(n - 2));
  EXPECT_THROW(Profile::polygon(std::vector<Vec2>(kMaxProfilePoints + 1, Vec2(0, 0))),
               InvalidProfile);  // refused by its count before any check
  // A file: a byte order mark is skipped; past the limit, refused at the line.
  char tmpl[] = "/tmp/skelmorph-profile-XXXXXX";
  const fs::path dir = ::mkdtemp(tmpl);
  std::ofstream((dir / "bom.txt").string()) << "\xEF\xBB\xBF"
                                               "1 0\n0 1\n-1 0\n0 -1\n";
  EXPECT_EQ(Profile::fromFile((dir / "bom.txt").string()).size(), 4);
  {
    std::ofstream big((dir / "big.txt").string());
    for (int j = 0; j <= kMaxProfilePoints; ++j)
      big << std::cos(2 * M_PI * j / (n + 1)) << " " << std::sin(2 * M_PI * j / (n + 1)) << "\n";
  }
  try {
    Profile::fromFile((dir / "big.txt").string());
    ADD_FAILURE();
  } catch (const morph::ParseError& e) {
    EXPECT_EQ(e.line(), std::size_t(kMaxProfilePoints) + 1);
  }
  fs::remove_all(dir);
}

// A tube around a closed loop has no caps and closes on itself: watertight,
// oriented, Euler characteristic 0 (a torus), the volume of a torus, and texture
// coordinates that run on across both seams (no triangle spans the whole v or u range).
TEST(Tube, ClosedLoopsMakeTori) {
  const double R = 2.0, r = 0.3;
  const std::vector<Vec3> ring = morph::ringCurve(R, 200);
  for (UvUnits units : {UvUnits::World, UvUnits::Normalized}) {
    TubeOptions o = tubeOptions(r, Profile::circle(24), Caps::Round);
    o.closed = true;
    o.uvUnits = units;
    const Mesh m = buildTube(curveOf(ring), o);
    const Topology t = topology(m);
    EXPECT_TRUE(t.closedOrientedManifold());
    EXPECT_EQ(t.euler(), 0);
    EXPECT_EQ(m.vertexCount(), 200u * 24);
    EXPECT_EQ(tubeSize(ring.size(), o).triangles, m.triangleCount());
    // Pappus: the profile's area times the skeleton's length (a torus of 2 pi^2 R r^2 as the
    // polygons refine), within 0.5 %.
    const double pappus = o.profile.area() * r * r * morph::polylineLength(ring);
    EXPECT_NEAR(signedVolume(m), pappus, 0.005 * pappus);
    EXPECT_NEAR(pappus, 2 * M_PI * M_PI * R * r * r, 0.02 * pappus);
    const double vRange = units == UvUnits::World ? morph::polylineLength(ring) : 1.0;
    double worstV = 0, worstU = 0;
    for (std::size_t f = 0; f < m.triangleCount(); ++f)
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
          worstV = std::max(worstV, double(std::abs(m.cornerUv(f, a).y() - m.cornerUv(f, b).y())));
          worstU = std::max(worstU, double(std::abs(m.cornerUv(f, a).x() - m.cornerUv(f, b).x())));
        }
    EXPECT_LT(worstV, 2.0 * vRange / 200) << "a triangle spans the v seam";
    EXPECT_LT(worstU, 0.5 * (units == UvUnits::World ? 2 * M_PI * r : 1.0));
    // The files hold it: OBJ face corners carry the mesh's corner UVs (both seams).
    char tmpl[] = "/tmp/skelmorph-torus-XXXXXX";
    const fs::path dir = ::mkdtemp(tmpl);
    writeMesh((dir / "t.obj").string(), m);
    std::ifstream in(dir / "t.obj");
    std::vector<Eigen::Vector2f> vt;
    std::string line;
    std::size_t face = 0, wrong = 0;
    while (std::getline(in, line)) {
      std::istringstream s(line);
      std::string tag;
      s >> tag;
      if (tag == "vt") {
        float u, v;
        s >> u >> v;
        vt.push_back({u, v});
      } else if (tag == "f") {
        for (int k = 0; k < 3; ++k) {
          std::string c;
          s >> c;
          const std::size_t slash = c.find('/');
          const int ti = std::stoi(c.substr(slash + 1)) - 1;
          wrong += (vt[ti] - m.cornerUv(face, k)).norm() > 1e-6f;
        }
        ++face;
      }
    }
    EXPECT_EQ(face, m.triangleCount());
    EXPECT_EQ(wrong, 0u);
    MeshFileInfo info = readMesh((dir / "t.obj").string(), nullptr);
    EXPECT_EQ(info.vertices, m.vertexCount());
    fs::remove_all(dir);
  }
  // An open curve is refused as a closed tube.
  TubeOptions o = tubeOptions(r);
  o.closed = true;
  EXPECT_THROW(buildTube(curveOf(fixtures::helix(20)), o), InvalidOptions);
}

// Tubes around every in-between of a closed blend, measured as a user would look at
// them: every vertex at r from the skeleton (from its ring's edges, within 1 % of r) away
// from tight bends (which the tight-bend check reports), watertight, Euler characteristic 0:
// no torn or pinched ring at the seam.
TEST(Tube, ClosedBlendTubesAreRoundEverywhere) {
  const double r = 0.06;
  std::vector<Vec3> square, saddle;
  for (int k = 0; k < 64; ++k) {
    const double u = 2 * M_PI * k / 64;
    saddle.push_back(Vec3(1.2 * std::cos(u), 0.9 * std::sin(u), 0.45 * std::cos(2 * u)));
    square.push_back(
        Vec3(std::cos(u), std::sin(u), 0.3) /
        std::pow(std::pow(std::abs(std::cos(u)), 6) + std::pow(std::abs(std::sin(u)), 6), 1.0 / 6));
  }
  saddle.push_back(saddle[0]);
  square.push_back(square[0]);
  for (const auto& [a, b] : {std::pair{square, saddle},
                             std::pair{morph::ringCurve(2.0, 90), morph::trefoilCurve(2.0, 90)}}) {
    morph::BlendOptions bo;
    bo.closed = true;
    const morph::Blender blend({a, {}}, {b, {}}, bo);
    for (int f = 0; f <= 8; ++f) {
      const Curve c = blend.evaluate(f / 8.0);
      TubeOptions o = tubeOptions(r, Profile::circle(12), Caps::None);
      o.closed = true;
      std::vector<int> tight;
      o.onTightBend = [&](const TightBend& t) { tight.push_back(t.vertex); };
      const Mesh m = buildTube(c, o);
      const Topology t = topology(m);
      EXPECT_TRUE(t.closedOrientedManifold()) << f;
      EXPECT_EQ(t.euler(), 0) << f;
      const std::size_t n = c.points.size() - 1;
      double worst = 0;
      for (std::size_t v = 0; v < m.vertexCount(); ++v) {
        const std::size_t ring = (v / 12) % n;
        bool nearTight = false;
        for (int k : tight)
          nearTight = nearTight || std::min((ring + n - k) % n, (k + n - ring) % n) <= 2;
        if (nearTight) continue;
        // Distance to the lines of the ring's two edges (a mitred ring lies at r from both).
        double d = INFINITY;
        for (std::size_t i : {(ring + n - 1) % n, ring}) {
          const Vec3 p = c.points[i], e = (c.points[i + 1] - p).normalized();
          const Vec3 x = m.positions[v] - p;
          d = std::min(d, (x - x.dot(e) * e).norm());
        }
        worst = std::max(worst, std::abs(d - r) / r);
      }
      EXPECT_LT(worst, 0.01) << "frame " << f;
    }
  }
}

// One rule for the profile that the command line, scenes and the module name
// (skin::resolveProfile): the same Profile, point for point, as each built it before.
TEST(Profile, ResolvedByOneRule) {
  const auto same = [](const Profile& a, const Profile& b) {
    if (a.size() != b.size()) return false;
    for (int j = 0; j < a.size(); ++j)
      if (a.points()[j] != b.points()[j]) return false;
    return true;
  };
  ProfileChoice c;
  EXPECT_EQ(c.sides, TubeOptions{}.profile.size());
  EXPECT_TRUE(same(resolveProfile(c), Profile::circle(kDefaultSides)));
  c.sides = 5;
  EXPECT_TRUE(same(resolveProfile(c), Profile::circle(5)));
  c.rotation = 0.3;
  EXPECT_TRUE(same(resolveProfile(c), Profile::polygon(Profile::circle(5).points(), 0.3)));
  c.name = "square";
  EXPECT_TRUE(same(resolveProfile(c), Profile::polygon(Profile::square().points(), 0.3)));
  c.rotation = 0;
  EXPECT_TRUE(same(resolveProfile(c), Profile::square()));
  // A clockwise polygon, turned: what the scene's two steps (polygon, then turned) gave.
  const std::vector<Vec2> cw{{0, 1}, {1, -1}, {-1, -1}};
  c.polygon = cw;
  c.rotation = 0.7;
  EXPECT_TRUE(same(resolveProfile(c), Profile::polygon(Profile::polygon(cw).points(), 0.7)));
  // An empty polygon is refused, not taken for the circle.
  c.polygon = std::vector<Vec2>{};
  EXPECT_THROW(resolveProfile(c), InvalidProfile);
  c = ProfileChoice{};
  c.name = "/nonexistent/profile.txt";
  EXPECT_THROW(resolveProfile(c), io::InputError);
  for (int sides : {2, kMaxProfilePoints + 1}) {
    c = ProfileChoice{};
    c.sides = sides;
    c.polygon = cw;  // checked whatever the profile
    try {
      resolveProfile(c);
      ADD_FAILURE() << sides;
    } catch (const InvalidOptions& e) {
      EXPECT_EQ(std::string(e.what()),
                "sides must be in [3, 100000], got " + std::to_string(sides));
    }
  }
}

// The cap rings' limit (kMaxCapRings) is the library's: buildTube refuses more, as the
// command line, scenes and the module do.
TEST(Tube, CapRingsAreLimitedInTheLibrary) {
  EXPECT_NO_THROW(requireCapRings(kMaxCapRings, "cap_rings"));
  try {
    requireCapRings(kMaxCapRings + 1, "cap_rings");
    ADD_FAILURE();
  } catch (const InvalidOptions& e) {
    EXPECT_STREQ(e.what(), "cap_rings must be in [1, 10000], got 10001");
  }
  Curve c;
  c.points = {{0, 0, 0}, {1, 0, 0}, {2, 0.5, 0}};
  TubeOptions o;
  o.caps = Caps::Round;
  o.radius = morph::ScalarField::constant(0.1);
  o.profile = Profile::circle(3);
  o.capRings = kMaxCapRings;
  EXPECT_NO_THROW(buildTube(c, o));
  for (int rings : {0, kMaxCapRings + 1}) {
    o.capRings = rings;
    EXPECT_THROW(buildTube(c, o), InvalidOptions) << rings;
  }
}
