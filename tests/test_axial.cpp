// Axial binding (skin::AxialBinding): exact at rest and under rigid motions, a straight bar
// bent onto a circular arc against the closed form, no flipped face where curvature times
// distance < 0.9 on random smooth curves, continuity across a sharp joint and a loop's seam,
// the beyond-ends rule, zones and weights (weight 0: the input's bits), normals, a linear
// twist, a scale field, the ambiguity rule, bad arguments. Fixed seeds, analytic oracles.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "fixtures.h"
#include "skelmorph/io/error.h"
#include "skelmorph/io/interrupter.h"
#include "skelmorph/morph/error.h"
#include "skelmorph/morph/frames.h"
#include "skelmorph/morph/rotation.h"
#include "skelmorph/skin/axial.h"
#include "skelmorph/skin/error.h"

using namespace skelmorph;
using morph::Curve;
using morph::Quat;
using morph::Vec3;
using skin::AxialBinding;
using skin::AxialOptions;

namespace {

struct TestMesh {
  std::vector<Vec3> v, n;
  std::vector<std::array<int, 3>> f;
};

// A cylinder of radius r around the x axis from x0 to x0 + L: `rings` rings of `sides` vertices,
// outward normals, triangles wound outwards.
TestMesh bar(double L, double r, int rings, int sides, double x0 = 0) {
  TestMesh m;
  for (int k = 0; k < rings; ++k)
    for (int j = 0; j < sides; ++j) {
      const double a = 2 * M_PI * j / sides;
      m.v.emplace_back(x0 + L * k / (rings - 1), r * std::cos(a), r * std::sin(a));
      m.n.emplace_back(0, std::cos(a), std::sin(a));
    }
  for (int k = 0; k + 1 < rings; ++k)
    for (int j = 0; j < sides; ++j) {
      const int a = k * sides + j, b = k * sides + (j + 1) % sides, c = a + sides, d = b + sides;
      m.f.push_back({a, b, d});
      m.f.push_back({a, d, c});
    }
  return m;
}

std::vector<Vec3> segment(double L, int n) {
  std::vector<Vec3> p;
  for (int i = 0; i < n; ++i)
    p.emplace_back(L * i / (n - 1), 0, 0);
  return p;
}

Curve curveOf(std::vector<Vec3> p) {
  return Curve{std::move(p), {}};
}

double sizeOf(const std::vector<Vec3>& v) {
  Vec3 lo = v[0], hi = v[0];
  for (const Vec3& p : v)
    lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  return (hi - lo).norm();
}

// Points scattered around a curve (Gaussian offsets of `spread` from random points on it).
std::vector<Vec3> around(const std::vector<Vec3>& c, std::mt19937& rng, int count, double spread) {
  std::normal_distribution<double> g(0, spread);
  std::uniform_int_distribution<int> pick(0, static_cast<int>(c.size()) - 1);
  std::vector<Vec3> v;
  for (int k = 0; k < count; ++k)
    v.push_back(c[pick(rng)] + Vec3(g(rng), g(rng), g(rng)));
  return v;
}

// A closed loop around the z axis: radius R (1 + wobble cos 3a), height h sin 2a, n edges.
std::vector<Vec3> loop(int n, double R, double wobble = 0, double h = 0) {
  std::vector<Vec3> p;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n, r = R * (1 + wobble * std::cos(3 * a));
    p.emplace_back(r * std::cos(a), r * std::sin(a), h * std::sin(2 * a));
  }
  p.push_back(p.front());
  return p;
}

