// A user mesh written into another format than its input's (skin::writeUserMeshAs): round
// trips through the files (positions, normals, texture coordinates and faces read back equal,
// within the float formatting of PLY's float properties), and the rule for what PLY and OFF
// cannot carry (one texture coordinate and one normal a vertex: refused otherwise, no file).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "skelmorph/io/error.h"
#include "skelmorph/skin/user_mesh.h"
#include "temp_files.h"

using namespace skelmorph;
using fixtures::spit;
using fixtures::TempDir;
using skin::Precision;
using skin::readUserMesh;
using skin::UserMesh;
using skin::Vec3;
using skin::writeUserMeshAs;
using Uv = std::array<double, 2>;

namespace {

const std::string kData = SKELMORPH_TEST_DATA;

// A strip of two quads, each vertex with its own vt and vn (numbers that are not short
// decimals, so the shortest round-trip text is exercised), a material, a group and an `l`.
const std::string kStrip =
    "# strip\nmtllib strip.mtl\no strip\nusemtl skin\n"
    "v 0 0 0\nv 1 0 0.1\nv 2 0 0.30000000000000004\nv 0 1 0\nv 1 1 0.7\nv 2 1 0.3333333333333333\n"
    "vt 0 0\nvt 0.5 0\nvt 1 0\nvt 0 1\nvt 0.5 1\nvt 0.1 0.9\n"
    "vn 0 0 1\nvn 0 0.6 0.8\nvn 0.6 0 0.8\nvn 0 0 1\nvn 0 -0.6 0.8\nvn 0.28 0.96 0\n"
    "g strip\nf 1/1/1 2/2/2 5/5/5 4/4/4\nf 2/2/2 3/3/3 6/6/6 5/5/5\nl 1 3\n";

float asFloat(double x) {
  volatile float f = static_cast<float>(x);
  return f;
}

Vec3 asFloats(const Vec3& p) {
  return Vec3(asFloat(p.x()), asFloat(p.y()), asFloat(p.z()));
}

// The per-vertex values of an OBJ's corners (each vertex's corners agree in these files).
template <class T>
std::vector<T> perVertex(const UserMesh& m, const std::vector<T>& values,
                         const std::vector<int>& corners) {
  std::vector<T> out(m.vertexCount());
  for (std::size_t c = 0; c < corners.size(); ++c)
    out[std::size_t(m.faceVertices[c])] = values[std::size_t(corners[c])];
  return out;
}

}  // namespace

TEST(UserMeshFormats, ObjKeepsEachCornersTextureCoordinateAndNormal) {
  TempDir dir("user-mesh-formats");
  spit(dir / "s.obj", kStrip);
  const UserMesh m = readUserMesh(dir / "s.obj");
  ASSERT_EQ(m.uvs.size(), 6u);
  EXPECT_EQ(m.uvs[5], (Uv{0.1, 0.9}));
  EXPECT_EQ(m.cornerUvs, (std::vector<int>{0, 1, 4, 3, 1, 2, 5, 4}));
  EXPECT_EQ(m.cornerNormals, (std::vector<int>{0, 1, 4, 3, 1, 2, 5, 4}));
  // PLY and OFF: a corner's are its vertex's.
  const UserMesh p = readUserMesh(kData + "/user_quads.ply");
  EXPECT_EQ(p.cornerNormals, p.faceVertices);
  EXPECT_TRUE(p.uvs.empty() && p.cornerUvs.empty());
}

// OBJ at rest written as PLY (doubles and floats) and OFF, read back: the same faces,
// positions, normals and texture coordinates (PLY's floats: the nearest floats); and back
// from each into OBJ, read again: the same once more.
TEST(UserMeshFormats, ObjToPlyAndOffRoundTripAtRest) {
  TempDir dir("user-mesh-formats");
  spit(dir / "s.obj", kStrip);
  const UserMesh m = readUserMesh(dir / "s.obj");
  const std::vector<Vec3> normals = perVertex(m, m.normals, m.cornerNormals);
  const std::vector<Uv> uvs = perVertex(m, m.uvs, m.cornerUvs);
  for (const char* ext : {"ply", "off"})
    for (const Precision precision : {Precision::Double, Precision::Float}) {
      const std::string out = dir / (std::string("s.") + ext);
      writeUserMeshAs(m, m.positions, &m.normals, out, morph::UpAxis::Z, precision);
      const UserMesh r = readUserMesh(out);
      const bool floats = ext == std::string("ply");
      const bool floatPositions = floats && precision == Precision::Float;
      EXPECT_EQ(r.faceOffsets, m.faceOffsets) << out;
      EXPECT_EQ(r.faceVertices, m.faceVertices) << out;
      ASSERT_EQ(r.vertexCount(), m.vertexCount()) << out;
      ASSERT_EQ(r.normals.size(), m.vertexCount()) << out;
      ASSERT_EQ(r.uvs.size(), m.vertexCount()) << out;
      for (std::size_t v = 0; v < m.vertexCount(); ++v) {
        EXPECT_EQ(r.positions[v], floatPositions ? asFloats(m.positions[v]) : m.positions[v]);
        EXPECT_EQ(r.normals[v], floats ? asFloats(normals[v]) : normals[v]) << out << " " << v;
        for (int k = 0; k < 2; ++k)
          EXPECT_EQ(r.uvs[v][k], floats ? double(asFloat(uvs[v][k])) : uvs[v][k]);
      }
      // And back into an OBJ: one vt and one vn a vertex, the same values.
      writeUserMeshAs(r, r.positions, &r.normals, dir / "back.obj", morph::UpAxis::Z);
      const UserMesh b = readUserMesh(dir / "back.obj");
      EXPECT_EQ(b.positions, r.positions);
      EXPECT_EQ(b.normals, r.normals);
      EXPECT_EQ(b.uvs, r.uvs);
      EXPECT_EQ(b.faceVertices, r.faceVertices);
      EXPECT_EQ(b.cornerUvs, r.faceVertices);
    }
}

