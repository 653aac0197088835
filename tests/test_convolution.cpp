// Convolution surfaces: radius, spheres, capsules, bulge at bends and branches, narrow-band
// sampling, cancellation.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include <openvdb/io/File.h>
#include <openvdb/io/Stream.h>
#include <openvdb/tools/GridOperators.h>
#include <openvdb/tools/Interpolation.h>
#include <tbb/global_control.h>

#include "fixtures.h"
#include "skelmorph/io/error.h"
#include "skelmorph/io/interrupter.h"
#include "skelmorph/morph/shapes.h"
#include "skelmorph/skin/error.h"
#include "skelmorph/vdb/convolution.h"
#include "skelmorph/vdb/vdb_io.h"
#include "vdb_io_counters.h"

#define XXH_INLINE_ALL
#include <xxhash.h>

using namespace skelmorph;

using namespace vdb;
using namespace skin;
namespace fs = std::filesystem;

namespace {

ConvolutionCurve curveOf(std::vector<Vec3> pts, double r) {
  return {std::move(pts), morph::ScalarField::constant(r), 1.0};
}

// First zero crossing of the level set from `from` along `dir` (world units), by sampling
// with trilinear interpolation every step.
double crossing(const openvdb::FloatGrid& g, const Vec3& from, const Vec3& dir, double maxT,
                double step) {
  openvdb::tools::GridSampler<openvdb::FloatGrid, openvdb::tools::BoxSampler> s(g);
  auto at = [&](double t) {
    const Vec3 p = from + t * dir;
    return double(s.wsSample(openvdb::Vec3d(p.x(), p.y(), p.z())));
  };
  double prev = at(0);
  for (double t = step; t <= maxT; t += step) {
    const double v = at(t);
    if (prev < 0 && v >= 0) return t - step + step * (-prev) / (v - prev);
    prev = v;
  }
  return -1;
}

double distanceToPolylines(const Vec3& p, const std::vector<std::vector<Vec3>>& lines) {
  double best = INFINITY;
  for (const auto& q : lines)
    for (std::size_t k = 0; k + 1 < q.size(); ++k) {
      const Vec3 e = q[k + 1] - q[k];
      const double t = std::clamp((p - q[k]).dot(e) / e.squaredNorm(), 0.0, 1.0);
      best = std::min(best, (p - q[k] - t * e).norm());
    }
  return best;
}

// The helix of docs/convolution.md "Accuracy": (0.4 cos 6s, 0.4 sin 6s, s), s in [0, 1], 200
// segments.
std::vector<Vec3> issueHelix() {
  std::vector<Vec3> p;
  for (int k = 0; k <= 200; ++k) {
    const double s = k / 200.0;
    p.push_back(Vec3(0.4 * std::cos(6 * s), 0.4 * std::sin(6 * s), s));
  }
  return p;
}

}  // namespace

TEST(Convolution, QuadratureMatchesAHighOrderReference) {
  // Radius varying along the segment: the 8-point rule on the exact support interval
  // against 400 pieces of the same rule.
  const ConvolutionField f({curveOf({Vec3(0, 0, 0), Vec3(1, 0.2, 0)}, 0.3)}, 1.2);
  ConvolutionField::Segment s{Vec3(0, 0, 0), Vec3(1, 0.2, 0.1), 0.2, 0.25, 1.0};
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-0.6, 1.6);
  int nonzero = 0;
  for (int k = 0; k < 400; ++k) {
    const Vec3 p(u(rng), 0.4 * u(rng), 0.4 * u(rng));
    const double ref = f.segmentFieldReference(s, p, 400);
    if (ref < 1e-6) continue;
    ++nonzero;
    EXPECT_NEAR(f.segmentField(s, p), ref, 1e-6 * ref) << p.transpose();
  }
  EXPECT_GT(nonzero, 50);
}

TEST(Convolution, ClosedFormMatchesTheQuadratureAtConstantRadius) {
  // Constant radius takes the closed form; 400 pieces of the 8-point rule are the reference
  // (exact on the degree-6 integrand except on the piece where the support ends).
  const ConvolutionField f({curveOf({Vec3(0, 0, 0), Vec3(1, 0.2, 0)}, 0.3)}, 1.2);
  for (double len : {1.0, 0.05, 1e-4}) {
    ConvolutionField::Segment s{Vec3(0.1, 0, 0), len * Vec3(0.6, 0.64, 0.48), 0.2, 0.0, 1.5};
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1, 1), along(-0.3, 1.3);
    int nonzero = 0;
    for (int k = 0; k < 400; ++k) {
      // Around the segment, within 1.3 of the support radius lambda r = 0.24.
      const Vec3 p = s.a + along(rng) * s.e + 0.31 * Vec3(u(rng), u(rng), u(rng));
      const double ref = f.segmentFieldReference(s, p, 400);
      if (ref < 1e-9 * len) {
        EXPECT_LT(f.segmentField(s, p), 1e-9 * len + 1e-12);
        continue;
      }
      ++nonzero;
      EXPECT_NEAR(f.segmentField(s, p), ref, 1e-7 * ref + 1e-12) << len << " " << p.transpose();
    }
    EXPECT_GT(nonzero, 40) << len;
  }
}