TEST(Axial, ExactAtRest) {
  std::mt19937 rng(39);
  for (bool closed : {false, true}) {
    const std::vector<Vec3> rest = closed ? loop(48, 3, 0.2, 0.5) : fixtures::randomCurve(rng, 40);
    const std::vector<Vec3> v = around(rest, rng, 3000, 0.4);
    const AxialBinding b(v, curveOf(rest));
    EXPECT_EQ(b.closed(), closed);
    std::vector<Vec3> out;
    b.deform(curveOf(rest), out);
    EXPECT_LE(fixtures::maxDistance(out, v), 1e-12 * sizeOf(v)) << "closed " << closed;
    std::printf("[ figure ] at rest (%s): largest |x' - x| / size %.3g\n", closed ? "loop" : "open",
                fixtures::maxDistance(out, v) / sizeOf(v));
    // Frames given (Frenet, not the RPAF the binding would take): exact as well.
    const Curve framed{
        rest, closed ? std::vector<Quat>{} : morph::computeFrames(rest, morph::FrameType::Frenet)};
    const AxialBinding bf(v, framed);
    bf.deform(framed, out);
    EXPECT_LE(fixtures::maxDistance(out, v), 1e-12 * sizeOf(v));
  }
}

TEST(Axial, ExactUnderRigidMotions) {
  std::mt19937 rng(7);
  for (bool closed : {false, true}) {
    const std::vector<Vec3> rest = closed ? loop(40, 2, 0.3, 0.4) : fixtures::randomCurve(rng, 30);
    const std::vector<Vec3> v = around(rest, rng, 2000, 0.5);
    const AxialBinding b(v, curveOf(rest));
    double worst = 0;
    for (int trial = 0; trial < 5; ++trial) {
      const fixtures::Rigid m = fixtures::randomRigid(rng);
      std::vector<Vec3> out;
      b.deform(curveOf(m.apply(rest)), out);
      EXPECT_LE(fixtures::maxDistance(out, m.apply(v)), 1e-12 * sizeOf(v)) << "closed " << closed;
      worst = std::max(worst, fixtures::maxDistance(out, m.apply(v)) / sizeOf(v));
    }
    std::printf("[ figure ] rigid motions (%s): largest error / size %.3g\n",
                closed ? "loop" : "open", worst);
  }
}

// The rest segment [0, L] on x, the target an arc of the same length from the origin along
// +x bending towards +y: x' = C(s) + a N(s) + b B for the rest offset (y, z) turned by one roll.
TEST(Axial, BentBarMatchesTheClosedForm) {
  const double L = 10, r = 0.5, rho = L / (1.5 * M_PI);
  const int n = 4097;
  const TestMesh m = bar(L, r, 201, 24);
  std::vector<Vec3> arc;
  for (int i = 0; i < n; ++i) {
    const double s = L * i / (n - 1);
    arc.emplace_back(rho * std::sin(s / rho), rho * (1 - std::cos(s / rho)), 0);
  }
  const AxialBinding b(m.v, curveOf(segment(L, n)), {}, &m.n);
  std::vector<Vec3> out, normals;
  b.deform(curveOf(arc), out, &normals);
  const auto frame = [&](double s, Vec3& C, Vec3& N) {
    C = Vec3(rho * std::sin(s / rho), rho * (1 - std::cos(s / rho)), 0);
    N = Vec3(-std::sin(s / rho), std::cos(s / rho), 0);
  };
  double sc = 0, ss = 0;  // the roll: 2D Procrustes of (y, z) onto (a, b)
  for (std::size_t k = 0; k < m.v.size(); ++k) {
    Vec3 C, N;
    frame(m.v[k].x(), C, N);
    const double a = (out[k] - C).dot(N), bb = out[k].z(), y = m.v[k].y(), z = m.v[k].z();
    sc += y * a + z * bb, ss += y * bb - z * a;
  }
  const double phi = std::atan2(ss, sc), c = std::cos(phi), s = std::sin(phi);
  double worst = 0, worstN = 0, worstR = 0;
  for (std::size_t k = 0; k < m.v.size(); ++k) {
    Vec3 C, N;
    frame(m.v[k].x(), C, N);
    const Vec3 B = Vec3::UnitZ();
    const double y = m.v[k].y(), z = m.v[k].z(), ny = m.n[k].y(), nz = m.n[k].z();
    const Vec3 want = C + (c * y - s * z) * N + (s * y + c * z) * B;
    const Vec3 wantN = (c * ny - s * nz) * N + (s * ny + c * nz) * B;
    worst = std::max(worst, (out[k] - want).norm());
    worstN = std::max(worstN, (normals[k] - wantN).norm());
    // distance to the arc: around its centre (0, rho) in the plane, and off it in z
    const double q = std::hypot(out[k].x(), out[k].y() - rho);
    worstR = std::max(worstR, std::abs(std::hypot(q - rho, out[k].z()) - r));
  }
  EXPECT_LE(worst, 1e-3 * r);
  EXPECT_LE(worstN, 1e-3);
  EXPECT_LE(worstR, 1e-3 * r);
  std::printf(
      "[ figure ] bent bar: position error / r %.3g, normal error %.3g, distance "
      "change / r %.3g, roll %.4f rad\n",
      worst / r, worstN, worstR / r, phi);
  // At rest the normals are the input's.
  b.deform(curveOf(segment(L, n)), out, &normals);
  EXPECT_LE(fixtures::maxDistance(normals, m.n), 1e-12);
}