// The files' axes: written in y up, read back in y up, the world positions again.
TEST(UserMeshFormats, UpAxisTurnsTheFileWrittenAnew) {
  TempDir dir("user-mesh-formats");
  spit(dir / "s.obj", kStrip);
  const UserMesh m = readUserMesh(dir / "s.obj");
  writeUserMeshAs(m, m.positions, nullptr, dir / "y.off", morph::UpAxis::Y);
  const UserMesh y = readUserMesh(dir / "y.off", std::nullopt, morph::UpAxis::Y);
  EXPECT_EQ(y.positions, m.positions);
  EXPECT_EQ(y.normals, perVertex(m, m.normals, m.cornerNormals));
  EXPECT_NE(readUserMesh(dir / "y.off").positions, m.positions);  // the file's are turned
}

// PLY and OFF hold one texture coordinate and one normal a vertex: a vertex whose corners
// disagree is refused, naming the file and the vertex, and no file is made; the same values
// under two vt lines, or an OBJ output, pass.
TEST(UserMeshFormats, PerCornerValuesPlyAndOffCannotHoldAreRefused) {
  TempDir dir("user-mesh-formats");
  const std::string v = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";
  struct Case {
    std::string text, expect;
  };
  const std::vector<Case> refused{
      // vertex 2 (from 0): vt 3 in the first face, vt 5 in the second (a UV seam)
      {v + "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 0.5 0.5\nf 1/1 2/2 3/3\nf 1/1 3/5 4/4\n",
       "vertex 2 (from 0, in file order) has, on its face corners, two different texture "
       "coordinates, vt 3 (1, 1) and vt 5 (0.5, 0.5)"},
      {v + "vt 0 0\nvt 1 0\nvt 1 1\nf 1/1 2/2 3/3\nf 1 3 4\n",
       "vertex 0 (from 0, in file order) has, on its face corners, a texture coordinate on some "
       "and none on others"},
      // a hard edge: vertex 0's corners have two normals
      {v + "vn 0 0 1\nvn 0 1 0\nf 1//1 2//1 3//1\nf 1//2 3//1 4//1\n",
       "vertex 0 (from 0, in file order) has, on its face corners, two different normals"},
      // normals on one face's vertices, none on the other's own vertex 3: no made-up 0 0 0
      {v + "vn 0 0 1\nf 1//1 2//1 3//1\nf 4 1 3\n",
       "(from 0, in file order) has, on its face corners, a normal on some and none on others"},
      {v + "v 2 2 0\nv 3 3 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf 4 5 6\n",
       "vertex 3 (from 0, in file order) has no normal on its face corners, vertex 0 has"},
  };
  for (const Case& c : refused) {
    spit(dir / "c.obj", c.text);
    const UserMesh m = readUserMesh(dir / "c.obj");
    for (const char* ext : {"ply", "off"}) {
      const std::string out = dir / (std::string("c.") + ext);
      try {
        writeUserMeshAs(m, m.positions, nullptr, out, morph::UpAxis::Z);
        ADD_FAILURE() << "written: " << c.text;
      } catch (const io::InputError& e) {
        const std::string what = e.what();
        EXPECT_EQ(what.rfind(dir / "c.obj: ", 0), 0u) << what;
        EXPECT_NE(what.find(c.expect), std::string::npos) << what;
        EXPECT_NE(what.find(std::string("a .") + ext + " file holds one"), std::string::npos);
      }
      EXPECT_FALSE(std::filesystem::exists(out)) << out;
      EXPECT_THROW(
          skin::requireCarried(m, ext == std::string("ply") ? io::Format::Ply : io::Format::Off),
          io::InputError);
    }
    EXPECT_NO_THROW(skin::requireCarried(m, io::Format::Obj));
  }
  // Two vt lines with the same numbers on one vertex's corners: one value, carried.
  spit(dir / "same.obj",
       v + "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvt 1 1\nf 1/1 2/2 3/3\nf 1/1 3/5 4/4\n");
  const UserMesh same = readUserMesh(dir / "same.obj");
  writeUserMeshAs(same, same.positions, nullptr, dir / "same.ply", morph::UpAxis::Z);
  EXPECT_EQ(readUserMesh(dir / "same.ply").uvs[2], (Uv{1, 1}));
}