TEST(Convolution, StraightTubeWithFreeEndsIsACapsuleOfTheField) {
  // The end terms: on a straight curve the field is F_line of the distance to the segment, so
  // it equals T on the capsule of radius r (side, end plane, hemispheres), for long and short
  // segments and for any lambda.
  for (double lambda : {1.2, 1.6})
    for (double len : {3.0, 0.4, 1e-4}) {
      const double r = 0.25;
      const Vec3 a(0.2, -0.1, 0.3), t = Vec3(1, 2, 2) / 3.0;
      const ConvolutionField f({curveOf({a, a + len * t}, r)}, lambda);
      ASSERT_EQ(f.caps().size(), 2u);
      const Vec3 u = t.unitOrthogonal(), v = t.cross(u);
      std::mt19937 rng(11);
      std::uniform_real_distribution<double> unit(0, 1);
      for (int k = 0; k < 300; ++k) {
        // A point of the capsule: along the axis from -r to len + r, at distance r.
        const double s = -r + (len + 2 * r) * unit(rng), phi = 2 * M_PI * unit(rng);
        const double axial = std::clamp(s, 0.0, len), off = s - axial;
        const Vec3 radial = std::cos(phi) * u + std::sin(phi) * v;
        const Vec3 p = a + axial * t + off * t + std::sqrt(r * r - off * off) * radial;
        EXPECT_NEAR(f(p), f.isoValue(), 1e-9 * f.isoValue()) << lambda << " " << len << " " << s;
        // Inside and outside by one percent of r along the capsule's normal.
        const Vec3 n = (p - a - axial * t).normalized();
        EXPECT_GT(f(p - 0.01 * r * n), f.isoValue());
        EXPECT_LT(f(p + 0.01 * r * n), f.isoValue());
      }
    }
}

TEST(Convolution, LongStraightCurveHasTheRequestedRadius) {
  for (double r : {0.15, 0.4})
    for (double hOverR : {0.25, 0.1}) {
      ConvolutionOptions o;
      o.voxelSize = r * hOverR;
      const ConvolutionGrids g =
          convolve({curveOf({Vec3(-10 * r, 0, 0), Vec3(10 * r, 0, 0)}, r)}, o);
      for (const Vec3& dir : {Vec3(0, 1, 0), Vec3(0, 0, -1), Vec3(0, 0.6, 0.8)}) {
        const double d = crossing(*g.surface, Vec3(0.3 * r, 0, 0), dir, 2 * r, o.voxelSize / 8);
        EXPECT_NEAR(d, r, 0.5 * o.voxelSize) << r << " " << hOverR;
      }
    }
}

TEST(Convolution, VeryShortSegmentIsASphere) {
  const double r = 0.5;
  ConvolutionOptions o;
  o.voxelSize = r / 8;
  const ConvolutionGrids g = convolve({curveOf({Vec3(1, 2, 3), Vec3(1 + 1e-5, 2, 3)}, r)}, o);
  for (const Vec3& dir : {Vec3(1, 0, 0), Vec3(0, -1, 0), Vec3(0.48, 0.6, 0.64)})
    EXPECT_NEAR(crossing(*g.surface, Vec3(1, 2, 3), dir.normalized(), 2 * r, o.voxelSize / 8), r,
                0.5 * o.voxelSize);
}

TEST(Convolution, BulgeAtABendAndABranchStaysWithinFivePercent) {
  const double r = 0.3;
  ConvolutionOptions o;
  o.voxelSize = r / 25;
  const std::vector<Vec3> bend{Vec3(-3, 0, 0), Vec3(0, 0, 0), Vec3(0, 3, 0)};
  const std::vector<Vec3> trunk{Vec3(-3, 0, 0), Vec3(3, 0, 0)},
      branch{Vec3(0, 0, 0), Vec3(0, 0, 3)};
  for (const auto& lines :
       {std::vector<std::vector<Vec3>>{bend}, std::vector<std::vector<Vec3>>{trunk, branch}}) {
    std::vector<ConvolutionCurve> curves;
    for (const auto& l : lines)
      curves.push_back(curveOf(l, r));
    const Mesh m = meshLevelSet(*convolve(curves, o).surface);
    double worst = 0;
    for (const Vec3& p : m.positions)
      worst = std::max(worst, distanceToPolylines(p, lines));
    EXPECT_LT(worst, 1.05 * r) << lines.size() << " curve(s)";
    EXPECT_GT(worst, 0.98 * r);
    std::cout << (lines.size() == 1 ? "bend" : "branch") << ": farthest vertex " << worst / r
              << " r\n";
  }
}

TEST(Convolution, CapsAreHemispheresAndTheBentSideHasRadiusR) {
  // The helix of docs/convolution.md at voxel r / 25, its mesh vertices against the skeleton: past
  // an end plane (the cap) the distance to the end point is r within 1 percent; behind it (the
  // side, the bend, the junction of cap and body) the distance to the polyline is r within 0.5.
  const double r = 0.05;
  const std::vector<Vec3> pts = issueHelix();
  ConvolutionOptions o;
  o.voxelSize = r / 25;
  const Mesh m = meshLevelSet(*convolve({curveOf(pts, r)}, o).surface);
  const Vec3 end[2] = {pts.front(), pts.back()};
  const Vec3 out[2] = {(pts[0] - pts[1]).normalized(),
                       (pts[pts.size() - 1] - pts[pts.size() - 2]).normalized()};
  double capLo = INFINITY, capHi = 0, sideLo = INFINITY, sideHi = 0, junctionHi = 0;
  int cap = 0, junction = 0;
  for (const Vec3& p : m.positions) {
    int e = -1;
    for (int k = 0; k < 2; ++k)
      if ((p - end[k]).dot(out[k]) > 0 && (p - end[k]).norm() < 2 * r) e = k;
    if (e >= 0) {
      const double d = (p - end[e]).norm() / r;
      capLo = std::min(capLo, d), capHi = std::max(capHi, d), ++cap;
      continue;
    }
    const double d = distanceToPolylines(p, {pts}) / r;
    sideLo = std::min(sideLo, d), sideHi = std::max(sideHi, d);
    for (int k = 0; k < 2; ++k)
      if ((p - end[k]).dot(out[k]) > -r && (p - end[k]).norm() < 2 * r)
        junctionHi = std::max(junctionHi, std::abs(d - 1)), ++junction;
  }
  EXPECT_GT(cap, 200);
  EXPECT_GT(junction, 200);
  EXPECT_GT(capLo, 0.99);
  EXPECT_LT(capHi, 1.01);
  EXPECT_GT(sideLo, 0.995);
  EXPECT_LT(sideHi, 1.005);
  EXPECT_LT(junctionHi, 0.005);
  std::cout << "cap [" << capLo << ", " << capHi << "] r, side [" << sideLo << ", " << sideHi
            << "] r, junction within " << junctionHi << " r\n";
}

