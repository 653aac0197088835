// Scenes' [[deform]] tables (docs/deform.md, "In scenes"): the user's mesh, bound once, follows a
// skeleton's blend; its files keep the input's topology, and the input comes back on the rest
// key's frame; point caches, records and --skip-existing as for tubes; bad tables refused
// with file:line:column.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "skelmorph/morph/curve.h"
#include "skelmorph/scene/caches.h"
#include "skelmorph/scene/deform.h"
#include "skelmorph/scene/edit.h"
#include "skelmorph/scene/run.h"
#include "skelmorph/scene/scene.h"
#include "skelmorph/skin/user_mesh.h"
#include "temp_files.h"

using namespace skelmorph;
using morph::Vec3;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A capsule-like tube of quads around the z axis from z = 0.1 to 3.9, radius 0.2 with a
// ripple: vertices, UVs (a seam column) and normals, written as the project writes numbers.
std::string tubeObj(int around = 16, int rings = 40) {
  std::ostringstream o;
  o.precision(17);
  o << "# a test tube\no body\n";
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j <= around; ++j) {
      const double a = 2 * kPi * (j % around) / around, z = 0.1 + 3.8 * i / (rings - 1);
      const double r = 0.2 * (1 + 0.1 * std::sin(7 * z));
      o << "v " << r * std::cos(a) << " " << r * std::sin(a) << " " << z << "\n";
    }
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j <= around; ++j)
      o << "vt " << double(j) / around << " " << double(i) / (rings - 1) << "\n";
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j <= around; ++j) {
      const double a = 2 * kPi * (j % around) / around;
      o << "vn " << std::cos(a) << " " << std::sin(a) << " 0\n";
    }
  for (int i = 0; i + 1 < rings; ++i)
    for (int j = 0; j < around; ++j) {
      const int v[4] = {i * (around + 1) + j + 1, i * (around + 1) + j + 2,
                        (i + 1) * (around + 1) + j + 2, (i + 1) * (around + 1) + j + 1};
      o << "f";
      for (int k : v)
        o << " " << k << "/" << k << "/" << k;
      o << "\n";
    }
  return o.str();
}

// A scene of a line (frame 1) blending to an arc (frame 5) with `deform` as its [[deform]].
std::string sceneText(const std::string& deform, const std::string& extra = "") {
  return "version = 1\n"
         "[timeline]\nframes = [1, 5]\n"
         "[output]\ncurves = \"obj\"\n" +
         extra +
         "[[skeleton]]\nname = \"spine\"\nsamples = 40\n"
         "  [[skeleton.key]]\n  frame = 1\n  line = { from = [0, 0, 0], to = [0, 0, 4] }\n"
         "  [[skeleton.key]]\n  frame = 5\n  arc = { radius = 2, angle = 2 }\n"
         "[[deform]]\n" +
         deform;
}

const std::string kDeform = "name = \"body\"\nskeleton = \"spine\"\nmesh = \"body.obj\"\n";

struct Folder {
  fixtures::TempDir dir{"deform"};
  std::string scene;
  explicit Folder(const std::string& deform = kDeform, const std::string& extra = "") {
    fixtures::spit(dir / "body.obj", tubeObj());
    scene = dir / "s.toml";
    fixtures::spit(scene, sceneText(deform, extra));
  }
  scene::RunReport run(bool skipExisting = false) const {
    scene::RunOptions o;
    o.out = dir / "out";
    o.skipExisting = skipExisting;
    o.threads = 2;
    return scene::run(scene::load(scene), o);
  }
};

// The distance from p to the polyline (world units).
double distanceTo(const std::vector<Vec3>& line, const Vec3& p) {
  double best = 1e300;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Vec3 e = line[i + 1] - line[i];
    const double u = std::clamp((p - line[i]).dot(e) / e.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (line[i] + u * e - p).norm());
  }
  return best;
}

