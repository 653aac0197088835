// .xyz and .obj polylines: round trips, errors with file:line, atomic writes.
#include <gtest/gtest.h>

#include "temp_files.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "fixtures.h"
#include "skelmorph/io/error.h"
#include "skelmorph/morph/curve_io.h"
#include "skelmorph/morph/error.h"

using namespace skelmorph;
using fixtures::TempDir;

using namespace morph;
namespace fs = std::filesystem;

namespace {
std::size_t fileCount(const fs::path& dir) {
  return static_cast<std::size_t>(
      std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}
}  // namespace

TEST(CurveIo, RoundTripIsExact) {
  TempDir dir{"curve-io"};
  std::mt19937 rng(3);
  const std::vector<Vec3> pts = fixtures::randomCurve(rng, 57);
  for (const char* name : {"c.xyz", "c.obj", "C.OBJ"}) {
    writePolyline(dir.file(name), pts);
    const std::vector<Vec3> back = readPolyline(dir.file(name));
    ASSERT_EQ(back.size(), pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i)
      EXPECT_EQ(back[i], pts[i]) << name << " " << i;
  }
  EXPECT_EQ(fileCount(dir.path), 3u);  // no temporaries left behind
}

TEST(CurveIo, CommentsBlanksAndCrlf) {
  std::istringstream in("# a curve\n\n1 2 3   # first\r\n\t4 5 6\r\n  \n7 8 9");
  const std::vector<Vec3> pts = readXyz(in, "mem.xyz");
  ASSERT_EQ(pts.size(), 3u);
  EXPECT_EQ(pts[2], Vec3(7, 8, 9));
}

TEST(CurveIo, MalformedLineNamesFileAndLine) {
  struct Case {
    const char* text;
    std::size_t line;
    const char* says;
  };
  for (const Case& c :
       {Case{"1 2 3\n4 5 6\n1 2 x\n", 3, "expected a number"},
        Case{"1 2 3\n4 5\n", 2, "expected three numbers"},
        Case{"1 2 3\n4 5 6 7\n", 2, "expected three numbers"},
        Case{"1 2 3\nnan 0 0\n", 2, "not finite"}, Case{"1 2 3\n4 5 inf\n", 2, "not finite"}}) {
    std::istringstream in(c.text);
    try {
      readXyz(in, "bad.xyz");
      FAIL() << "accepted: " << c.text;
    } catch (const ParseError& e) {
      EXPECT_EQ(e.line(), c.line) << c.text;
      EXPECT_EQ(e.file(), "bad.xyz");
      EXPECT_NE(std::string(e.what()).find("bad.xyz:" + std::to_string(c.line) + ": "),
                std::string::npos);
      EXPECT_NE(std::string(e.what()).find(c.says), std::string::npos) << e.what();
    }
  }
  std::istringstream one("1 2 3\n");
  EXPECT_THROW(readXyz(one, "one.xyz"), InvalidCurve);
  std::istringstream empty("");
  EXPECT_THROW(readXyz(empty, "empty.xyz"), InvalidCurve);
  std::istringstream binary(
      std::string("\x7f"
                  "ELF\x02\x01\x01\0\0\0",
                  10));
  EXPECT_THROW(readXyz(binary, "bin.xyz"), ParseError);
}

TEST(CurveIo, ObjPolylinesChainedInOrder) {
  // Exporters often write one 'l' per edge, not in order; negative indices are relative.
  std::istringstream in(
      "o curve\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 1 1 1\nl 3 4\nl 1 2\nl 2 3\nvn 0 0 1\n");
  const std::vector<Vec3> pts = readObj(in, "m.obj");
  ASSERT_EQ(pts.size(), 4u);
  EXPECT_EQ(pts[0], Vec3(0, 0, 0));
  EXPECT_EQ(pts[3], Vec3(1, 1, 1));
  std::istringstream rel("v 0 0 0\nv 1 0 0\nv 2 0 0\nl -3 -2 -1\n");
  EXPECT_EQ(readObj(rel, "r.obj").size(), 3u);
}

TEST(CurveIo, ObjErrors) {
  for (const char* text : {"v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 0\nl 1 2\nl 2 3\nl 2 4\n",  // branch
                           "v 0 0 0\nv 1 0 0\nl 1 5\n",                                  // index
                           "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n",                       // mesh
                           "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 0 0\nl 1 2\nl 3 4\n",         // gaps
                           "v 0 0\n"}) {
    std::istringstream in(text);
    EXPECT_THROW(readObj(in, "e.obj"), ParseError) << text;
  }
  std::istringstream idx("v 0 0 0\nv 1 0 0\nl 1 5\n");
  try {
    readObj(idx, "e.obj");
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 3u);
  }
}

