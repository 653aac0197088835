// The user's own mesh as a template (skin/user_mesh.h): every format read and written back
// byte for byte with its positions unchanged, moved positions read back equal, an OBJ object
// picked and renumbered, and every hostile input refused with its place and reason.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "skelmorph/io/error.h"
#include "skelmorph/skin/error.h"
#include "skelmorph/skin/user_mesh.h"
#include "temp_files.h"

using namespace skelmorph;
using fixtures::slurp;
using fixtures::spit;
using fixtures::TempDir;
using skin::readUserMesh;
using skin::UserMesh;
using skin::Vec3;
using skin::writeUserMesh;

namespace {

const std::string kData = SKELMORPH_TEST_DATA;

std::string data(const std::string& name) {
  return kData + "/" + name;
}

// Every position moved by a different amount (not representable exactly as the input's
// short decimals: the writer's shortest round-trip form is exercised).
std::vector<Vec3> moved(const std::vector<Vec3>& p) {
  std::vector<Vec3> out = p;
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] += Vec3(0.1 * double(i + 1), -1.0 / 3.0, std::sqrt(2.0) * double(i));
  return out;
}

// The floats nearest a point's coordinates.
Vec3 asFloats(const Vec3& p) {
  Vec3 out;
  for (int k = 0; k < 3; ++k) {
    volatile float f = static_cast<float>(p[k]);  // gcc 12 -O3 dropped a plain cast here
    out[k] = f;
  }
  return out;
}

// Normals turned by 90 degrees about z.
std::vector<Vec3> turned(const std::vector<Vec3>& n) {
  std::vector<Vec3> out;
  for (const Vec3& x : n)
    out.push_back(Vec3(-x.y(), x.x(), x.z()));
  return out;
}

void expectSameGeometry(const UserMesh& a, const UserMesh& b) {
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.normals, b.normals);
  EXPECT_EQ(a.normalVertex, b.normalVertex);
  EXPECT_EQ(a.faceOffsets, b.faceOffsets);
  EXPECT_EQ(a.faceVertices, b.faceVertices);
}

// The lines of a text, without the ones that start with one of `skip`.
std::vector<std::string> linesWithout(const std::string& text, std::vector<std::string> skip) {
  std::vector<std::string> out;
  std::size_t at = 0;
  while (at < text.size()) {
    std::size_t nl = text.find('\n', at);
    if (nl == std::string::npos) nl = text.size();
    const std::string line = text.substr(at, nl - at);
    bool drop = false;
    for (const std::string& s : skip)
      drop = drop || line.compare(0, s.size(), s) == 0;
    if (!drop) out.push_back(line);
    at = nl + 1;
  }
  return out;
}

// Reads `path`, writes it unchanged (byte for byte), moved and turned (read back equal, the
// other lines kept), then the moved file back with the input's positions: the input again.
// `floats`: the file stores positions as floats (read back as the nearest float).
void roundTrip(const std::string& path, const std::string& ext,
               const std::vector<std::string>& vertexTags, bool floats = false) {
  SCOPED_TRACE(path);
  TempDir dir("user-mesh");
  const UserMesh m = readUserMesh(path);
  const std::string same = dir / ("same." + ext), move = dir / ("moved." + ext),
                    back = dir / ("back." + ext);
  writeUserMesh(m, m.positions, &m.normals, same, morph::UpAxis::Z);
  EXPECT_EQ(slurp(same), slurp(path));
  const std::vector<Vec3> p = moved(m.positions), n = turned(m.normals);
  writeUserMesh(m, p, m.normals.empty() ? nullptr : &n, move, morph::UpAxis::Z);
  const UserMesh r = readUserMesh(move);
  for (std::size_t v = 0; v < p.size(); ++v) {
    const Vec3 e = floats ? asFloats(p[v]) : p[v];
    EXPECT_EQ(r.positions[v], e);
  }
  EXPECT_EQ(r.normals, n);
  EXPECT_EQ(r.faceVertices, m.faceVertices);
  EXPECT_EQ(r.normalVertex, m.normalVertex);
  if (!vertexTags.empty()) {
    EXPECT_EQ(linesWithout(slurp(move), vertexTags), linesWithout(slurp(path), vertexTags));
  }
  EXPECT_NE(slurp(move), slurp(path));
  writeUserMesh(r, m.positions, &m.normals, back, morph::UpAxis::Z);
  EXPECT_EQ(slurp(back), slurp(path));
}

}  // namespace