struct Pc2 {
  std::int32_t points = 0, samples = 0;
  float start = 0;
  std::vector<float> data;
};
Pc2 readPc2(const std::string& path) {
  const std::string b = fixtures::slurp(path);
  Pc2 c;
  EXPECT_GE(b.size(), 32u);
  EXPECT_EQ(b.substr(0, 12), std::string("POINTCACHE2\0", 12));
  std::memcpy(&c.points, b.data() + 16, 4);
  std::memcpy(&c.start, b.data() + 20, 4);
  std::memcpy(&c.samples, b.data() + 28, 4);
  c.data.resize((b.size() - 32) / 4);
  std::memcpy(c.data.data(), b.data() + 32, c.data.size() * 4);
  return c;
}

}  // namespace

// On the rest key's frame the file is the input byte for byte and its positions the input's;
// on every frame the input's vertex and face counts; the PC2 holds every frame from the first.
TEST(SceneDeform, RestFrameIsTheInputAndTopologyIsKept) {
  const Folder f;
  const scene::RunReport r = f.run();
  ASSERT_TRUE(r.finished());
  const std::string input = fixtures::slurp(f.dir / "body.obj");
  EXPECT_EQ(fixtures::slurp(f.dir / "out/body.0001.obj"), input);
  const skin::UserMesh in = skin::readUserMesh(f.dir / "body.obj");
  double size = 0;
  for (const Vec3& p : in.positions)
    size = std::max(size, p.norm());
  const scene::PreparedScene p = scene::prepare(scene::load(f.scene));
  const scene::FrameResult rest = scene::evaluateFrame(p, 1);
  ASSERT_EQ(rest.deforms.count("body"), 1u);
  const scene::DeformedMesh& m = rest.deforms.at("body");
  ASSERT_EQ(m.positions.size(), in.positions.size());
  for (std::size_t v = 0; v < in.positions.size(); ++v)
    ASSERT_LE((m.positions[v] - in.positions[v]).norm(), 1e-12 * size) << v;
  for (int frame = 1; frame <= 5; ++frame) {
    const skin::UserMesh out =
        skin::readUserMesh(f.dir / ("out/body.000" + std::to_string(frame) + ".obj"));
    EXPECT_EQ(out.vertexCount(), in.vertexCount()) << frame;
    EXPECT_EQ(out.faceCount(), in.faceCount()) << frame;
    EXPECT_EQ(out.faceVertices, in.faceVertices) << frame;
  }
  EXPECT_NE(fixtures::slurp(f.dir / "out/body.0005.obj"), input);  // it moved
  const Pc2 c = readPc2(f.dir / "out/body.pc2");
  EXPECT_EQ(c.points, std::int32_t(in.vertexCount()));
  EXPECT_EQ(c.samples, 5);
  EXPECT_EQ(c.start, 1.0f);
  ASSERT_EQ(c.data.size(), 5 * 3 * in.vertexCount());
  const skin::UserMesh last = skin::readUserMesh(f.dir / "out/body.0005.obj");
  for (std::size_t v = 0; v < last.vertexCount(); v += 97)
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(c.data[(4 * in.vertexCount() + v) * 3 + k], float(last.positions[v][k]));
}

// Every vertex keeps its distance to the skeleton on every frame (the bend leaves room:
// curvature 0.5 times distance 0.22 at most).
TEST(SceneDeform, DistanceToTheSkeletonIsKept) {
  const Folder f;
  const scene::PreparedScene p = scene::prepare(scene::load(f.scene));
  const skin::UserMesh in = skin::readUserMesh(f.dir / "body.obj");
  const std::vector<Vec3> rest = scene::evaluateFrame(p, 1).curves.at("spine").points;
  for (int frame = 2; frame <= 5; ++frame) {
    const scene::FrameResult r = scene::evaluateFrame(p, frame);
    const std::vector<Vec3>& curve = r.curves.at("spine").points;
    const std::vector<Vec3>& moved = r.deforms.at("body").positions;
    double worst = 0, moving = 0;
    for (std::size_t v = 0; v < in.vertexCount(); ++v) {
      const double d0 = distanceTo(rest, in.positions[v]);
      worst = std::max(worst, std::abs(distanceTo(curve, moved[v]) - d0) / d0);
      moving = std::max(moving, (moved[v] - in.positions[v]).norm());
    }
    EXPECT_LE(worst, 2e-3) << "frame " << frame;
    EXPECT_GT(moving, 0.1) << "frame " << frame;  // the mesh did follow the bend
  }
}