TEST(CurveIo, MissingUnreadableAndUnknownFiles) {
  TempDir dir{"curve-io"};
  try {
    readPolyline(dir.file("missing.xyz"));
    FAIL();
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.xyz"), std::string::npos);
  }
  EXPECT_THROW(readPolyline(dir.file("curve.txt")), io::InputError);
  EXPECT_THROW(readPolyline(dir.path.string() + "/"), io::InputError);
  std::filesystem::create_directory(dir.file("folder.xyz"));
  try {
    readPolyline(dir.file("folder.xyz"));
    FAIL();
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("folder.xyz: is a directory"), std::string::npos);
  }
}

// An endless stream of one character, stored nowhere: a file without line breaks.
class EndlessBuf : public std::streambuf {
 public:
  EndlessBuf() { setg(block_, block_, block_ + sizeof block_); }

 private:
  int_type underflow() override {
    setg(block_, block_, block_ + sizeof block_);
    return traits_type::to_int_type(block_[0]);
  }
  char block_[1 << 16] = {};
};

TEST(CurveIo, LimitsRefuseHugeInputs) {
  // More points than kMaxCurvePoints: refused at the line that crosses the limit.
  std::string many;
  many.reserve(6 * (kMaxCurvePoints + 1));
  for (int i = 0; i <= kMaxCurvePoints; ++i)
    many += "0 0 0\n";
  for (bool obj : {false, true}) {
    std::istringstream in(obj ? std::string() : many);
    if (obj) {
      std::string v;
      v.reserve(8 * (kMaxCurvePoints + 1));
      for (int i = 0; i <= kMaxCurvePoints; ++i)
        v += "v 0 0 0\n";
      in.str(v);
    }
    try {
      obj ? readObj(in, "big.obj") : readXyz(in, "big.xyz");
      FAIL() << "accepted more than kMaxCurvePoints";
    } catch (const ParseError& e) {
      EXPECT_EQ(e.line(), std::size_t(kMaxCurvePoints) + 1);
      EXPECT_NE(std::string(e.what()).find("the largest curve accepted has 10000000"),
                std::string::npos)
          << e.what();
    }
  }
  // A line that never ends: refused once it passes the line limit, not when memory runs out.
  EndlessBuf endless;
  std::istream stream(&endless);
  try {
    readXyz(stream, "noline.xyz");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 1u);
    EXPECT_NE(std::string(e.what()).find("line is longer than 256 MiB"), std::string::npos);
  }
}

TEST(CurveIo, FailedWriteLeavesNothing) {
  TempDir dir{"curve-io"};
  const std::vector<Vec3> pts = fixtures::helix(5);
  EXPECT_THROW(writePolyline(dir.file("no/such/folder/c.xyz"), pts), io::OutputError);
  EXPECT_THROW(writePolyline(dir.file("c.ply"), pts), io::InputError);
  if (::geteuid() != 0) {  // root writes anywhere; the permission case needs a normal user
    fs::permissions(dir.path, fs::perms::owner_read | fs::perms::owner_exec);
    EXPECT_THROW(writePolyline(dir.file("c.xyz"), pts), io::OutputError);
    fs::permissions(dir.path, fs::perms::owner_all);
  }
  EXPECT_EQ(fileCount(dir.path), 0u);
  // Replacing an existing file is atomic: afterwards it holds the new curve only.
  writePolyline(dir.file("c.xyz"), fixtures::helix(9));
  writePolyline(dir.file("c.xyz"), pts);
  EXPECT_EQ(readPolyline(dir.file("c.xyz")).size(), 5u);
  EXPECT_EQ(fileCount(dir.path), 1u);
}