TEST(Convolution, MeshIsClosedAndOutward) {
  for (const auto& tc : fixtures::testCurves(30)) {
    ConvolutionOptions o;
    o.voxelSize = 0.04;
    const ConvolutionGrids g = convolve({curveOf(tc.points, 0.12)}, o);
    for (double adaptivity : {0.0, 0.3}) {
      const Mesh m = meshLevelSet(*g.surface, adaptivity);
      const Topology t = topology(m);
      EXPECT_TRUE(t.closedOrientedManifold()) << tc.name << " " << adaptivity;
      EXPECT_GT(signedVolume(m), 0) << tc.name;
      for (std::size_t v = 0; v < m.vertexCount(); v += 37) {
        // Outward: the normal points away from the nearest skeleton point.
        const Vec3 p = m.positions[v];
        double best = INFINITY;
        Vec3 nearest = Vec3::Zero();
        for (std::size_t k = 0; k + 1 < tc.points.size(); ++k) {
          const Vec3 e = tc.points[k + 1] - tc.points[k];
          const double s = std::clamp((p - tc.points[k]).dot(e) / e.squaredNorm(), 0.0, 1.0);
          const Vec3 q = tc.points[k] + s * e;
          if ((p - q).norm() < best) best = (p - q).norm(), nearest = q;
        }
        EXPECT_GT(m.normals[v].cast<double>().dot((p - nearest).normalized()), 0.0) << tc.name;
      }
    }
  }
}

TEST(Convolution, LevelSetHasUnitGradientInTheBand) {
  ConvolutionOptions o;
  o.voxelSize = 0.03;
  const ConvolutionGrids g = convolve({curveOf(fixtures::helix(40), 0.2)}, o);
  EXPECT_EQ(g.surface->getGridClass(), openvdb::GRID_LEVEL_SET);
  EXPECT_NEAR(g.surface->background(), 3 * 0.03, 1e-7);
  const openvdb::VectorGrid::Ptr grad = openvdb::tools::gradient(*g.surface);
  auto acc = grad->getConstAccessor();
  int inBand = 0, unit = 0;
  for (auto it = g.surface->cbeginValueOn(); it; ++it) {
    if (std::abs(*it) > 2 * 0.03) continue;
    ++inBand;
    unit += std::abs(acc.getValue(it.getCoord()).length() - 1.0) < 0.1;
  }
  EXPECT_GT(inBand, 1000);
  EXPECT_GT(unit, 0.95 * inBand);
}

TEST(Convolution, SparseWorkGrowsWithTheArea) {
  // Halving the voxel size multiplies the active voxels by about 4, not 8, and so the work:
  // the points where the field is computed and the segment terms computed there, at radii of
  // 7.5, 15 and 30 voxels (where the volume inside the tube still grows by 8).
  std::vector<double> active, evaluations, integrals, leaves;
  for (double h : {0.04, 0.02, 0.01}) {
    ConvolutionOptions o;
    o.voxelSize = h;
    const ConvolutionGrids g = convolve({curveOf(fixtures::knotLike(40), 0.3)}, o);
    active.push_back(double(g.surface->activeVoxelCount()));
    evaluations.push_back(double(g.fieldEvaluations));
    integrals.push_back(double(g.segmentIntegrals));
    leaves.push_back(double(g.surface->tree().leafCount()));
    EXPECT_LE(g.surface->tree().leafCount(), g.leavesEvaluated);
  }
  for (std::size_t k = 1; k < active.size(); ++k) {
    EXPECT_GT(active[k] / active[k - 1], 3.5);
    EXPECT_LT(active[k] / active[k - 1], 4.6);
    EXPECT_GT(evaluations[k] / evaluations[k - 1], 3.0);
    EXPECT_LT(evaluations[k] / evaluations[k - 1], 4.4) << k;
    EXPECT_LT(integrals[k] / integrals[k - 1], 4.4) << k;
    EXPECT_LT(leaves[k] / leaves[k - 1], 4.6) << k;
    std::cout << "halving " << k << ": active x" << active[k] / active[k - 1] << ", evaluations x"
              << evaluations[k] / evaluations[k - 1] << ", segment terms x"
              << integrals[k] / integrals[k - 1] << "\n";
  }
}

TEST(Convolution, InsideIsTilesAndFogIsOne) {
  // A thick straight tube (radius 20 voxels): the level set's inside is tiles of -background,
  // the fog's is active tiles of 1, and no leaf lies wholly inside.
  const double r = 0.4;
  ConvolutionOptions o;
  o.voxelSize = r / 20;
  const ConvolutionGrids g = convolve({curveOf({Vec3(-2, 0, 0), Vec3(2, 0, 0)}, r)}, o);
  const float bw = float(g.surface->background());
  auto s = g.surface->getConstAccessor();
  auto d = g.density->getConstAccessor();
  for (int x = -80; x <= 80; x += 8) {
    const openvdb::Coord axis(x, 0, 0);
    EXPECT_EQ(s.getValue(axis), -bw) << x;
    EXPECT_LT(s.getValueDepth(axis), int(openvdb::FloatTree::DEPTH) - 1) << x;  // a tile
    EXPECT_EQ(d.getValue(axis), 1.0f);
    EXPECT_TRUE(d.isValueOn(axis));
  }
  for (auto leaf = g.surface->tree().cbeginLeaf(); leaf; ++leaf) {
    bool band = false;
    for (auto v = leaf->cbeginValueOn(); v && !band; ++v)
      band = std::abs(*v) < bw;
    EXPECT_TRUE(band) << leaf->origin();
  }
  EXPECT_GT(g.density->tree().activeTileCount(), 100u);
}