TEST(UserMesh, ObjKeepsPolygonsUvsNormalsAndObjects) {
  const UserMesh m = readUserMesh(data("user_two_objects.obj"));
  ASSERT_EQ(m.vertexCount(), 10u);
  EXPECT_EQ(m.positions[6], Vec3(3, 0, 0.25));
  ASSERT_EQ(m.faceCount(), 3u);  // a quad, a triangle, a pentagon; the `l` is not a face
  EXPECT_EQ(m.faceOffsets, (std::vector<std::size_t>{0, 4, 7, 12}));
  // The tail's negative indices are the vertices before them.
  EXPECT_EQ(m.faceVertices, (std::vector<int>{0, 1, 2, 3, 3, 2, 4, 5, 6, 7, 8, 9}));
  ASSERT_EQ(m.normals.size(), 2u);
  EXPECT_EQ(m.normals[1], Vec3(0.6, 0, 0.8));
  EXPECT_EQ(m.normalVertex, (std::vector<int>{0, 5}));  // the first corner using each
  roundTrip(data("user_two_objects.obj"), "obj", {"v ", "vn "});
}

TEST(UserMesh, UnchangedVerticesKeepTheirTextMovedOnesAreWrittenShortest) {
  TempDir dir("user-mesh");
  const std::string in = "v 0.50 1.0e0 -0 0.25 # colour\nv +2 0 0\nv 0 3 0\nf 1 2 3\n";
  spit(dir / "t.obj", in);
  const UserMesh m = readUserMesh(dir / "t.obj");
  writeUserMesh(m, m.positions, nullptr, dir / "same.obj", morph::UpAxis::Z);
  EXPECT_EQ(slurp(dir / "same.obj"), in);
  std::vector<Vec3> p = m.positions;
  p[0].x() = 0.1 + 0.2;  // 0.30000000000000004: the shortest form that reads back the same
  p[1].z() = 1.0 / 3.0;
  writeUserMesh(m, p, nullptr, dir / "moved.obj", morph::UpAxis::Z);
  EXPECT_EQ(slurp(dir / "moved.obj"),
            "v 0.30000000000000004 1 -0 0.25 # colour\nv 2 0 0.3333333333333333\nv 0 3 0\n"
            "f 1 2 3\n");
  EXPECT_EQ(readUserMesh(dir / "moved.obj").positions, p);
}