// Curves as DCC tools export them (docs/dcc.md): one 'l' per edge written, objects picked by
// name, NURBS / B-spline and Bezier curves evaluated, anything else refused at its line.
TEST(CurveIo, ObjCurvesAreWrittenOneEdgePerLine) {
  TempDir dir{"curve-io"};
  const std::vector<Vec3> pts = fixtures::knotLike(9);
  writePolyline(dir.file("c.obj"), pts);
  std::ifstream in(dir.file("c.obj"));
  std::size_t edges = 0;
  for (std::string line; std::getline(in, line);)
    if (line.rfind("l ", 0) == 0) {
      ++edges;
      EXPECT_EQ(line, "l " + std::to_string(edges) + " " + std::to_string(edges + 1));
    }
  EXPECT_EQ(edges, pts.size() - 1);
  EXPECT_EQ(readPolyline(dir.file("c.obj")), pts);
}

TEST(CurveIo, ObjObjectsArePickedByName) {
  const std::string text =
      "o First\nv 0 0 0\nv 1 0 0\nv 2 0 0\nl 1 2 3\n"
      "o Second Curve\nv 0 1 0\nv 0 2 0\nl 4 5\n"
      "o Mesh\nv 0 0 1\nv 1 0 1\nv 0 1 1\nf 6 7 8\n";
  std::istringstream a(text), b(text), none(text), missing(text);
  EXPECT_EQ(readObj(a, "m.obj", "First").size(), 3u);
  EXPECT_EQ(readObj(b, "m.obj", "Second Curve").back(), Vec3(0, 2, 0));
  try {
    readObj(none, "m.obj");
    FAIL();
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'First', 'Second Curve'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--object"), std::string::npos);
  }
  EXPECT_THROW(readObj(missing, "m.obj", "Third"), io::InputError);
  std::istringstream mesh(text);
  EXPECT_THROW(readObj(mesh, "m.obj", "Mesh"), ParseError);
}

// Two objects of one name: a name would pick the last silently; refused with both lines,
// whichever object is asked for.
TEST(CurveIo, ObjDuplicateObjectNamesAreRefused) {
  const std::string text =
      "o A\nv 0 0 0\nv 1 0 0\nl 1 2\no B\nv 0 1 0\no A\nv 0 2 0\nv 0 3 0\nl 4 5\n";
  for (const char* object : {"A", "B", ""}) {
    std::istringstream in(text);
    try {
      readObj(in, "d.obj", object);
      FAIL() << object;
    } catch (const ParseError& e) {
      EXPECT_EQ(e.line(), 7u);
      EXPECT_NE(std::string(e.what()).find("d.obj:7: two objects named 'A' (lines 1 and 7)"),
                std::string::npos)
          << e.what();
    }
  }
}

// The unnamed first object (the lines before any 'o') is picked by "" (it once could not
// be: "" meant no object given); a file whose lines before its first 'o' hold no
// curve is refused naming the file; without 'o' lines the whole file is the unnamed object.
TEST(CurveIo, ObjUnnamedFirstObjectIsPickedByAnEmptyName) {
  const std::string text = "v 0 0 0\nv 1 0 0\nv 2 0 0\nl 1 2 3\no B\nv 0 1 0\nv 0 2 0\nl 4 5\n";
  std::istringstream unnamed(text), named(text), neither(text);
  const std::vector<Vec3> p = readObj(unnamed, "u.obj", "");
  ASSERT_EQ(p.size(), 3u);
  EXPECT_EQ(p.back(), Vec3(2, 0, 0));
  EXPECT_EQ(readObj(named, "u.obj", "B").size(), 2u);
  try {
    readObj(neither, "u.obj");
    ADD_FAILURE();
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'' (unnamed), 'B'"), std::string::npos) << e.what();
  }
  std::istringstream none("v 0 0 0\no A\nv 1 0 0\nv 2 0 0\nl 2 3\n");
  try {
    readObj(none, "n.obj", "");
    ADD_FAILURE();
  } catch (const io::InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "n.obj: has no unnamed object with a curve ('l' or 'curv'): the lines before its "
              "first 'o' (line 2) hold none; objects with curves: 'A'");
  }
  std::istringstream whole("v 0 0 0\nv 1 0 0\nv 1 1 0\n"), lines("v 0 0 0\nv 1 0 0\nl 1 2\n");
  EXPECT_EQ(readObj(whole, "w.obj", "").size(), 3u);  // bare vertices, as with no object
  EXPECT_EQ(readObj(lines, "l.obj", "").size(), 2u);
  std::istringstream both("v 0 0 0\nv 1 0 0\nl 1 2\no\nv 0 1 0\nl 2 3\n");
  try {
    readObj(both, "b.obj", "");
    ADD_FAILURE();
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 4u) << e.what();
  }
  std::istringstream xyzLike("v 0 0 0\nv 1 0 0\nl 1 2\n");
  EXPECT_THROW(readObj(xyzLike, "x.obj", "Named"), io::InputError);
}