// Discrete curvature at each point of a polyline (turning angle over the mean edge length).
std::vector<double> curvature(const std::vector<Vec3>& p) {
  std::vector<double> k(p.size(), 0.0);
  for (std::size_t j = 1; j + 1 < p.size(); ++j) {
    const Vec3 a = p[j] - p[j - 1], b = p[j + 1] - p[j];
    const double angle = std::atan2(a.cross(b).norm(), a.dot(b));
    k[j] = angle / (0.5 * (a.norm() + b.norm()));
  }
  return k;
}

// Faces whose deformed normal points against the turned normals of their vertices.
TEST(Axial, NoFlippedFaceWhereTheBendLeavesRoom) {
  std::mt19937 rng(2024);
  const double L = 20, r = 0.3;
  const int n = 400;
  const TestMesh m = bar(L, r, 800, 16);
  const AxialBinding b(m.v, curveOf(segment(L, n)), {}, &m.n);
  std::uniform_real_distribution<double> amp(0.2, 0.6), freq(0.5, 2.5), phase(0, 2 * M_PI);
  std::normal_distribution<double> g(0, 1);
  std::size_t tested = 0, foldsSeen = 0;
  for (int trial = 0; trial < 8; ++trial) {
    Vec3 dir[3];
    double a[3], w[3], ph[3];
    for (int k = 0; k < 3; ++k)
      dir[k] = Vec3(g(rng), g(rng), g(rng)).normalized(), a[k] = amp(rng), w[k] = freq(rng),
      ph[k] = phase(rng);
    const std::vector<Vec3> target = fixtures::sampleByParameter(
        [&](double t) {
          Vec3 p(t, 0, 0);
          for (int k = 0; k < 3; ++k)
            p += a[k] * std::sin(w[k] * t + ph[k]) * dir[k];
          return p;
        },
        0, L, n);
    const std::vector<double> kappa = curvature(target);
    const auto localKappa = [&](std::size_t v) {
      const int i = b.place(v).edge;
      double k = 0;
      for (int j = std::max(0, i - 1); j <= std::min(n - 1, i + 2); ++j)
        k = std::max(k, kappa[j]);
      return k;
    };
    std::vector<Vec3> out, normals;
    std::vector<std::uint32_t> folds;
    skin::AxialDeformOptions o;
    o.folds = &folds;
    skin::AxialPose pose;
    b.pose(curveOf(target), pose);
    out.resize(m.v.size()), normals.resize(m.v.size());
    b.deform(pose, out.data(), normals.data(), o);
    for (const auto& f : m.f) {
      double k = 0;
      for (int c : f)
        k = std::max(k, localKappa(c));
      if (k * r >= 0.9) continue;
      ++tested;
      const Vec3 nf = (out[f[1]] - out[f[0]]).cross(out[f[2]] - out[f[0]]);
      EXPECT_GT(nf.dot(normals[f[0]] + normals[f[1]] + normals[f[2]]), 0)
          << "trial " << trial << " face " << f[0];
    }
    for (std::uint32_t v : folds)
      EXPECT_GE(localKappa(v) * r, 0.8) << "vertex " << v << " reported folded";
    foldsSeen += folds.size();
  }
  std::printf(
      "[ figure ] random curves: %zu faces with kappa r < 0.9 tested, none flipped; "
      "%zu fold reports\n",
      tested, foldsSeen);
  EXPECT_GT(tested, m.f.size() * 4);
  EXPECT_GT(foldsSeen, 0u);  // the curves are bent enough somewhere for the report to matter
}