TEST(Convolution, StopsWithinAFractionOfASecond) {
  // One long convolution (the helix at a fine voxel) asked to stop from its worker threads
  // after some polls: it throws Interrupted soon after, not at the end of a pass.
  struct Later : io::Interrupter {
    mutable std::atomic<int> polls{0};
    mutable std::atomic<long long> stoppedAt{0};
    bool stopRequested() const override {
      if (++polls < 200) return false;
      long long expected = 0;
      stoppedAt.compare_exchange_strong(
          expected, std::chrono::steady_clock::now().time_since_epoch().count());
      return true;
    }
    int signal() const override { return 2; }
  } later;
  ConvolutionOptions o;
  o.voxelSize = 0.0012;
  o.interrupter = &later;
  const auto start = std::chrono::steady_clock::now();
  try {
    convolve({curveOf(issueHelix(), 0.05)}, o);
    FAIL() << "not interrupted";
  } catch (const io::Interrupted& e) {
    EXPECT_EQ(e.signal(), 2);
  }
  const auto now = std::chrono::steady_clock::now();
  const double latency =
      std::chrono::duration<double>(now.time_since_epoch()).count() -
      std::chrono::duration<double>(std::chrono::steady_clock::duration(later.stoppedAt.load()))
          .count();
  EXPECT_LT(latency, 0.25) << "after " << std::chrono::duration<double>(now - start).count()
                           << " s";
  std::cout << "stopped " << latency * 1e3 << " ms after the request\n";
}

TEST(Convolution, VdbRoundTrip) {
  ConvolutionOptions o;
  o.voxelSize = 0.05;
  o.frame = 17;
  const ConvolutionGrids g = convolve({curveOf(fixtures::planarArc(20), 0.2)}, o);
  char tmpl[] = "/tmp/skelmorph-vdb-XXXXXX";
  const fs::path dir = ::mkdtemp(tmpl);
  const std::string path = (dir / "arc.0017.vdb").string();
  writeVdb(path, {g.surface, g.density});
  writeVdb(path, {g.surface, g.density});  // replacing an existing file
  const std::string twin = (dir / "twin.vdb").string();
  writeVdb(twin, {g.surface, g.density});
  auto bytes = [](const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_EQ(bytes(path), bytes(twin));  // no random UUID: the same grids give the same file
  fs::remove(twin);
  openvdb::io::File file(path);
  file.open();
  openvdb::FloatGrid::Ptr s = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("surface"));
  openvdb::FloatGrid::Ptr d = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("density"));
  file.close();
  ASSERT_TRUE(s && d);
  EXPECT_EQ(s->getGridClass(), openvdb::GRID_LEVEL_SET);
  EXPECT_EQ(d->getGridClass(), openvdb::GRID_FOG_VOLUME);
  EXPECT_NEAR(s->voxelSize()[0], 0.05, 1e-12);
  EXPECT_EQ(s->metaValue<std::string>("creator"), "skelmorph");
  EXPECT_EQ(s->metaValue<int32_t>("frame"), 17);
  EXPECT_EQ(s->activeVoxelCount(), g.surface->activeVoxelCount());
  auto a = s->getConstAccessor();
  auto b = g.surface->getConstAccessor();
  for (auto it = g.surface->cbeginValueOn(); it; ++it)
    ASSERT_EQ(a.getValue(it.getCoord()), *it);
  auto fog = d->getConstAccessor();
  EXPECT_EQ(fog.getValue(openvdb::Coord(0, 0, 0)), 0.0f);         // the arc's centre is outside
  EXPECT_FLOAT_EQ(fog.getValue(openvdb::Coord(40, 0, 0)), 1.0f);  // on the arc: inside
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir))
    files += e.is_regular_file();
  EXPECT_EQ(files, 1u);
  EXPECT_THROW(writeVdb((dir / "no/dir/x.vdb").string(), {g.surface}), io::OutputError);
  fs::remove_all(dir);
}

// The level set's mesh is converted and its normals summed in parallel; the mesh
// is the one of a single thread to the bit (each vertex's face normals summed in the
// triangles' order), its normals unit and pointing out of the tube.
TEST(Convolution, MeshIsTheSameOnEveryThreadCount) {
  const double r = 0.05;
  const std::vector<Vec3> pts = issueHelix();
  ConvolutionOptions o;
  o.voxelSize = r / 10;
  const ConvolutionGrids g = convolve({curveOf(pts, r)}, o);
  const Mesh m = meshLevelSet(*g.surface);
  Mesh one;
  {
    tbb::global_control single(tbb::global_control::max_allowed_parallelism, 1);
    one = meshLevelSet(*g.surface);
  }
  ASSERT_GT(m.triangleCount(), 10000u);
  EXPECT_EQ(one.positions, m.positions);
  EXPECT_EQ(one.triangles, m.triangles);
  EXPECT_EQ(one.normals, m.normals);
  // The normals of one pass over the triangles in order, each face's area-weighted normal
  // added to its corners' sums (the serial code they replace): the same bits.
  std::vector<Vec3> sum(m.vertexCount(), Vec3::Zero());
  for (const auto& t : m.triangles) {
    const Vec3 fn =
        (m.positions[t[1]] - m.positions[t[0]]).cross(m.positions[t[2]] - m.positions[t[0]]);
    for (int k = 0; k < 3; ++k)
      sum[t[k]] += fn;
  }
  std::size_t differ = 0;
  for (std::size_t v = 0; v < sum.size(); ++v)
    differ += m.normals[v] !=
              (sum[v].norm() > 0 ? Vec3(sum[v].normalized()) : Vec3::UnitZ()).cast<float>();
  EXPECT_EQ(differ, 0u);
  std::size_t inward = 0;
  for (std::size_t v = 0; v < m.vertexCount(); ++v) {
    EXPECT_NEAR(m.normals[v].norm(), 1.0, 1e-6);
    // Away from the nearest skeleton point (the tube's axis there).
    double best = INFINITY;
    Vec3 axis = Vec3::Zero();
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
      const Vec3 d = pts[i + 1] - pts[i];
      const double u = std::clamp((m.positions[v] - pts[i]).dot(d) / d.squaredNorm(), 0.0, 1.0);
      const Vec3 q = pts[i] + u * d;
      if ((m.positions[v] - q).norm() < best) best = (m.positions[v] - q).norm(), axis = q;
    }
    inward += m.normals[v].cast<double>().dot(m.positions[v] - axis) <= 0;
  }
  EXPECT_EQ(inward, 0u);
}