// Bad tables: refused with the scene file's line and column of the key at fault.
TEST(SceneDeform, BadTablesNamePlaces) {
  struct Case {
    std::string deform, expect;
    int line;  // of the [[deform]] key at fault, counted in sceneText
  };
  const int at = 16;  // the line after "[[deform]]"
  const std::vector<Case> cases{
      {"name = \"body\"\nskeleton = \"tail\"\nmesh = \"body.obj\"\n", "skeleton 'tail'", at + 1},
      {"name = \"body\"\nskeleton = \"spine\"\nmesh = \"none.obj\"\n", "none.obj", at + 2},
      {kDeform + "object = \"head\"\n", "head", at + 3},
      {kDeform + "rest = 2\n", "rest", at + 3},
      {kDeform + "rest = -1\n", "rest", at + 3},
      {kDeform + "zone = 0\n", "zone", at + 3},
      {kDeform + "zone = -1.5\n", "zone", at + 3},
      {kDeform + "zone = nan\n", "zone must be finite", at + 3},
      {kDeform + "falloff = nan\n", "falloff must be finite", at + 3},
      {kDeform + "falloff = \"20%\"\n", "falloff is 20% of the zone, but the zone is inf", at + 3},
      {kDeform + "zone = 1\nfalloff = \"20 percent\"\n", "falloff is '20 percent'", at + 4},
      {kDeform + "format = \"stl\"\n", "format is 'stl'; expected one of 'obj', 'ply', 'off'",
       at + 3},
      {kDeform + "formats = []\n",
       "formats must be a non-empty array of names: 'obj', 'ply', 'off' (frame files), 'pc2', "
       "'mdd' (point caches)",
       at + 3},
      {kDeform + "formats = \"ply\"\n", "formats must be a non-empty array", at + 3},
      {kDeform + "formats = [\"ply\", \"fbx\"]\n",
       "formats is 'fbx'; expected one of 'obj', 'ply', 'off', 'pc2', 'mdd'", at + 3},
      {kDeform + "formats = [\"pc2\", \"ply\", \"pc2\"]\n", "formats names 'pc2' twice", at + 3},
      {kDeform + "format = \"obj\"\nformats = [\"ply\"]\n", "not both", at + 4},
      {"name = \"body\"\nskeleton = \"spine\"\nmesh = \"seam.obj\"\nformats = [\"obj\", \"off\"]\n",
       "cannot be written as off: ", at + 3},
      {kDeform + "radius = 1\n", "unknown key 'radius'", at + 3},
      {"name = \"spine\"\nskeleton = \"spine\"\nmesh = \"body.obj\"\n", "used twice", at},
  };
  for (const Case& c : cases) {
    const Folder f(c.deform);
    // vertex 2's corners have two texture coordinates: OBJ holds them, PLY and OFF do not
    fixtures::spit(f.dir / "seam.obj",
                   "v 0 0 0\nv 1 0 0\nv 1 1 1\nv 0 1 1\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                   "vt 0.5 0.5\nf 1/1 2/2 3/3\nf 1/1 3/5 4/4\n");
    try {
      scene::load(f.scene);
      ADD_FAILURE() << "accepted: " << c.deform;
    } catch (const scene::SceneError& e) {
      EXPECT_NE(std::string(e.what()).find(c.expect), std::string::npos) << e.what();
      EXPECT_EQ(e.line(), c.line) << e.what();
      EXPECT_GT(e.column(), 0) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind(f.scene + ":" + std::to_string(c.line) + ":", 0), 0u)
          << e.what();
    }
  }
}