// A polyline of 4 unit edges on x, bent by 60 degrees at point 2; a fine bar across it.
TEST(Axial, ContinuousAcrossASharpJoint) {
  const double r = 0.2, alpha = M_PI / 3;
  const std::vector<Vec3> rest = segment(4, 5);
  std::vector<Vec3> target = rest;
  const Eigen::AngleAxisd turn(alpha, Vec3::UnitZ());
  for (int i = 3; i < 5; ++i)
    target[i] = rest[2] + turn * (rest[i] - rest[2]);
  const TestMesh m = bar(3.6, r, 361, 32, 0.2);
  const AxialBinding b(m.v, curveOf(rest), {}, &m.n);
  EXPECT_EQ(b.summary().folded, 0u);
  std::vector<Vec3> out, normals;
  std::vector<std::uint32_t> folds;
  skin::AxialDeformOptions o;
  o.folds = &folds;
  b.deform(curveOf(target), out, &normals, o);
  EXPECT_TRUE(folds.empty());
  double most = 0, least = 1e9;
  for (const auto& f : m.f)
    for (int e = 0; e < 3; ++e) {
      const int p = f[e], q = f[(e + 1) % 3];
      const double ratio = (out[p] - out[q]).norm() / (m.v[p] - m.v[q]).norm();
      most = std::max(most, ratio), least = std::min(least, ratio);
    }
  // The frames turn by alpha / 2 along each edge beside the joint: stretch <= 1 + r alpha.
  std::printf("[ figure ] sharp joint (60 deg, r 0.2): edge length ratios %.4f to %.4f\n", least,
              most);
  EXPECT_LE(most, 1 + r * alpha);
  EXPECT_GE(least, 1 - r * alpha);
  for (const auto& f : m.f) {
    const Vec3 nf = (out[f[1]] - out[f[0]]).cross(out[f[2]] - out[f[0]]);
    ASSERT_GT(nf.dot(normals[f[0]] + normals[f[1]] + normals[f[2]]), 0);
  }
}

TEST(Axial, BeyondTheEndsFollowsTheEndFrames) {
  std::mt19937 rng(11);
  const std::vector<Vec3> rest = fixtures::randomCurve(rng, 20, 0.5);
  const std::vector<Quat> R = morph::computeFrames(rest, morph::FrameType::Rpaf);
  const Vec3 T0 = (rest[1] - rest[0]).normalized(), Tn = (rest[19] - rest[18]).normalized();
  std::vector<Vec3> v;
  std::normal_distribution<double> g(0, 0.05);
  for (int k = 1; k <= 10; ++k)
    v.push_back(rest[0] - 0.1 * k * T0 + Vec3(g(rng), g(rng), g(rng)));
  for (int k = 1; k <= 10; ++k)
    v.push_back(rest[19] + 0.1 * k * Tn + Vec3(g(rng), g(rng), g(rng)));
  const AxialBinding b(v, curveOf(rest));
  EXPECT_EQ(b.summary().beforeStart, 10u);
  EXPECT_EQ(b.summary().afterEnd, 10u);
  const std::vector<Vec3> target = fixtures::randomCurve(rng, 20, 0.5);
  const std::vector<Quat> Rt = morph::computeFrames(target, morph::FrameType::Rpaf);
  std::vector<Vec3> out;
  b.deform(curveOf(target), out);
  for (int k = 0; k < 20; ++k) {
    const int i = k < 10 ? 0 : 19, e = k < 10 ? 0 : 18;
    const Vec3 want = target[i] + Rt[e] * (R[e].conjugate() * (v[k] - rest[i]));
    EXPECT_LE((out[k] - want).norm(), 1e-12 * sizeOf(v)) << k;
    EXPECT_TRUE(b.place(k).end);
  }
}