// A NURBS surface in another object is stepped over like faces (it once made
// "unsupported free-form statement"), trimming curves and 'con' too; a surface alone is
// no curve; a 'surf' without its 'end' is named.
TEST(CurveIo, ObjSurfacesElsewhereAreSteppedOver) {
  const std::string surf =
      "o S\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\ncstype bspline\ndeg 1 1\n"
      "curv2 0 1 1 2\nparm u 0 0 1 1\nend\n"
      "surf 0 1 0 1 1 2 3 4\nparm u 0 0 1 1\nparm v 0 0 1 1\ntrim 0 1 1\nsp 1\nend\ncon 1 0 1 1 2 "
      "0 1 1\n";
  std::istringstream in(surf + "o C\nv 0 0 1\nv 1 0 1\nv 2 1 1\nl 5 6 7\n");
  EXPECT_EQ(readObj(in, "s.obj", "C").size(), 3u);
  std::istringstream only(surf + "o C\nv 0 0 1\nv 1 0 1\nl 5 6\n");
  EXPECT_EQ(readObj(only, "s.obj").size(), 2u);  // the only object with a curve
  std::istringstream none(surf);
  EXPECT_THROW(readObj(none, "s.obj", "S"), ParseError);
  std::istringstream open("v 0 0 0\ncstype bspline\ndeg 1\nsurf 0 1 0 1 1 1 1 1\nparm u 0 1\n");
  try {
    readObj(open, "o.obj");
    ADD_FAILURE();
  } catch (const ParseError& e) {
    EXPECT_NE(std::string(e.what()).find("the 'surf' of line 4 has no 'end'"), std::string::npos)
        << e.what();
  }
}

// A clamped cubic B-spline with 4 control points is the cubic Bezier of those points;
// its ends are the end control points, and a degree 1 B-spline is its control polygon.
TEST(CurveIo, ObjBsplineAndBezierCurvesAreEvaluated) {
  const std::string cps = "v 0 0 0\nv 1 2 0\nv 3 2 0\nv 4 0 1\n";
  std::istringstream bspline("o NurbsCurve\n" + cps +
                             "cstype bspline\ndeg 3\ncurv 0.0 1.0 1 2 3 4\n"
                             "parm u 0 0 0 0 1 1 1 1\nend\n");
  std::istringstream bezier("o BezierCurve\n" + cps +
                            "cstype bezier\ndeg 3\ncurv 0 1 1 2 3 4\nend\n");
  const std::vector<Vec3> p = readObj(bspline, "n.obj"), q = readObj(bezier, "b.obj");
  ASSERT_EQ(p.size(), 17u);  // 16 samples per knot span, both ends
  ASSERT_EQ(q.size(), 17u);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double t = double(i) / 16;
    const Vec3 exact = std::pow(1 - t, 3) * Vec3(0, 0, 0) +
                       3 * t * (1 - t) * (1 - t) * Vec3(1, 2, 0) +
                       3 * t * t * (1 - t) * Vec3(3, 2, 0) + t * t * t * Vec3(4, 0, 1);
    EXPECT_LT((p[i] - exact).norm(), 1e-12) << i;
    EXPECT_LT((q[i] - exact).norm(), 1e-12) << i;
  }
  // Rational: a quarter circle as a quadratic with the middle weight sqrt(1/2).
  std::istringstream circle(
      "v 1 0 0 1\nv 1 1 0 0.7071067811865476\nv 0 1 0 1\n"
      "cstype rat bspline\ndeg 2\ncurv 0 1 1 2 3\nparm u 0 0 0 1 1 1\nend\n");
  for (const Vec3& x : readObj(circle, "r.obj"))
    EXPECT_NEAR(x.norm(), 1.0, 1e-12);
  std::istringstream linear(
      "v 0 0 0\nv 1 0 0\nv 1 1 0\ncstype bspline\ndeg 1\n"
      "curv 0 2 1 2 3\nparm u 0 0 1 2 2\nend\n");
  const std::vector<Vec3> l = readObj(linear, "l.obj");
  EXPECT_EQ(l.front(), Vec3(0, 0, 0));
  EXPECT_EQ(l[16], Vec3(1, 0, 0));
  EXPECT_EQ(l.back(), Vec3(1, 1, 0));
}