// falloff = "50%" is half the zone, in world units once read (so the record, which hashes the
// falloff, holds the distance the files are made of): as falloff = 0.05, to the bit.
TEST(SceneDeform, FalloffAsAPercentageOfTheZone) {
  const Folder percent(kDeform + "zone = 0.1\nfalloff = \"50%\"\n"),
      world(kDeform + "zone = 0.1\nfalloff = 0.05\n");
  const scene::Scene a = scene::load(percent.scene), b = scene::load(world.scene);
  ASSERT_EQ(a.deforms.size(), 1u);
  EXPECT_EQ(a.deforms[0].options.falloff, b.deforms[0].options.falloff);
  EXPECT_FALSE(a.deforms[0].options.falloffOfZone);
}

// --skip-existing keeps the current deform files and rewrites them once the mesh changed.
TEST(SceneDeform, SkipExistingFollowsTheMeshFile) {
  const Folder f;
  const scene::RunReport first = f.run();
  ASSERT_TRUE(first.finished());
  EXPECT_EQ(first.written, 5u * 2 + 1);  // a curve and a mesh a frame, the PC2
  const scene::RunReport again = f.run(true);
  EXPECT_EQ(again.written, 0u);
  EXPECT_EQ(again.kept, 5u * 2 + 1);
  // The same size, another vertex: the mesh's bytes are in its files' records.
  std::string text = fixtures::slurp(f.dir / "body.obj");
  const std::size_t v = text.find("\nv ") + 3;
  text[v] = text[v] == '0' ? '1' : '0';
  fixtures::spit(f.dir / "body.obj", text);
  const scene::RunReport changed = f.run(true);
  ASSERT_TRUE(changed.finished());
  EXPECT_EQ(changed.kept, 5u);       // the curves
  EXPECT_EQ(changed.stale, 5u + 1);  // the meshes and their cache
  EXPECT_EQ(changed.written, 5u + 1);
  EXPECT_EQ(fixtures::slurp(f.dir / "out/body.0001.obj"), text);
}

// The up axis turns the files (and the cache) as it turns the tubes'; the rest frame's file
// is then the input turned, (x, y, z) written (x, z, -y).
TEST(SceneDeform, UpAxisTurnsTheFiles) {
  const Folder f(kDeform, "up_axis = \"y\"\n");
  ASSERT_TRUE(f.run().finished());
  const skin::UserMesh in = skin::readUserMesh(f.dir / "body.obj");
  const skin::UserMesh out = skin::readUserMesh(f.dir / "out/body.0001.obj");
  ASSERT_EQ(out.vertexCount(), in.vertexCount());
  for (std::size_t v = 0; v < in.vertexCount(); ++v)
    ASSERT_EQ(out.positions[v],
              Vec3(in.positions[v].x(), in.positions[v].z(), -in.positions[v].y()));
}