// A torus around a loop of 64 edges; rings just either side of the seam (point 0) stay together.
TEST(Axial, ClosedLoopHasNoSeam) {
  const std::vector<Vec3> rest = loop(64, 3), target = loop(64, 3, 0.2, 0.6);
  const double delta = 1e-7, r = 0.5;
  std::vector<Vec3> v;
  const double at[] = {0, 0.7, 2.1, M_PI};
  for (double a0 : at)
    for (double side : {-1.0, 1.0})
      for (int j = 0; j < 16; ++j) {
        const double a = a0 + side * delta, t = 2 * M_PI * j / 16;
        const Vec3 radial(std::cos(a), std::sin(a), 0);
        v.push_back((3 + r * std::cos(t)) * radial + Vec3(0, 0, r * std::sin(t)));
      }
  const AxialBinding b(v, curveOf(rest));
  EXPECT_TRUE(b.closed());
  EXPECT_EQ(b.summary().ambiguous, 0u);
  std::vector<Vec3> out;
  b.deform(curveOf(target), out);
  double gap = 0;
  for (std::size_t ring = 0; ring < 4; ++ring)
    for (int j = 0; j < 16; ++j) {
      const std::size_t p = ring * 32 + j, q = p + 16;
      if (ring == 0) gap = std::max(gap, (out[p] - out[q]).norm());
      EXPECT_LE((out[p] - out[q]).norm(), 1e3 * delta) << "angle " << at[ring] << " vertex " << j;
    }
  std::printf("[ figure ] loop seam: rings 2e-7 apart across it end %.3g apart\n", gap);
}

TEST(Axial, ZoneFalloffAndWeights) {
  const std::vector<Vec3> rest = segment(4, 41);
  std::vector<Vec3> target;
  for (const Vec3& p : rest)
    target.emplace_back(p.x(), 0.2 * std::sin(p.x()), 0.1 * p.x() * p.x());
  std::vector<Vec3> v, n;
  for (double d : {0.1, 0.4, 0.6})
    for (int k = 0; k < 20; ++k) {
      const double a = 0.3 * k;
      v.emplace_back(0.1 + 0.19 * k, d * std::cos(a), d * std::sin(a));
      n.emplace_back(0, std::cos(a), std::sin(a));
    }
  AxialOptions zone;
  zone.zone = 0.3, zone.falloff = 0.2;
  const AxialBinding full(v, curveOf(rest), {}, &n), zoned(v, curveOf(rest), zone, &n);
  EXPECT_EQ(zoned.summary().still, 20u);
  EXPECT_EQ(zoned.summary().partial, 20u);
  std::vector<Vec3> a, an, z, zn;
  full.deform(curveOf(target), a, &an);
  zoned.deform(curveOf(target), z, &zn);
  const double w = 0.5;  // 1 - smoothstep((0.4 - 0.3) / 0.2)
  for (int k = 0; k < 20; ++k) {
    EXPECT_EQ(std::memcmp(&z[k], &a[k], sizeof(Vec3)), 0);  // inside the zone: as without one
    EXPECT_LE((z[20 + k] - ((1 - w) * v[20 + k] + w * a[20 + k])).norm(), 1e-15);
    EXPECT_NEAR(zoned.place(20 + k).weight, w, 1e-15);
    EXPECT_EQ(std::memcmp(&z[40 + k], &v[40 + k], sizeof(Vec3)), 0);  // outside: the input's bits
    EXPECT_EQ(std::memcmp(&zn[40 + k], &n[40 + k], sizeof(Vec3)), 0);
    EXPECT_NEAR(zn[20 + k].norm(), 1, 1e-12);
  }
  // Caller's weights: 0 keeps the bits, 1 is the full deformation.
  std::vector<double> weights(v.size());
  for (std::size_t k = 0; k < v.size(); ++k)
    weights[k] = k % 2 ? 0.0 : 1.0;
  const AxialBinding weighted(v, curveOf(rest), {}, &n, &weights);
  std::vector<Vec3> p, pn;
  weighted.deform(curveOf(target), p, &pn);
  for (std::size_t k = 0; k < v.size(); ++k) {
    const Vec3& want = k % 2 ? v[k] : a[k];
    const Vec3& wantN = k % 2 ? n[k] : an[k];
    EXPECT_EQ(std::memcmp(&p[k], &want, sizeof(Vec3)), 0) << k;
    EXPECT_EQ(std::memcmp(&pn[k], &wantN, sizeof(Vec3)), 0) << k;
  }
}