TEST(CurveIo, ObjFreeFormErrorsNameTheLine) {
  const std::string cps = "v 0 0 0\nv 1 2 0\nv 3 2 0\nv 4 0 1\n";
  const std::pair<const char*, std::size_t> cases[] = {
      {"cstype bspline\ndeg 3\ncurv 0 1 1 2 3 4\nparm u 0 0 0 1 1 1\nend\n", 7},  // knots
      {"cstype cardinal\n", 5},                                                   // type
      {"cstype bspline\ndeg 3\ncurv 0 1 1 2 3 4\nparm u 0 0 0 0 1 1 1 1\n", 8},   // no end
      {"cstype bspline\ndeg 3\nsurf 0 1 0 1 1 2 3 4\n", 7},                       // no end
      {"curv 0 1 1 2 3 4\n", 5},                                                  // no cstype
      {"cstype bezier\ndeg 2\ncurv 0 1 1 2 3 4\nend\n", 7},                       // 1 + 2k
  };
  for (const auto& [body, line] : cases) {
    std::istringstream in(cps + body);
    try {
      readObj(in, "f.obj");
      ADD_FAILURE() << body;
    } catch (const ParseError& e) {
      EXPECT_EQ(e.line(), line) << body << e.what();
    }
  }
  // Decreasing knots name their 'parm' line (not the 'curv' line) and the
  // two knots; small numbers print as such, not "0.000000".
  const std::pair<const char*, const char*> messages[] = {
      {"cstype bspline\ndeg 1\ncurv 0 1 1 2\nparm u 0 0\nparm u 1 0.5\nend\n",
       "f.obj:10: the knots of 'parm u' decrease: knot 4 is 0.5, after 1 (the 'curv' of line 8)"},
      {"cstype bspline\ndeg 1\ncurv 0 1 1 2\nparm u 0 0 0.30000001 0.3\nend\n",
       "f.obj:9: the knots of 'parm u' decrease: knot 4 is 0.3, after 0.30000001"},
      {"cstype bspline\ndeg 1\ncurv 0 1 1 2\nparm u 0 0 1e-7 1e-7\nend\n",
       "f.obj:8: the parameter range of 'curv' (0 to 1) must lie in [0, 1e-07] and increase"},
      {"cstype rat bspline\ndeg 1\ncurv 0 1 1 5\nparm u 0 0 1 1\nend\n",
       "control point 5 has weight -1e-09; expected > 0"},
  };
  for (const auto& [body, text] : messages) {
    std::istringstream in(cps + "v 1 1 1 -1e-9\n" + body);
    try {
      readObj(in, "f.obj");
      ADD_FAILURE() << body;
    } catch (const ParseError& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  }
}

// A byte order mark is skipped, "+-1" is not a number, and an OBJ edge given
// twice or joining a vertex to itself is named as such (not as "the polyline is closed").
TEST(CurveIo, BomSignsAndBadEdgesAreReadRight) {
  std::istringstream bom(
      "\xEF\xBB\xBF"
      "0 0 0\n1 0 0\n1 1 0\n");
  EXPECT_EQ(readXyz(bom, "b.xyz").size(), 3u);
  std::istringstream bomObj(
      "\xEF\xBB\xBF"
      "v 0 0 0\nv 1 0 0\nl 1 2\n");
  EXPECT_EQ(readObj(bomObj, "b.obj").size(), 2u);
  std::istringstream plus("+1 0 0\n1 0 +2e0\n");
  EXPECT_EQ(readXyz(plus, "p.xyz")[0].x(), 1.0);
  for (const char* bad : {"+-1 0 0\n1 0 0\n", "++1 0 0\n1 0 0\n", "1 0 0\n1 +-0 0\n"}) {
    std::istringstream in(bad);
    EXPECT_THROW(readXyz(in, "p.xyz"), ParseError) << bad;
  }
  auto message = [](const char* text) {
    std::istringstream in(text);
    try {
      readObj(in, "e.obj");
    } catch (const ParseError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message("v 0 0 0\nv 1 0 0\nv 1 1 0\nl 1 2\nl 1 2\n"),
            "e.obj:5: the edge 1-2 is given twice (first on line 4)");
  EXPECT_EQ(message("v 0 0 0\nv 1 0 0\nl 2 1\nl 1 2\n"),
            "e.obj:4: the edge 1-2 is given twice (first on line 3)");
  EXPECT_EQ(message("v 0 0 0\nv 1 0 0\nl 1 1\n"),
            "e.obj:3: the 'l' element joins vertex 1 to itself (a zero-length edge)");
}

// A closed OBJ polyline is a loop (first point repeated at the end, in the order of
// the first 'l'); written back it is a loop again, with its vertices once.
TEST(CurveIo, ClosedPolylinesRoundTrip) {
  std::istringstream loop("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nl 2 3\nl 3 4\nl 4 1\nl 1 2\n");
  const std::vector<Vec3> p = readObj(loop, "loop.obj");
  ASSERT_EQ(p.size(), 5u);
  EXPECT_TRUE(isClosed(p));
  EXPECT_EQ(p[0], Vec3(1, 0, 0));
  EXPECT_EQ(p[1], Vec3(1, 1, 0));
  std::istringstream one("v 0 0 0\nv 1 0 0\nv 1 1 0\nl 1 2 3 1\n");
  EXPECT_TRUE(isClosed(readObj(one, "one.obj")));
  TempDir dir{"curve-io"};
  for (const char* name : {"c.obj", "c.xyz"}) {
    writePolyline(dir.file(name), p);
    EXPECT_EQ(readPolyline(dir.file(name)), p) << name;
  }
  std::ifstream obj(dir.file("c.obj"));
  const std::string text((std::istreambuf_iterator<char>(obj)), std::istreambuf_iterator<char>());
  EXPECT_EQ(std::count(text.begin(), text.end(), 'v'), 4);  // the vertices once
  EXPECT_NE(text.find("l 4 1\n"), std::string::npos);
  // Two loops, or a loop and a path: not one curve.
  std::istringstream two(
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 5 0 0\nv 6 0 0\nv 6 1 0\n"
      "l 1 2 3 1\nl 4 5 6 4\n");
  EXPECT_THROW(readObj(two, "two.obj"), ParseError);
}

// A ring computed in floating point (numpy: the last point (1, -2.4e-16, 0)) closes the loop:
// a last point within kClosureTolerance of the curve's size of the first is snapped onto it,
// in .xyz and .obj; one visibly apart stays open (docs/closed-loops.md).
TEST(CurveIo, RoundOffClosesTheLoop) {
  std::string ring;
  for (int k = 0; k < 12; ++k)
    ring += std::to_string(std::cos(2 * M_PI * k / 12)) + " " +
            std::to_string(std::sin(2 * M_PI * k / 12)) + " 0\n";
  for (const char* last : {"1 -2.4492935982947064e-16 0\n", "1.0000000001 0 0\n"}) {
    std::istringstream in(ring + last);
    const std::vector<Vec3> p = readXyz(in, "r.xyz");
    ASSERT_EQ(p.size(), 13u);
    EXPECT_TRUE(isClosed(p)) << last;
    EXPECT_EQ(p.back(), p.front());
  }
  std::istringstream open(ring + "1 1e-6 0\n");
  EXPECT_FALSE(isClosed(readXyz(open, "r.xyz")));
  std::string obj;
  for (int k = 0; k < 4; ++k)
    obj += "v " + std::to_string(k % 2) + " " + std::to_string(k / 2) + " 0\n";
  obj += "v 1e-12 0 0\nl 1 2 4 3 5\n";
  std::istringstream o(obj);
  EXPECT_TRUE(isClosed(readObj(o, "r.obj")));
  std::vector<Vec3> three{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1e-12, 0, 0)};
  EXPECT_FALSE(snapClosure(three)) << "fewer than 4 points is no loop";
}