// The grids are encoded straight into the file, hashed on the way. The UUID is
// then the hash of every other byte of the file (a file of several MiB: the encoder's
// buffer drained many times), other grids give another UUID, and a stop in the middle
// leaves no file.
TEST(Convolution, VdbUuidIsTheContentsHash) {
  ConvolutionOptions o;
  o.voxelSize = 0.004;
  const ConvolutionGrids g = convolve({curveOf(fixtures::helix(60), 0.05)}, o);
  char tmpl[] = "/tmp/skelmorph-vdb-XXXXXX";
  const fs::path dir = ::mkdtemp(tmpl);
  auto bytes = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  auto uuidOf = [](const std::string& data) {  // XXH3-128 of every byte but the UUID's 36
    const std::string rest = data.substr(0, 21) + data.substr(57);
    const XXH128_hash_t h = XXH3_128bits(rest.data(), rest.size());
    const std::uint64_t h1 = h.high64, h2 = h.low64;
    char uuid[40];
    std::snprintf(uuid, sizeof uuid, "%08x-%04x-4%03x-8%03x-%012llx", unsigned(h1 >> 32),
                  unsigned(h1 >> 16 & 0xffff), unsigned(h1 & 0xfff), unsigned(h2 >> 52 & 0xfff),
                  static_cast<unsigned long long>(h2 & 0xffffffffffffull));
    return std::string(uuid);
  };
  const std::size_t encodedBefore = detail::gridsEncodedHere();
  writeVdb((dir / "a.vdb").string(), {g.surface, g.density});
  EXPECT_EQ(detail::gridsEncodedHere(), encodedBefore + 2);  // by writeVdb's own encoder
  const std::string a = bytes(dir / "a.vdb");
  ASSERT_GT(a.size(), std::size_t(3) << 20);
  EXPECT_EQ(a.substr(21, 36), uuidOf(a));
  // Byte for byte what OpenVDB's io::Stream writes into memory, its UUID replaced by the
  // hash of the rest (as the writer did before it wrote straight to the file): the leaves,
  // which writeVdb compresses once, in parallel chunks of 64, in OpenVDB's order and
  // encoding, and the delayed-load metadata OpenVDB computes by compressing them a second
  // time; a vector grid too, and on one thread as on two.
  auto streamed = [&](const openvdb::GridPtrVec& grids) {
    std::ostringstream os(std::ios::out | std::ios::binary);
    openvdb::io::Stream stream(os);
    stream.setCompression(openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK);
    stream.write(grids);
    std::string memory = os.str();
    memory.replace(21, 36, uuidOf(memory));
    return memory;
  };
  ASSERT_GT(g.surface->tree().leafCount(), 10u * 64);
  EXPECT_TRUE(streamed({g.surface, g.density}) == a) << "the file differs from the stream's bytes";
  openvdb::Vec3SGrid::Ptr vectors = openvdb::Vec3SGrid::create();
  vectors->setName("v");
  for (auto it = g.density->cbeginValueOn(); it; ++it)
    vectors->tree().setValue(it.getCoord(), openvdb::Vec3s(*it, 2 * *it, it.getCoord().x()));
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    writeVdb((dir / "v1.vdb").string(), {vectors, g.surface});
  }
  writeVdb((dir / "v.vdb").string(), {vectors, g.surface});
  EXPECT_EQ(detail::gridsEncodedHere(), encodedBefore + 6);  // a.vdb's, v1.vdb's, v.vdb's
  EXPECT_TRUE(streamed({vectors, g.surface}) == bytes(dir / "v.vdb"));
  EXPECT_TRUE(bytes(dir / "v1.vdb") == bytes(dir / "v.vdb"));
  fs::remove(dir / "v.vdb");
  fs::remove(dir / "v1.vdb");
  // writeVdb's own encoder names and numbers the grids as Archive::write does (a repeated
  // name and an empty one get suffixes), records an empty grid's empty delayed-load metadata,
  // and reads every leaf layout of writeCompressedValues right; what it hands to OpenVDB's
  // writer (half floats, an integer grid, two grids of one tree) comes out the same too.
  auto same = [&](const openvdb::GridPtrVec& grids, std::size_t own, const char* what) {
    const fs::path p = dir / "same.vdb";
    const std::size_t before = detail::gridsEncodedHere();
    writeVdb(p.string(), grids);
    EXPECT_EQ(detail::gridsEncodedHere() - before, own) << what << ": grids encoded here";
    EXPECT_TRUE(streamed(grids) == bytes(p)) << what;
    fs::remove(p);
  };
  openvdb::FloatGrid::Ptr twin = g.density->deepCopy();  // also named "density"
  twin->tree().setValue(openvdb::Coord(0), 0.5f);
  same({g.density, twin, openvdb::FloatGrid::create(1.f)}, 3, "repeated and empty names");
  // One leaf per mask layout (the inactive values all +background, all -background, one
  // other value, +-background, background and another, two others, more), a leaf without an
  // active voxel, and one of random values (incompressible); a vector leaf with two others.
  openvdb::FloatGrid::Ptr layouts = openvdb::FloatGrid::create(1.f);
  layouts->setName("layouts");
  const std::vector<std::vector<float>> inactive = {{1},    {-1},   {3},      {1, -1},
                                                    {1, 3}, {3, 4}, {3, 4, 5}};
  for (std::size_t k = 0; k < inactive.size(); ++k) {
    const openvdb::Coord o(int(8 * k), 0, 0);
    layouts->tree().setValueOn(o, 0.25f);
    for (int n = 1; n < 512; ++n)
      layouts->tree().setValueOff(o + openvdb::Coord(n >> 6, n >> 3 & 7, n & 7),
                                  inactive[k][std::size_t(n) % inactive[k].size()]);
  }
  layouts->tree().setValueOff(openvdb::Coord(0, 16, 0), 3.f);  // no active voxel
  std::mt19937 bits(7);
  for (int n = 0; n < 512; ++n)
    layouts->tree().setValueOn(openvdb::Coord(n >> 6, 24 + (n >> 3 & 7), n & 7),
                               std::uniform_real_distribution<float>(-1, 1)(bits));
  std::set<int> kinds;
  using LeafT = openvdb::FloatTree::LeafNodeType;
  for (auto leaf = layouts->tree().cbeginLeaf(); leaf; ++leaf)
    kinds.insert(openvdb::io::MaskCompress<float, LeafT::NodeMaskType>(
                     leaf->valueMask(), LeafT::NodeMaskType(), leaf->buffer().data(), 1.f)
                     .metadata);
  EXPECT_EQ(kinds.size(), 7u) << "every layout";
  openvdb::Vec3SGrid::Ptr vlayouts = openvdb::Vec3SGrid::create();
  vlayouts->setName("vlayouts");
  vlayouts->tree().setValueOn(openvdb::Coord(0), openvdb::Vec3s(1, 2, 3));
  for (int n = 1; n < 512; ++n)
    vlayouts->tree().setValueOff(openvdb::Coord(n >> 6, n >> 3 & 7, n & 7),
                                 openvdb::Vec3s(float(4 + n % 2), 0, 0));
  same({layouts, vlayouts}, 2, "every leaf layout");
  openvdb::FloatGrid::Ptr half = g.surface->deepCopy();
  half->setSaveFloatAsHalf(true);
  same({half}, 0, "half floats");
  openvdb::Int32Grid::Ptr ints = openvdb::Int32Grid::create();
  ints->setName("ints");
  for (auto it = g.surface->cbeginValueOn(); it; ++it)
    ints->tree().setValue(it.getCoord(), it.getCoord().x());
  same({ints, g.surface}, 0, "an integer grid");
  openvdb::FloatGrid::Ptr instance = g.surface->copy();  // the same tree
  instance->setName("instance");
  same({g.surface, instance}, 0, "an instance");
  writeVdb((dir / "b.vdb").string(), {g.surface});
  const std::string b = bytes(dir / "b.vdb");
  EXPECT_EQ(b.substr(21, 36), uuidOf(b));
  EXPECT_NE(b.substr(21, 36), a.substr(21, 36));
  openvdb::io::File file((dir / "a.vdb").string());  // OpenVDB reads the patched header
  file.open();
  EXPECT_EQ(file.getUniqueTag(), a.substr(21, 36));
  EXPECT_EQ(file.getGrids()->size(), 2u);
  file.close();
  struct StopAfter : io::Interrupter {
    mutable std::atomic<int> polls{0};
    bool stopRequested() const override { return ++polls > 2; }
  } stop;
  EXPECT_THROW(writeVdb((dir / "stopped.vdb").string(), {g.surface, g.density}, &stop),
               io::Interrupted);
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir))
    files += e.is_regular_file();
  EXPECT_EQ(files, 2u);  // a.vdb and b.vdb: nothing of the stopped one, no temporary
  fs::remove_all(dir);
}