// A falloff given as a percentage of the zone ("80%": 0.8 of it, skin::parseFalloff, the rule
// scenes, the command line and Python share) is that many world units of falloff.
TEST(Axial, FalloffAsAPercentageOfTheZone) {
  const std::vector<Vec3> rest = segment(4, 41);
  std::vector<Vec3> target, v;
  for (const Vec3& p : rest)
    target.emplace_back(p.x(), 0.2 * std::sin(p.x()), 0.1 * p.x() * p.x());
  for (double d : {0.1, 0.4, 0.6})
    for (int k = 0; k < 20; ++k)
      v.emplace_back(0.1 + 0.19 * k, d * std::cos(0.3 * k), d * std::sin(0.3 * k));
  AxialOptions percent, world;
  percent.zone = world.zone = 0.25;
  skin::parseFalloff(" 80 %", percent);
  EXPECT_TRUE(percent.falloffOfZone);
  EXPECT_EQ(percent.falloff, 0.8);
  world.falloff = 0.8 * 0.25;
  EXPECT_EQ(skin::resolveFalloff(percent).falloff, world.falloff);
  const AxialBinding a(v, curveOf(rest), percent), b(v, curveOf(rest), world);
  EXPECT_EQ(a.summary().partial, 20u);
  EXPECT_EQ(a.summary().still, 20u);
  EXPECT_NEAR(a.place(20).weight, 1 - 0.75 * 0.75 * (3 - 2 * 0.75), 1e-12);  // t = 0.15 / 0.2
  std::vector<Vec3> pa, pb;
  a.deform(curveOf(target), pa);
  b.deform(curveOf(target), pb);
  EXPECT_EQ(std::memcmp(pa.data(), pb.data(), pa.size() * sizeof(Vec3)), 0);
  // World units as before; a number's text alike.
  AxialOptions o;
  skin::parseFalloff("0.25", o);
  EXPECT_FALSE(o.falloffOfZone);
  EXPECT_EQ(o.falloff, 0.25);
  for (const char* bad :
       {"", "%", "abc", "20%%", "-1", "-5%", "inf", "nan%", "1e400", "0.2x", "2,5"})
    EXPECT_THROW(skin::parseFalloff(bad, o, "--falloff"), skin::InvalidOptions) << bad;
  try {
    skin::parseFalloff("x%", o, "--falloff");
  } catch (const skin::InvalidOptions& e) {
    EXPECT_NE(std::string(e.what()).find("--falloff is 'x%'"), std::string::npos) << e.what();
  }
  AxialOptions noZone;
  skin::parseFalloff("20%", noZone);
  EXPECT_THROW(skin::resolveFalloff(noZone),
               skin::InvalidOptions);  // a fraction of an infinite zone
  EXPECT_THROW(AxialBinding(v, curveOf(rest), noZone), skin::InvalidOptions);
}