// A key's points replaced (scene/edit.h): the meshes whose rest is a key of that skeleton or
// of a child of it bound again, the others' bindings shared (a rest file's, another
// skeleton's); the frames those of prepare() of the edited scene, bit for bit.
TEST(SceneDeform, AKeyEditRebindsOnlyTheMeshesOnItsSkeleton) {
  const std::string more =
      kDeform +
      "[[skeleton]]\nname = \"tail\"\nparent = \"spine\"\nat = 0.5\nsamples = 20\n"
      "  [[skeleton.key]]\n  frame = 1\n  line = { from = [0, 0, 0], to = [1, 0, 0] }\n"
      "  [[skeleton.key]]\n  frame = 5\n  line = { from = [0, 0, 0], to = [1, 1, 0] }\n"
      "[[skeleton]]\nname = \"other\"\nsamples = 40\n"
      "  [[skeleton.key]]\n  frame = 1\n  line = { from = [0, 0, 0], to = [0, 0, 4] }\n"
      "  [[skeleton.key]]\n  frame = 5\n  arc = { radius = 3, angle = 1 }\n"
      "[[deform]]\nname = \"fin\"\nskeleton = \"tail\"\nmesh = \"body.obj\"\n"
      "[[deform]]\nname = \"filed\"\nskeleton = \"spine\"\nmesh = \"body.obj\"\n"
      "rest = \"rest.xyz\"\n"
      "[[deform]]\nname = \"twin\"\nskeleton = \"other\"\nmesh = \"body.obj\"\n";
  const Folder f(more);
  std::string rest;
  for (int i = 0; i < 40; ++i)
    rest += "0 0 " + std::to_string(4.0 * i / 39) + "\n";
  fixtures::spit(f.dir / "rest.xyz", rest);
  const scene::Scene s = scene::load(f.scene);
  ASSERT_EQ(s.skeletons[0].name, "spine");
  ASSERT_EQ(s.skeletons[1].name, "tail");
  const scene::PreparedScene p = scene::prepare(s);
  std::vector<Vec3> bent = s.skeletons[0].keys[0].points;  // the rest key of 'body'
  for (Vec3& v : bent)
    v.x() += 0.1 * std::sin(v.z());
  const scene::Scene e = scene::withKeyPoints(s, 0, 0, bent);
  const scene::PreparedScene r = scene::reprepare(p, e, 0), ref = scene::prepare(e);
  EXPECT_NE(r.deforms[0], p.deforms[0]);  // body, on the spine
  EXPECT_NE(r.deforms[1], p.deforms[1]);  // fin, on its child
  EXPECT_EQ(r.deforms[2], p.deforms[2]);  // filed: its rest is a file
  EXPECT_EQ(r.deforms[3], p.deforms[3]);  // twin: another skeleton
  for (double frame : {1.0, 2.5, 5.0}) {
    const scene::FrameResult a = scene::evaluateFrame(r, frame),
                             b = scene::evaluateFrame(ref, frame);
    for (const char* name : {"body", "fin", "filed", "twin"}) {
      EXPECT_EQ(a.deforms.at(name).positions, b.deforms.at(name).positions) << name << frame;
      EXPECT_EQ(a.deforms.at(name).normals, b.deforms.at(name).normals) << name << frame;
    }
  }
  // on the rest key's frame the mesh is its input: bound to the edited rest
  const skin::UserMesh in = skin::readUserMesh(f.dir / "body.obj");
  const scene::FrameResult one = scene::evaluateFrame(r, 1);
  for (std::size_t v = 0; v < in.positions.size(); v += 31)
    EXPECT_LE((one.deforms.at("body").positions[v] - in.positions[v]).norm(), 1e-9) << v;
}