// readLevelSets keeps the float level sets and steps over other grids: a point grid in a
// file that records where each grid ends (io::File's, as Houdini writes), a Vec3 grid in one
// that does not (writeVdb's io::Stream; read and dropped). A point grid it cannot step over
// is refused by name: OpenVDB's point readers trust the file.
TEST(Convolution, ReadLevelSetsStepsOverOtherGrids) {
  const std::string data = SKELMORPH_TEST_DATA;
  const auto mixed = readLevelSets(data + "/points_and_level_set.vdb");
  ASSERT_EQ(mixed.size(), 1u);
  EXPECT_EQ(mixed[0]->getName(), "sphere");
  EXPECT_GT(mixed[0]->activeVoxelCount(), 0);
  try {
    readLevelSets(data + "/points_stream.vdb");
    ADD_FAILURE() << "a point grid without offsets was read";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("grid \"pts\" is of type Tree_ptdataidx32_5_4_3"),
              std::string::npos)
        << e.what();
  }
  ConvolutionOptions o;
  o.voxelSize = 0.05;
  const ConvolutionGrids g = convolve({curveOf(fixtures::planarArc(20), 0.2)}, o);
  openvdb::Vec3SGrid::Ptr v = openvdb::Vec3SGrid::create();
  v->setName("v");
  v->tree().setValue(openvdb::Coord(1, 2, 3), openvdb::Vec3s(1, 2, 3));
  char tmpl[] = "/tmp/skelmorph-vdb-XXXXXX";
  const fs::path dir = ::mkdtemp(tmpl);
  const std::string path = (dir / "mixed.vdb").string();
  writeVdb(path, {v, g.surface, g.density});
  const auto read = readLevelSets(path);
  ASSERT_EQ(read.size(), 1u);  // the density is a fog volume
  EXPECT_EQ(read[0]->getName(), "surface");
  EXPECT_EQ(read[0]->activeVoxelCount(), g.surface->activeVoxelCount());
  auto a = read[0]->getConstAccessor();
  for (auto it = g.surface->cbeginValueOn(); it; ++it)
    ASSERT_EQ(a.getValue(it.getCoord()), *it);
  fs::remove_all(dir);
}