// What the template writer refuses, the new files refuse too, before any file is made.
TEST(UserMeshFormats, BadValuesAreRefusedBeforeAnyFile) {
  TempDir dir("user-mesh-formats");
  spit(dir / "s.obj", kStrip);
  const UserMesh m = readUserMesh(dir / "s.obj");
  std::vector<Vec3> p = m.positions;
  p[3].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(writeUserMeshAs(m, p, nullptr, dir / "nan.ply", morph::UpAxis::Z), io::InputError);
  p[3].y() = 1e300;  // beyond a float: refused for float PLY, written as doubles
  EXPECT_THROW(writeUserMeshAs(m, p, nullptr, dir / "big.ply", morph::UpAxis::Z), io::InputError);
  EXPECT_FALSE(std::filesystem::exists(dir / "nan.ply"));
  EXPECT_FALSE(std::filesystem::exists(dir / "big.ply"));
  writeUserMeshAs(m, p, nullptr, dir / "big.ply", morph::UpAxis::Z, Precision::Double);
  EXPECT_EQ(readUserMesh(dir / "big.ply").positions[3].y(), 1e300);
  EXPECT_THROW(writeUserMeshAs(m, p, nullptr, dir / "x.stl", morph::UpAxis::Z), io::InputError);
}

// PLY and OFF carry what the mesh has, no more: an OBJ without `vn` and `vt` gives a PLY
// without nx ny nz and s t and an `OFF`; with `vt` only, s t and an `STOFF` (no made-up zero
// normals); `vn` lines no face uses are no normal of any vertex. Read back: the same.
TEST(UserMeshFormats, PlyAndOffCarryOnlyWhatTheObjHas) {
  TempDir dir("user-mesh-formats");
  const std::string v = "v 0 0 0\nv 1 0 0\nv 0 1 1\n";
  struct Case {
    std::string name, text, offHeader;
    bool normals, uvs;
  };
  const std::vector<Case> cases{
      {"plain", v + "f 1 2 3\n", "OFF", false, false},
      {"uv", v + "vt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n", "STOFF", false, true},
      {"normal", v + "vn 0 0 1\nvn 0 0 1\nvn 0 0 1\nf 1//1 2//2 3//3\n", "NOFF", true, false},
      {"unused-vn", v + "vn 0 0 1\nf 1 2 3\n", "OFF", false, false},
  };
  for (const Case& c : cases) {
    spit(dir / (c.name + ".obj"), c.text);
    const UserMesh m = readUserMesh(dir / (c.name + ".obj"));
    const std::string off = dir / (c.name + ".off"), ply = dir / (c.name + ".ply");
    writeUserMeshAs(m, m.positions, nullptr, off, morph::UpAxis::Z);
    writeUserMeshAs(m, m.positions, nullptr, ply, morph::UpAxis::Z);
    const std::string offText = fixtures::slurp(off), plyText = fixtures::slurp(ply);
    EXPECT_EQ(offText.substr(0, offText.find('\n')), c.offHeader) << c.name;
    const std::string header = plyText.substr(0, plyText.find("end_header"));
    EXPECT_EQ(header.find("property float nx") != std::string::npos, c.normals) << header;
    EXPECT_EQ(header.find("property float s\nproperty float t") != std::string::npos, c.uvs)
        << header;
    for (const std::string& out : {off, ply}) {
      const UserMesh r = readUserMesh(out);
      EXPECT_EQ(r.positions, m.positions) << out;
      EXPECT_EQ(r.normals.size(), c.normals ? m.vertexCount() : 0u) << out;
      EXPECT_EQ(r.uvs.size(), c.uvs ? m.vertexCount() : 0u) << out;
    }
  }
}

// The formats a user mesh is read from and written to, one table (skin::kUserMeshFormats):
// its names are the formats' extensions, and each path format is checked against it.
TEST(UserMeshFormats, OneTableOfFormats) {
  for (const auto& f : skin::kUserMeshFormats) {
    EXPECT_STREQ(f.name, io::extension(f.value));
    EXPECT_EQ(skin::requireUserMeshFormat(std::string("a.") + f.name, "mesh"), f.value);
  }
  try {
    skin::requireUserMeshFormat("out/a.stl", "output mesh");
    ADD_FAILURE() << "a.stl accepted";
  } catch (const io::InputError& e) {
    EXPECT_STREQ(e.what(),
                 "out/a.stl: unknown output mesh format '.stl' (expected .obj, .ply or .off)");
  }
}