// A linear twist of the target's frames (angle k s) turns the bar's cross-sections by k s.
TEST(Axial, TwistAndScaleFields) {
  const double L = 4, k = 1.0;
  const int n = 81;
  const std::vector<Vec3> rest = segment(L, n);
  const TestMesh m = bar(L, 0.3, 41, 12);
  const AxialBinding b(m.v, curveOf(rest));
  Curve twisted{rest, morph::computeFrames(rest, morph::FrameType::Rpaf)};
  for (int i = 0; i + 1 < n; ++i)
    twisted.frames[i] = twisted.frames[i] * morph::rotX(k * L * (i + 0.5) / (n - 1));
  std::vector<Vec3> out;
  b.deform(twisted, out);
  const Quat R0 = twisted.frames[0] * morph::rotX(-k * L * 0.5 / (n - 1));  // the untwisted frame
  const double h = L / (n - 1);
  for (std::size_t v = 0; v < m.v.size(); ++v) {
    const double s = m.v[v].x();
    if (s < h || s > L - h) continue;  // the end edges go to the end frames, twist k h / 2 short
    const Vec3 local = R0.conjugate() * Vec3(0, m.v[v].y(), m.v[v].z());
    const Vec3 want = Vec3(s, 0, 0) + R0 * (morph::rotX(k * s) * local);
    EXPECT_LE((out[v] - want).norm(), 1e-6) << v;
  }
  // Scale 1 at the start to 3 at the end: offsets scaled by 1 + 2 s / L.
  std::vector<double> scale(n);
  for (int i = 0; i < n; ++i)
    scale[i] = 1 + 2.0 * i / (n - 1);
  skin::AxialDeformOptions o;
  o.scale = &scale;
  std::vector<Vec3> scaled;
  b.deform(curveOf(rest), scaled, nullptr, o);
  for (std::size_t v = 0; v < m.v.size(); ++v) {
    const double s = m.v[v].x(), f = 1 + 2 * s / L;
    EXPECT_LE((scaled[v] - Vec3(s, f * m.v[v].y(), f * m.v[v].z())).norm(), 1e-12) << v;
  }
}

// A vertex midway between the legs of a hairpin is as far from both: ambiguous, bound to the
// first leg (the smaller arc length); one near a leg is not. The centre of a half circle is
// as far from every point of it: ambiguous too.
TEST(Axial, AmbiguousVertexIsCounted) {
  const std::vector<Vec3> hairpin = fixtures::hairpin(101);  // legs x = 0 and 0.6, length 2
  const std::vector<Vec3> v{Vec3(0.3, 1.0, 0), Vec3(0.1, 1.0, 0.05), Vec3(0.55, 0.5, 0)};
  const AxialBinding b(v, curveOf(hairpin));
  const double total = morph::polylineLength(hairpin);  // the chords of the bend
  const skin::AxialSummary& s = b.summary();
  ASSERT_EQ(s.ambiguous, 1u);
  EXPECT_EQ(s.ambiguousFirst[0].vertex, 0u);
  EXPECT_NEAR(s.ambiguousFirst[0].arc, 1.0, 1e-9);
  EXPECT_NEAR(s.ambiguousFirst[0].other, total - 1.0, 1e-9);
  EXPECT_NEAR(s.ambiguousFirst[0].distance, 0.3, 1e-12);
  EXPECT_NEAR(b.place(0).arc, 1.0, 1e-9);  // the smaller arc length wins
  EXPECT_NEAR(b.place(2).arc, total - 0.5, 1e-9);
  std::vector<Vec3> half;
  for (int i = 0; i <= 64; ++i)
    half.emplace_back(2 * std::cos(M_PI * i / 64), 2 * std::sin(M_PI * i / 64), 0);
  const AxialBinding c(std::vector<Vec3>{Vec3::Zero(), Vec3(0, 1.9, 0)}, curveOf(half));
  ASSERT_EQ(c.summary().ambiguous, 1u);
  EXPECT_EQ(c.summary().ambiguousFirst[0].vertex, 0u);
}