// readLevelSets refuses, naming the grid, a level set the ray caster cannot take: voxels that
// are not cubic (OpenVDB's intersector threw "only supports uniform voxels!", found by
// fuzz_vdb) or a background that is no narrow band.
TEST(Convolution, ReadLevelSetsRefusesWhatCannotBeRayCast) {
  ConvolutionOptions o;
  o.voxelSize = 0.05;
  const ConvolutionGrids g = convolve({curveOf(fixtures::planarArc(20), 0.2)}, o);
  char tmpl[] = "/tmp/skelmorph-vdb-XXXXXX";
  const fs::path dir = ::mkdtemp(tmpl);
  const std::string path = (dir / "bad.vdb").string();
  auto refused = [&](openvdb::FloatGrid::Ptr grid, const std::string& why) {
    writeVdb(path, {grid});
    try {
      readLevelSets(path);
      ADD_FAILURE() << "read: " << why;
    } catch (const io::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("level set \"surface\" " + why), std::string::npos)
          << e.what();
    }
  };
  openvdb::FloatGrid::Ptr stretched = g.surface->deepCopy();
  stretched->setTransform(openvdb::math::Transform::createLinearTransform(
      openvdb::Mat4R(openvdb::math::scale<openvdb::Mat4R>(openvdb::Vec3R(0.05, 0.1, 0.05)))));
  refused(stretched, "does not have cubic voxels");
  openvdb::FloatGrid::Ptr flat = openvdb::FloatGrid::create(0.0f);
  flat->setName("surface");
  flat->setGridClass(openvdb::GRID_LEVEL_SET);
  flat->tree().setValue(openvdb::Coord(0, 0, 0), -0.01f);
  refused(flat, "has background 0");
  writeVdb(path, {g.surface});
  EXPECT_EQ(readLevelSets(path).size(), 1u);  // the level set as written is read
  fs::remove_all(dir);
}

TEST(Convolution, ProgressReportsAndCancels) {
  ConvolutionOptions o;
  o.voxelSize = 0.02;
  std::vector<double> seen;
  // Reports every fraction; stops once it has seen one past 0.2.
  struct Recorder : io::Interrupter {
    std::vector<double>* seen;
    double stopAfter = 2;
    void progress(double f) override { seen->push_back(f); }
    bool stopRequested() const override { return !seen->empty() && seen->back() > stopAfter; }
  } recorder;
  recorder.seen = &seen;
  o.interrupter = &recorder;
  convolve({curveOf(fixtures::helix(30), 0.1)}, o);
  ASSERT_GE(seen.size(), 2u);
  EXPECT_EQ(seen.back(), 1.0);
  for (std::size_t k = 1; k < seen.size(); ++k)
    EXPECT_GE(seen[k], seen[k - 1]);
  seen.clear();
  recorder.stopAfter = 0.2;
  EXPECT_THROW(convolve({curveOf(fixtures::helix(30), 0.1)}, o), io::Interrupted);
}

TEST(Convolution, RejectsBadInputBeforeAllocating) {
  ConvolutionOptions o;
  o.voxelSize = 0;
  EXPECT_THROW(convolve({curveOf(fixtures::helix(10), 0.1)}, o), vdb::InvalidOptions);
  o.voxelSize = 1e-4;
  try {
    convolve({curveOf(fixtures::helix(10), 0.1)}, o);
    FAIL();
  } catch (const vdb::InvalidOptions& e) {
    EXPECT_NE(std::string(e.what()).find("voxel size 0.0001 would need about "), std::string::npos)
        << e.what();
  }
  // The estimate agrees: check refuses what run refuses.
  EXPECT_THROW(estimateActiveVoxels({curveOf(fixtures::helix(10), 0.1)}, o), vdb::InvalidOptions);
  // Below what an OpenVDB transform holds (its scale's cube under 3e-15): refused by name,
  // not OpenVDB's "ArithmeticError".
  o.voxelSize = 1.4e-5;
  try {
    convolve({curveOf(fixtures::helix(10), 0.1)}, o);
    FAIL();
  } catch (const vdb::InvalidOptions& e) {
    EXPECT_NE(std::string(e.what()).find("voxel size 1.4e-05 is below 1.5e-05"), std::string::npos)
        << e.what();
  }
  o.voxelSize = 0.05;
  EXPECT_THROW(convolve({curveOf(fixtures::helix(10), -1)}, o), vdb::InvalidOptions);
  EXPECT_THROW(convolve({}, o), vdb::InvalidOptions);
  std::vector<Vec3> nan = fixtures::helix(10);
  nan[3].x() = NAN;
  EXPECT_THROW(convolve({curveOf(nan, 0.1)}, o), morph::InvalidCurve);
  o.lambda = 1.0;
  EXPECT_THROW(convolve({curveOf(fixtures::helix(10), 0.1)}, o), vdb::InvalidOptions);
}