TEST(UserMesh, ObjObjectIsPickedRenumberedAndKeepsItsState) {
  TempDir dir("user-mesh");
  const UserMesh tail = readUserMesh(data("user_two_objects.obj"), std::string("Tail"));
  ASSERT_EQ(tail.vertexCount(), 5u);
  EXPECT_EQ(tail.positions[0], Vec3(2, 0, 0));
  EXPECT_EQ(tail.faceVertices, (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(tail.normalVertex, (std::vector<int>{0}));
  writeUserMesh(tail, tail.positions, nullptr, dir / "tail.obj", morph::UpAxis::Z);
  // The opening comment and mtllib, the object, the material, smoothing and group it takes
  // over from the lines before it, its own lines with positive indices.
  EXPECT_EQ(slurp(dir / "tail.obj"),
            "# skelmorph test mesh: two objects, a quad, a triangle and a pentagon\n"
            "mtllib user_two_objects.mtl\n"
            "o Tail\n"
            "usemtl skin\ns 1\ng body_front\n"
            "v 2 0 0\nv 3 0 0.25\nv 3 1 0.5\nv 2.5 1.5 0.75\nv 2 1 1\n"
            "vn 0.6 0 0.8\n"
            "g tail\n"
            "f 1//1 2//1 3//1 4//1 5//1 # the tail's end\n"
            "l 1 2\n");
  const UserMesh again = readUserMesh(dir / "tail.obj");
  expectSameGeometry(again, tail);

  const UserMesh body = readUserMesh(data("user_two_objects.obj"), std::string("Body"));
  EXPECT_EQ(body.vertexCount(), 5u);
  EXPECT_EQ(body.faceVertices, (std::vector<int>{0, 1, 2, 3, 3, 2, 4}));
  writeUserMesh(body, moved(body.positions), nullptr, dir / "body.obj", morph::UpAxis::Z);
  const std::string text = slurp(dir / "body.obj");
  EXPECT_EQ(text.find("Tail"), std::string::npos);
  EXPECT_NE(text.find("f 1/1/1 2/2/1 3/3/1 4/4/1\n"), std::string::npos);  // as it was
  EXPECT_EQ(readUserMesh(dir / "body.obj").positions, moved(body.positions));
}

TEST(UserMesh, ObjObjectNamesAreCheckedAsForCurves) {
  const std::string path = data("user_two_objects.obj");
  auto message = [&](const std::string& object) {
    try {
      readUserMesh(path, object);
    } catch (const io::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("Nope"), path + ": has no object 'Nope' (objects: 'Body', 'Tail')");
  EXPECT_EQ(message(""), path +
                             ": has no unnamed object with faces: the lines before its first 'o' "
                             "(line 3) hold none; objects: 'Body', 'Tail'");
  TempDir dir("user-mesh");
  spit(dir / "d.obj", "o A\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\no A\nv 0 0 1\n");
  EXPECT_THROW(
      {
        try {
          readUserMesh(dir / "d.obj", std::string("A"));
        } catch (const io::InputError& e) {
          EXPECT_EQ(std::string(e.what()),
                    dir / "d.obj" + ":6: two objects named 'A' (lines 1 and 6)");
          throw;
        }
      },
      io::InputError);
  // A file without `o` lines is one unnamed object.
  spit(dir / "u.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_EQ(readUserMesh(dir / "u.obj", std::string("")).faceCount(), 1u);
  EXPECT_THROW(readUserMesh(data("user_cube.off"), std::string("A")), io::InputError);
}

TEST(UserMesh, CrlfAndByteOrderMarkAreAccepted) {
  TempDir dir("user-mesh");
  std::string text = slurp(data("user_two_objects.obj")), crlf = "\xEF\xBB\xBF";
  for (char c : text)
    crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  spit(dir / "crlf.obj", crlf);
  const UserMesh m = readUserMesh(dir / "crlf.obj");
  expectSameGeometry(m, readUserMesh(data("user_two_objects.obj")));
  roundTrip(dir / "crlf.obj", "obj", {});
  writeUserMesh(m, moved(m.positions), nullptr, dir / "moved.obj", morph::UpAxis::Z);
  const std::string out = slurp(dir / "moved.obj");
  EXPECT_EQ(out.compare(0, 3, "\xEF\xBB\xBF"), 0);
  for (std::size_t i = 0; i < out.size(); ++i)
    if (out[i] == '\n') {
      ASSERT_TRUE(i > 0 && out[i - 1] == '\r') << "a bare line feed at " << i;
    }
}

TEST(UserMesh, OffAndNoffRoundTrip) {
  const UserMesh cube = readUserMesh(data("user_cube.off"));
  EXPECT_EQ(cube.vertexCount(), 8u);
  EXPECT_EQ(cube.faceCount(), 6u);
  EXPECT_TRUE(cube.normals.empty());
  roundTrip(data("user_cube.off"), "off", {});
  const UserMesh prism = readUserMesh(data("user_prism_normals.off"));
  EXPECT_EQ(prism.faceOffsets, (std::vector<std::size_t>{0, 3, 6, 10, 14, 18}));
  ASSERT_EQ(prism.normals.size(), 6u);
  EXPECT_EQ(prism.normals[5], Vec3(-0.5, 0.5, 0.7071067811865476));
  roundTrip(data("user_prism_normals.off"), "off", {});
}

namespace {

// The ascii PLY test mesh as binary: x y z float (little endian) or double (big endian),
// the other properties as declared, and an `edge` element after the faces.
std::string binaryPly(const UserMesh& m, bool bigEndian) {
  const char* type = bigEndian ? "double" : "float";
  std::string out = std::string("ply\nformat ") +
                    (bigEndian ? "binary_big_endian" : "binary_little_endian") + " 1.0\n" +
                    "element vertex 6\nproperty " + type + " x\nproperty " + type + " y\n" +
                    "property " + type + " z\nproperty float nx\nproperty float ny\n" +
                    "property float nz\nproperty uchar red\nproperty double quality\n" +
                    "element face 2\nproperty list uchar int vertex_indices\n" +
                    "property uchar flags\nelement edge 1\nproperty int vertex1\n" +
                    "property int vertex2\nend_header\n";
  auto put = [&](auto v) {
    char b[sizeof v];
    std::memcpy(b, &v, sizeof v);
    if (bigEndian)
      for (std::size_t k = 0; k < sizeof v / 2; ++k)
        std::swap(b[k], b[sizeof v - 1 - k]);
    out.append(b, sizeof v);
  };
  for (std::size_t v = 0; v < 6; ++v) {
    for (int k = 0; k < 3; ++k)
      bigEndian ? put(m.positions[v][k]) : put(float(m.positions[v][k]));
    for (int k = 0; k < 3; ++k)
      put(float(m.normals[v][k]));
    put(std::uint8_t(v * 7));
    put(double(v) / 8);
  }
  for (std::size_t f = 0; f < 2; ++f) {
    put(std::uint8_t(4));
    for (std::size_t c = m.faceOffsets[f]; c < m.faceOffsets[f + 1]; ++c)
      put(std::int32_t(m.faceVertices[c]));
    put(std::uint8_t(f + 7));
  }
  put(std::int32_t(0)), put(std::int32_t(5));
  return out;
}

}  // namespace

TEST(UserMesh, PlyAsciiAndBinaryRoundTripWithTheirOtherProperties) {
  const UserMesh m = readUserMesh(data("user_quads.ply"));
  ASSERT_EQ(m.vertexCount(), 6u);
  EXPECT_EQ(m.positions[2], Vec3(2, 0, 0.5));
  EXPECT_EQ(m.normals[2], Vec3(-0.6f, 0, 0.8f));  // float properties: as the float reads
  EXPECT_EQ(m.faceVertices, (std::vector<int>{0, 1, 4, 3, 1, 2, 5, 4}));
  roundTrip(data("user_quads.ply"), "ply", {}, true);
  TempDir dir("user-mesh");
  for (bool big : {false, true}) {
    SCOPED_TRACE(big ? "big endian doubles" : "little endian floats");
    const std::string path = dir / (big ? "be.ply" : "le.ply");
    spit(path, binaryPly(m, big));
    const UserMesh b = readUserMesh(path);
    EXPECT_EQ(b.positions, m.positions);  // the values are floats: exact either way
    EXPECT_EQ(b.faceVertices, m.faceVertices);
    roundTrip(path, "ply", {}, !big);
    // Moved: floats hold the float nearest (their shortest form reads back the same float).
    const std::vector<Vec3> p = moved(m.positions);
    writeUserMesh(b, p, nullptr, dir / "moved.ply", morph::UpAxis::Z);
    const UserMesh r = readUserMesh(dir / "moved.ply");
    for (std::size_t v = 0; v < p.size(); ++v) {
      const Vec3 e = big ? p[v] : asFloats(p[v]);  // (in EXPECT_EQ, gcc 12 kept p[v])
      EXPECT_EQ(r.positions[v], e);
    }
    EXPECT_EQ(r.normals, b.normals);
  }
}

TEST(UserMesh, UpAxisTurnsOnReadAndBackOnWrite) {
  TempDir dir("user-mesh");
  const UserMesh z = readUserMesh(data("user_prism_normals.off"));
  const UserMesh y = readUserMesh(data("user_prism_normals.off"), {}, morph::UpAxis::Y);
  for (std::size_t v = 0; v < z.vertexCount(); ++v) {
    EXPECT_EQ(morph::toUpAxis(y.positions[v], morph::UpAxis::Y), z.positions[v]);
    EXPECT_EQ(morph::toUpAxis(y.normals[v], morph::UpAxis::Y), z.normals[v]);
  }
  writeUserMesh(y, y.positions, &y.normals, dir / "y.off", morph::UpAxis::Y);
  EXPECT_EQ(slurp(dir / "y.off"), slurp(data("user_prism_normals.off")));
  // Written Z-up, the world positions appear as they are: vertex 3 (0 0 2 in Y-up) is 0 -2 0.
  writeUserMesh(y, y.positions, &y.normals, dir / "z.off", morph::UpAxis::Z);
  EXPECT_EQ(readUserMesh(dir / "z.off").positions[3], Vec3(0, -2, 0));
}

namespace {

// The message of the error reading `text` as the file `name`, or "no error".
std::string readError(const std::string& name, const std::string& text, std::string& path) {
  static TempDir dir("user-mesh-hostile");
  path = dir / name;
  spit(path, text);
  try {
    readUserMesh(path);
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "no error";
}

struct Hostile {
  const char* name;
  std::string text;
  const char* message;  // after "PATH"
};

std::string header(const char* format, const std::string& vertexCount, const std::string& faces) {
  return std::string("ply\nformat ") + format + " 1.0\nelement vertex " + vertexCount +
         "\nproperty float x\nproperty float y\nproperty float z\nelement face " + faces +
         "\nproperty list uchar int vertex_indices\nend_header\n";
}

std::string floats(std::initializer_list<float> values) {
  std::string out;
  for (float v : values)
    out.append(reinterpret_cast<const char*>(&v), 4);
  return out;
}

std::string face(std::initializer_list<int> corners) {
  std::string out(1, char(corners.size()));
  for (int c : corners)
    out.append(reinterpret_cast<const char*>(&c), 4);
  return out;
}

}  // namespace

TEST(UserMesh, HostileInputsAreRefusedWithWhereAndWhat) {
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  const std::string threeVertices = floats({0, 0, 0, 1, 0, 0, 0, 1, 0});
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<Hostile> cases = {
      {"range.obj", tri + "f 1 2 4\n",
       ":4: vertex index 4 in '4' refers to no vertex defined so far (3 defined)"},
      {"negative.obj", tri + "f -1 -2 -4\n",
       ":4: vertex index -4 in '-4' refers to no vertex defined so far (3 defined)"},
      {"zero.obj", tri + "f 0 1 2\n",
       ":4: bad vertex index in the corner '0'"
       " (expected v, v/vt, v//vn or v/vt/vn with indices from 1, or negative from the last)"},
      {"slash.obj", tri + "vt 0 0\nf /1/1 2 3\n",
       ":5: bad vertex index in the corner '/1/1'"
       " (expected v, v/vt, v//vn or v/vt/vn with indices from 1, or negative from the last)"},
      {"vt.obj", tri + "vt 0 0\nf 1/1 2/2 3/1\n",
       ":5: texture coordinate index 2 in '2/2' refers to no texture coordinate defined so far "
       "(1 defined)"},
      {"vn.obj", tri + "f 1//1 2//1 3//1\n",
       ":4: normal index 1 in '1//1' refers to no normal defined so far (0 defined)"},
      {"two.obj", tri + "f 1 2\n", ":4: an 'f' element needs at least 3 corners, got 2"},
      {"nan.obj", "v 0 nan 0\n", ":1: vertex 1 has coordinate 'nan', not a finite number"},
      {"inf.obj", "v 0 0 0\nv inf 0 0\n", ":2: vertex 2 has coordinate 'inf', not a finite number"},
      {"1e400.obj", "v 1e400 0 0\n", ":1: vertex 1 has coordinate '1e400', not a finite number"},
      {"vn-nan.obj", tri + "vn 0 0 nan\n",
       ":4: normal 1 has coordinate 'nan', not a finite number"},
      {"short.obj", "v 0 0\n", ":1: expected 'v x y z', got 2 numbers"},
      {"empty.obj", "", ": holds no vertex; nothing to deform"},
      {"comments.obj", "# nothing\n\n", ": holds no vertex; nothing to deform"},
      {"continued.obj", "v 0 0 \\\n0\n", ":1: line continuations ('\\') are not supported"},
      {"curv.obj", tri + "cstype bspline\n",
       ":4: free-form geometry ('cstype') is not supported in a mesh; convert it to polygons"},
      {"range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n",
       ":6: face 0 corner 2 refers to vertex '3', not one of the 3 vertices 0 to 2"},
      {"huge.off", "OFF\n2000000000 1 0\n0 0 0\n",
       ":2: the OFF announces 2000000000 vertices and 1 faces, more than a file of 25 bytes "
       "holds"},
      {"cut.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n", ": the OFF ends after vertex 2 of 4"},
      {"nan.off", "OFF\n1 0 0\nnan 0 0\n",
       ":3: vertex 0 has coordinate 'nan', not a finite number"},
      {"binary.off", "OFF BINARY\n", ":1: binary OFF is not supported; write it as text OFF"},
      {"4off.off", "4OFF\n",
       ":1: expected 'OFF' (or NOFF, COFF, STOFF...), got '4OFF': only 3D "
       "OFF files are read"},
      {"range.ply", header("ascii", "3", "1") + "0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n",
       ":13: face 0: corner 2 refers to vertex 9, not one of the 3 vertices 0 to 2"},
      {"nan.ply", header("ascii", "1", "0") + "0 nan 0\n",
       ":10: vertex 0 has y 'nan', not a finite number"},
      {"counts.ply", header("ascii", "1000000", "0") + "0 0 0\n",
       ": the element 'vertex' announces 1000000 records, more than the file holds"},
      {"int.ply", header("ascii", "3000000000", "0"),
       ":3: more vertices than a 32-bit index holds"},
      {"noend.ply", "ply\nformat ascii 1.0\nelement vertex 1\n",
       ": the PLY header has no 'end_header'"},
      {"cut-ascii.ply", header("ascii", "3", "1") + "0 0 0\n1 0 0\n",
       ": the PLY ends in vertex 2 of 3"},
      {"bin-counts.ply", header("binary_little_endian", "100000000", "1") + threeVertices,
       ": the element 'vertex' announces 100000000 records of at least 12 bytes, more than the "
       "36 bytes left in the file hold"},
      {"bin-cut.ply",
       header("binary_little_endian", "3", "2") + threeVertices + face({0, 1, 2}) + "\x03" +
           std::string(5, '\0'),
       ": the binary PLY ends in face 1 of 2"},
      {"bin-range.ply", header("binary_little_endian", "3", "1") + threeVertices + face({0, 1, 3}),
       ": face 0: corner 2 refers to vertex 3, not one of the 3 vertices 0 to 2"},
      {"bin-negative.ply",
       header("binary_little_endian", "3", "1") + threeVertices + face({0, -1, 2}),
       ": face 0: corner 1 refers to vertex -1, not one of the 3 vertices 0 to 2"},
      {"bin-two.ply", header("binary_little_endian", "3", "1") + threeVertices + face({0, 1}),
       ": face 0 has 2 corners; a face needs 3 or more"},
      {"bin-nan.ply", header("binary_little_endian", "2", "0") + floats({0, 0, 0, 1, nan, 0}),
       ": vertex 1 has a coordinate that is not finite"},
      {"noxyz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n",
       ":3: the element 'vertex' has no x, y and z"},
  };
  for (const Hostile& c : cases) {
    std::string path;
    const std::string message = readError(c.name, c.text, path);
    EXPECT_EQ(message, path + c.message) << c.name;
  }
}

TEST(UserMesh, LinesOver64MiBAreRefused) {
  std::string path;
  const std::string text = "v 0 0 0\n#" + std::string((std::size_t(64) << 20) + 1, 'x') + "\n";
  const std::string message = readError("long.obj", text, path);
  EXPECT_EQ(message, path + ":2: line is longer than 64 MiB; is this a mesh file?");
  // At the limit, a line is read.
  const std::string fits = "v 0 0 0\n#" + std::string((std::size_t(64) << 20) - 1, 'x') + "\n";
  EXPECT_EQ(readError("fits.obj", fits, path), "no error");
}

TEST(UserMesh, WritesRefuseBadValuesAndLeaveNothing) {
  TempDir dir("user-mesh");
  const UserMesh m = readUserMesh(data("user_quads.ply"));
  auto message = [&](const std::vector<Vec3>& p, const std::vector<Vec3>* n,
                     const std::string& path) {
    try {
      writeUserMesh(m, p, n, path, morph::UpAxis::Z);
    } catch (const io::Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::vector<Vec3> p = m.positions;
  p[3].y() = std::nan("");
  EXPECT_EQ(message(p, nullptr, dir / "a.ply"),
            dir / "a.ply" + ": vertex 3 is not finite (0, nan, 0); nothing is written");
  p[3].y() = 1e39;  // beyond the float properties
  EXPECT_EQ(message(p, nullptr, dir / "a.ply"),
            dir / "a.ply" +
                ": vertex 3 (0, 9.9999999999999994e+38, 0) is beyond single precision, which "
                "the file's float property holds; nothing is written");
  std::vector<Vec3> n = m.normals;
  n[5].x() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(message(m.positions, &n, dir / "a.ply"),
            dir / "a.ply" +
                ": normal 5 is not finite (inf, 0, 0.80000001192092896); nothing is "
                "written");
  EXPECT_EQ(dir.names().size(), 0u);
  EXPECT_THROW(writeUserMesh(m, {Vec3::Zero()}, nullptr, dir / "a.ply", morph::UpAxis::Z),
               skin::InvalidOptions);
  EXPECT_EQ(message(m.positions, nullptr, dir / "a.obj"),
            dir / "a.obj" + ": a mesh read from " + m.path + " is written as .ply, its own format");
  EXPECT_THROW(writeUserMesh(m, m.positions, nullptr, dir / "no/a.ply", morph::UpAxis::Z),
               io::OutputError);
  EXPECT_EQ(dir.names().size(), 0u);
}