TEST(Axial, SameBitsOnOneThread) {
  std::mt19937 rng(5);
  const std::vector<Vec3> rest = fixtures::randomCurve(rng, 50);
  const std::vector<Vec3> v = around(rest, rng, 50000, 0.3);
  const AxialBinding b(v, curveOf(rest));
  const std::vector<Vec3> target = fixtures::randomCurve(rng, 50);
  std::vector<Vec3> many, one;
  b.deform(curveOf(target), many);
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    b.deform(curveOf(target), one);
  }
  EXPECT_EQ(std::memcmp(many.data(), one.data(), many.size() * sizeof(Vec3)), 0);
}

struct StopNow final : io::Interrupter {
  bool stopRequested() const override { return true; }
  int signal() const override { return 15; }
};

TEST(Axial, StopsWhenAsked) {
  std::mt19937 rng(9);
  const std::vector<Vec3> rest = fixtures::randomCurve(rng, 20);
  const std::vector<Vec3> v = around(rest, rng, 1000, 0.3);
  const StopNow stop;
  try {
    AxialBinding(v, curveOf(rest), {}, nullptr, nullptr, &stop);
    ADD_FAILURE() << "binding did not stop";
  } catch (const io::Interrupted& e) {
    EXPECT_EQ(e.signal(), 15);
  }
  const AxialBinding b(v, curveOf(rest));
  std::vector<Vec3> out;
  skin::AxialDeformOptions o;
  o.interrupter = &stop;
  EXPECT_THROW(b.deform(curveOf(rest), out, nullptr, o), io::Interrupted);
}

template <class E>
void expectThrow(const std::function<void()>& f, const std::string& part) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one naming " << part;
  } catch (const E& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

TEST(Axial, BadArgumentsAreNamed) {
  const std::vector<Vec3> rest = segment(2, 5), v{Vec3(0.5, 0.1, 0), Vec3(1, 0, 0.2)};
  const std::vector<Vec3> badN{Vec3(0, 1, 0)};
  const std::vector<double> badW{0.5, 1.5};
  AxialOptions zero;
  zero.zone = 0;
  AxialOptions negFall;
  negFall.falloff = -1;
  expectThrow<skin::InvalidOptions>([&] { AxialBinding(v, curveOf(rest), {}, &badN); }, "normals");
  expectThrow<skin::InvalidOptions>([&] { AxialBinding(v, curveOf(rest), {}, nullptr, &badW); },
                                    "weight 1");
  expectThrow<skin::InvalidOptions>([&] { AxialBinding(v, curveOf(rest), zero); }, "zone");
  expectThrow<skin::InvalidOptions>([&] { AxialBinding(v, curveOf(rest), negFall); }, "falloff");
  const std::vector<Vec3> nan{Vec3(0, NAN, 0)};
  expectThrow<skin::InvalidOptions>([&] { AxialBinding(nan, curveOf(rest)); }, "vertex 0");
  expectThrow<morph::InvalidCurve>([&] { AxialBinding(v, curveOf({Vec3(0, 0, 0)})); },
                                   "rest curve");
  const AxialBinding b(v, curveOf(rest));
  std::vector<Vec3> out;
  expectThrow<morph::InvalidCurve>([&] { b.deform(curveOf(segment(2, 6)), out); },
                                   "target curve has 6 points");
  Curve unadapted{rest, std::vector<Quat>(4, Quat::Identity())};
  unadapted.points[2].y() = 0.5;
  expectThrow<skin::InvalidOptions>([&] { b.deform(unadapted, out); }, "frame 1 is not adapted");
  const std::vector<double> scale{1, 1, -1, 1, 1};
  skin::AxialDeformOptions o;
  o.scale = &scale;
  expectThrow<skin::InvalidOptions>([&] { b.deform(curveOf(rest), out, nullptr, o); },
                                    "scale: value 2");
}

}  // namespace