// What the grid cannot hold is refused by name before any work,
// never written as an empty grid: coordinates past the index range, values past single
// precision, a voxel coarser than the surface, lambda beyond the scenes' cap, and a lambda
// whose supports span the curve's bends so that the inside would leak.
TEST(Convolution, RefusesWhatTheGridCannotHold) {
  auto message = [](const std::vector<Vec3>& pts, double r, double voxel, double lambda = 1.2) {
    ConvolutionOptions o;
    o.voxelSize = voxel;
    o.lambda = lambda;
    try {
      convolve({curveOf(pts, r)}, o);
    } catch (const vdb::InvalidOptions& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::vector<Vec3> far{Vec3(3e9, 0, 0), Vec3(3e9, 0, 1), Vec3(3e9, 1, 2)};
  EXPECT_NE(message(far, 0.3, 0.1).find("3e+10 voxels of size 0.1; at most 1.04858e+06"),
            std::string::npos);
  EXPECT_NE(message(fixtures::helix(10), 1e300, 1e299).find("at most 1e+30 fit"),
            std::string::npos);
  EXPECT_NE(message(fixtures::helix(10), 0.15, 100).find("samples no point inside"),
            std::string::npos);
  EXPECT_NE(message(fixtures::helix(10), 0.15, 0.05, 101).find("at most 100"), std::string::npos);
  EXPECT_NE(message(fixtures::helix(10), 0.15, 0.05, 1e308).find("at most 100"), std::string::npos);
  // Just inside the index range it works: 2^20 voxels of 0.005 is 5243 units.
  std::vector<Vec3> near{Vec3(5000, 0, 0), Vec3(5000, 0, 0.5), Vec3(5000, 0.3, 1)};
  EXPECT_EQ(message(near, 0.05, 0.005), "accepted");
  // The arc of tests/data (radius 2) at r 0.15: lambda 30's supports (4.5) span the arc; the
  // band's pre-tests miss the bulging surface and the flood fill leaks (it made 6.9e10
  // density voxels and then 24 GB of velocity): refused.
  std::vector<Vec3> arc;
  for (int k = 0; k <= 23; ++k)
    arc.push_back(Vec3(2 * std::cos(M_PI * k / 23), 2 * std::sin(M_PI * k / 23), 0));
  EXPECT_NE(message(arc, 0.15, 0.05, 30).find("could not be closed"), std::string::npos);
  EXPECT_EQ(message(arc, 0.15, 0.05, 10), "accepted");
}

// A closed loop's ends lie on the loop itself, so its field has no end terms and
// its surface is a torus (genus 1: Euler characteristic 0); the same ring opened by a gap has
// its two caps.
TEST(Convolution, ClosedLoopsHaveNoCaps) {
  const std::vector<Vec3> ring = morph::ringCurve(1.0, 60);
  const ConvolutionField closed({curveOf(ring, 0.15)}, 1.2);
  EXPECT_TRUE(closed.caps().empty());
  std::vector<Vec3> open(ring.begin(), ring.end() - 2);  // a gap of two edges
  EXPECT_EQ(ConvolutionField({curveOf(open, 0.15)}, 1.2).caps().size(), 2u);
  ConvolutionOptions o;
  o.voxelSize = 0.03;
  const ConvolutionGrids g = convolve({curveOf(ring, 0.15)}, o);
  const Mesh m = meshLevelSet(*g.surface, 0.0);
  const skin::Topology t = skin::topology(m);
  EXPECT_TRUE(t.closedOrientedManifold());
  EXPECT_EQ(t.euler(), 0);
}

// A short straight segment (r 0.05, voxel 0.02, lambda 1.2) was once refused as
// "could not be closed": the segment index listed a segment only in the cells its support
// reaches, the sampler asked for the band beyond it, and a leaf past the support box got no
// candidate and was dropped, so the flood fill leaked. Many random short segments and nearly
// axis-aligned ones (fixed seed), at several voxel sizes, offsets and lambdas near 1, must all
// mesh: a closed, non-empty surface within the supports; the lambda-30 runaway stays refused
// (RefusesWhatTheGridCannotHold).
TEST(Convolution, ShortStraightSegmentsAllMesh) {
  std::mt19937 rng(22);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<std::vector<Vec3>> cases{
      {Vec3(-0.3278, -0.5371, 1.2099), Vec3(-0.1269, -0.6840, 1.2133)}};  // as first reported
  for (int k = 0; k < 14; ++k) {                                          // random directions
    const Vec3 a(u(rng), u(rng), u(rng));
    const Vec3 d = Vec3(u(rng), u(rng), u(rng)).normalized();
    cases.push_back({a, a + (0.05 + 0.25 * (u(rng) + 1) / 2) * d});
  }
  for (int axis = 0; axis < 3; ++axis)  // nearly axis-aligned: a tilt of 1e-3 to 1e-2
    for (double tilt : {1e-3, 1e-2}) {
      const Vec3 a(u(rng), u(rng), u(rng));
      Vec3 d = Vec3::Constant(tilt);
      d[axis] = 1;
      cases.push_back({a, a + 0.2 * d.normalized()});
    }
  const double r = 0.05;
  int meshed = 0;
  for (std::size_t c = 0; c < cases.size(); ++c)
    for (double voxel : {0.019, 0.02, 0.021})
      for (double offset : {0.0, 0.37, 0.5})  // fractions of a voxel along (1, 1, 1)
        for (double lambda : {1.05, 1.2}) {
          std::vector<Vec3> pts = cases[c];
          for (Vec3& p : pts)
            p += Vec3::Constant(offset * voxel);
          ConvolutionOptions o;
          o.voxelSize = voxel;
          o.lambda = lambda;
          const std::string what = "case " + std::to_string(c) + " voxel " + std::to_string(voxel) +
                                   " offset " + std::to_string(offset) + " lambda " +
                                   std::to_string(lambda);
          ConvolutionGrids g;
          try {
            g = convolve({curveOf(pts, r)}, o);
          } catch (const std::exception& e) {
            ADD_FAILURE() << what << ": " << e.what();
            continue;
          }
          const Mesh m = meshLevelSet(*g.surface, 0.0);
          ASSERT_GT(m.vertexCount(), 0u) << what;
          EXPECT_TRUE(topology(m).closedOrientedManifold()) << what;
          EXPECT_GT(signedVolume(m), 0) << what;
          double far = 0;
          for (const Vec3& p : m.positions)
            far = std::max(far, distanceToPolylines(p, {pts}));
          EXPECT_LT(far, lambda * r + voxel) << what;
          ++meshed;
        }
  EXPECT_EQ(meshed, int(cases.size()) * 18);
}