namespace {

float asFloat(double x) {
  volatile float f = static_cast<float>(x);
  return f;
}

std::vector<std::string> names(const std::string& dir) {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.is_regular_file()) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

// formats = ["ply", "pc2"] on an OBJ: PLY frames (no OBJ), the input's faces, and on the rest
// frame its positions, normals and UVs as floats (the default precision); the PC2 the same
// bytes as the default outputs' (a cache is made of the frames in memory, whatever the frame
// files' format), its frames the PLY files' positions.
TEST(SceneDeform, FormatsPlyAndPc2OnAnObj) {
  const Folder plain, f(kDeform + "formats = [\"ply\", \"pc2\"]\n");
  ASSERT_TRUE(plain.run().finished());
  ASSERT_TRUE(f.run().finished());
  std::vector<std::string> files = names(f.dir / "out");
  EXPECT_EQ(files, (std::vector<std::string>{"body.0001.ply", "body.0002.ply", "body.0003.ply",
                                             "body.0004.ply", "body.0005.ply", "body.pc2",
                                             "spine.0001.obj", "spine.0002.obj", "spine.0003.obj",
                                             "spine.0004.obj", "spine.0005.obj"}));
  const skin::UserMesh in = skin::readUserMesh(f.dir / "body.obj");
  const skin::UserMesh rest = skin::readUserMesh(f.dir / "out/body.0001.ply");
  EXPECT_EQ(rest.faceOffsets, in.faceOffsets);
  EXPECT_EQ(rest.faceVertices, in.faceVertices);
  ASSERT_EQ(rest.vertexCount(), in.vertexCount());
  ASSERT_EQ(rest.uvs.size(), in.vertexCount());
  ASSERT_EQ(rest.normals.size(), in.vertexCount());
  for (std::size_t c = 0; c < in.faceVertices.size(); ++c) {
    const std::size_t v = std::size_t(in.faceVertices[c]);
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(rest.positions[v][k], asFloat(in.positions[v][k])) << v;
      EXPECT_EQ(rest.normals[v][k], asFloat(in.normals[std::size_t(in.cornerNormals[c])][k]));
    }
    for (int k = 0; k < 2; ++k)
      EXPECT_EQ(rest.uvs[v][k], asFloat(in.uvs[std::size_t(in.cornerUvs[c])][k])) << v;
  }
  EXPECT_EQ(fixtures::slurp(f.dir / "out/body.pc2"), fixtures::slurp(plain.dir / "out/body.pc2"));
  const Pc2 cache = readPc2(f.dir / "out/body.pc2");
  ASSERT_EQ(cache.samples, 5);
  for (int frame = 1; frame <= 5; ++frame) {
    const skin::UserMesh m =
        skin::readUserMesh(f.dir / ("out/body.000" + std::to_string(frame) + ".ply"));
    for (std::size_t v = 0; v < m.vertexCount(); ++v)
      for (int k = 0; k < 3; ++k)
        ASSERT_EQ(cache.data[(std::size_t(frame - 1) * m.vertexCount() + v) * 3 + std::size_t(k)],
                  float(m.positions[v][k]))
            << frame << " " << v;
  }
  // --skip-existing keeps them all
  const scene::RunReport again = f.run(true);
  EXPECT_EQ(again.written, 0u);
  EXPECT_EQ(again.kept, files.size());
}

// formats = ["pc2"]: the cache alone, no frame file, the same bytes as the default's; a farm's
// chunks then scene::writeCaches (skelmorph cache) make it again, from no frame file at all.
TEST(SceneDeform, FormatsCacheAlone) {
  const Folder plain, f(kDeform + "formats = [\"pc2\", \"mdd\"]\n");
  ASSERT_TRUE(plain.run().finished());
  ASSERT_TRUE(f.run().finished());
  EXPECT_EQ(names(f.dir / "out"),
            (std::vector<std::string>{"body.mdd", "body.pc2", "spine.0001.obj", "spine.0002.obj",
                                      "spine.0003.obj", "spine.0004.obj", "spine.0005.obj"}));
  const std::string pc2 = fixtures::slurp(plain.dir / "out/body.pc2");
  EXPECT_EQ(fixtures::slurp(f.dir / "out/body.pc2"), pc2);
  const scene::Scene s = scene::load(f.scene);
  for (long long k = 0; k < 2; ++k) {  // two chunks: neither writes the caches
    scene::RunOptions o;
    o.out = f.dir / "farm";
    o.chunk = scene::Chunk{k, 2};
    o.threads = 1;
    ASSERT_TRUE(scene::run(s, o).finished());
  }
  EXPECT_FALSE(std::filesystem::exists(f.dir / "farm/body.pc2"));
  EXPECT_EQ(scene::writeCaches(s, f.dir / "farm"), 2u);
  EXPECT_EQ(fixtures::slurp(f.dir / "farm/body.pc2"), pc2);
  EXPECT_EQ(fixtures::slurp(f.dir / "farm/body.mdd"), fixtures::slurp(f.dir / "out/body.mdd"));
}
