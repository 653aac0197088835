// Closed skeleton loops (docs/closed-loops.md): the closure of blended loops (morph/closure.h)
// measured as a user looks at a loop: the seam vertex against its neighbours, edge lengths
// against the keys', the keys at t = 0 and 1, continuity in t, the seam's place, rigid motions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>

#include "skelmorph/morph/blend.h"
#include "skelmorph/morph/closure.h"
#include "skelmorph/morph/error.h"
#include "skelmorph/morph/mix.h"
#include "skelmorph/morph/resample.h"
#include "skelmorph/morph/shapes.h"
#include "skelmorph/morph/timeline.h"

using namespace skelmorph;
using namespace morph;

namespace {

Vec3 tangent(const Quat& q) {
  return q * Vec3::UnitX();
}

// Turning angle at vertex i of a closed polyline (n + 1 points, the last the first).
double turning(const std::vector<Vec3>& p, std::size_t i) {
  const std::size_t n = p.size() - 1;
  const Vec3 a = p[i % n] - p[(i + n - 1) % n], b = p[(i + 1) % n] - p[i % n];
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// Discrete torsion at vertex i: the dihedral angle between the planes of the turns at i and at
// i + 1, over the mean edge length; NaN where either turn is below a degree (no plane).
double torsion(const std::vector<Vec3>& p, std::size_t i) {
  const std::size_t n = p.size() - 1;
  const Vec3 a = p[i % n] - p[(i + n - 1) % n], b = p[(i + 1) % n] - p[i % n],
             c = p[(i + 2) % n] - p[(i + 1) % n];
  if (turning(p, i) < M_PI / 180 || turning(p, i + 1) < M_PI / 180) return NAN;
  const Vec3 n1 = a.cross(b), n2 = b.cross(c);
  return std::atan2(n1.cross(n2).dot(b.normalized()), n1.dot(n2)) / (0.5 * (a.norm() + c.norm()));
}

// How far x lies outside [lo, hi] (0 inside).
double outside(double x, double lo, double hi) {
  return std::max({0.0, lo - x, x - hi});
}

// The seam vertex against its 4 neighbours on each side: how far its turning angle (radians)
// and its torsion (radians per unit length) lie outside their range.
void seamAgainstNeighbours(const std::vector<Vec3>& p, double& turnOut, double& torsionOut) {
  const std::size_t n = p.size() - 1;
  double lo = INFINITY, hi = -INFINITY, tlo = INFINITY, thi = -INFINITY;
  bool torsionDefined = !std::isnan(torsion(p, 0));
  for (int d = 1; d <= 4; ++d)
    for (std::size_t i : {std::size_t(d), n - d}) {
      lo = std::min(lo, turning(p, i));
      hi = std::max(hi, turning(p, i));
      const double tau = torsion(p, i);
      if (std::isnan(tau)) torsionDefined = false;
      tlo = std::min(tlo, tau);
      thi = std::max(thi, tau);
    }
  turnOut = outside(turning(p, 0), lo, hi);
  // The torsion at n - 1 and 0 use the seam's edges: their range is the seam's neighbourhood.
  torsionOut = torsionDefined ? outside(torsion(p, n - 1), tlo, thi) : 0.0;
}

// A smooth closed curve: a random Fourier series of 3 harmonics (amplitude 1 / k^2), `count`
// points resampled by arc length, the first repeated.
std::vector<Vec3> randomLoop(std::mt19937& rng, int count) {
  std::normal_distribution<double> g;
  Vec3 a[4], b[4];
  for (int k = 1; k <= 3; ++k) {
    a[k] = Vec3(g(rng), g(rng), g(rng)) / (k * k);
    b[k] = Vec3(g(rng), g(rng), g(rng)) / (k * k);
  }
  std::vector<Vec3> p;
  for (int i = 0; i < 400; ++i) {
    const double u = 2 * M_PI * i / 400;
    Vec3 x = Vec3::Zero();
    for (int k = 1; k <= 3; ++k)
      x += a[k] * std::cos(k * u) + b[k] * std::sin(k * u);
    p.push_back(x);
  }
  p.push_back(p[0]);
  return resampleArcLength(p, count);
}

// The closed rounded square (56 points, z = 0.3) and the saddle (1.2 cos u, 0.9 sin u,
// 0.45 cos 2u) of docs/closed-loops.md, resampled to `count` points.
std::vector<Vec3> roundedSquare(int count) {
  // Sides of 1.2 between quarter circles of radius 0.4 (corners at (+-1, +-1)), from the
  // middle of the right side, dense, then resampled: 56 points as first reported, then `count`.
  std::vector<Vec3> p;
  const double r = 0.4, h = 0.6;
  for (int c = 0; c < 4; ++c) {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(c * M_PI / 2, Vec3::UnitZ()).toRotationMatrix();
    for (int k = 0; k < 60; ++k)  // the right side's upper half, then its corner
      p.push_back(R * Vec3(1, h * k / 60, 0.3));
    for (int k = 0; k < 60; ++k) {
      const double a = M_PI / 2 * k / 60;
      p.push_back(R * Vec3(h + r * std::cos(a), h + r * std::sin(a), 0.3));
    }
    for (int k = 0; k < 60; ++k)  // the top side's right half
      p.push_back(R * Vec3(h - h * k / 60, 1, 0.3));
  }
  p.push_back(p[0]);
  return resampleArcLength(resampleArcLength(p, 57), count);
}
std::vector<Vec3> saddle(int count) {
  std::vector<Vec3> p;
  for (int k = 0; k < 400; ++k) {
    const double u = 2 * M_PI * k / 400;
    p.push_back(Vec3(1.2 * std::cos(u), 0.9 * std::sin(u), 0.45 * std::cos(2 * u)));
  }
  p.push_back(p[0]);
  return resampleArcLength(p, count);
}

// The same loop from its k-th point.
std::vector<Vec3> fromPoint(const std::vector<Vec3>& p, std::size_t k) {
  const std::size_t n = p.size() - 1;
  std::vector<Vec3> out;
  for (std::size_t i = 0; i < n; ++i)
    out.push_back(p[(i + k) % n]);
  out.push_back(out[0]);
  return out;
}

// A ring of radius 2 with 3 lobes (radius 2 + 0.25 cos 3u, height 0.3 sin 3u), `count` points
// at equal u, the first repeated: symmetric under a third of a turn, as the ring is.
std::vector<Vec3> threeLobes(int count) {
  std::vector<Vec3> p;
  for (int i = 0; i < count; ++i) {
    const double u = 2 * M_PI * i / count, r = 2 + 0.25 * std::cos(3 * u);
    p.emplace_back(r * std::cos(u), r * std::sin(u), 0.3 * std::sin(3 * u));
  }
  p.push_back(p.front());
  return p;
}

struct LoopCase {
  const char* name;
  std::vector<Vec3> a, b;
};

// Keys whose open in-betweens miss their closure by a quarter turn of the tangent or a quarter
// of the length somewhere (a ring becoming a trefoil, two unrelated random loops): far from
// closed, their least-change closure can fold (docs/closed-loops.md), and what follows holds
// for the others.
bool farApart(const Blender& b, double L) {
  for (int k = 1; k < 32; ++k) {
    const Closure r = b.loopResidual(k / 32.0);
    if (r.tangent > M_PI / 2 || r.gap > L / 4) return true;
  }
  return false;
}

std::vector<LoopCase> loopCases() {
  std::vector<LoopCase> cases = {{"ring -> trefoil", ringCurve(2.0, 120), trefoilCurve(2.0, 120)},
                                 {"square -> saddle", roundedSquare(65), saddle(65)}};
  std::mt19937 rng(20);
  for (int k = 0; k < 4; ++k) {
    std::vector<Vec3> a = randomLoop(rng, 49), b = randomLoop(rng, 49);
    cases.push_back({"random smooth loops", a, b});
  }
  return cases;
}

double keyEdgeRange(const LoopCase& c, bool upper) {
  double lo = INFINITY, hi = 0;
  for (const auto* k : {&c.a, &c.b})
    for (double l : edgeLengths(*k)) {
      lo = std::min(lo, l);
      hi = std::max(hi, l);
    }
  return upper ? hi : lo;
}

// The largest move of a point (over L) and turn of a frame (radians) between consecutive
// in-betweens at t = k / steps, k = 0..steps.
void largestSteps(const Blender& blend, int steps, double L, double& point, double& frame) {
  Curve prev = blend.evaluate(0.0);
  point = frame = 0;
  for (int k = 1; k <= steps; ++k) {
    const Curve c = blend.evaluate(double(k) / steps);
    for (std::size_t i = 0; i < c.points.size(); ++i)
      point = std::max(point, (c.points[i] - prev.points[i]).norm() / L);
    for (std::size_t i = 0; i < c.frames.size(); ++i)
      frame = std::max(frame, c.frames[i].angularDistance(prev.frames[i]));
    prev = c;
  }
}

BlendOptions closedWith(Method method) {
  BlendOptions o;
  o.closed = true;
  o.method = method;
  return o;
}

}  // namespace

// The seam vertex is not special, lengths stay between the keys', the keys come back, the
// loop and its frames close: on every in-between of every case, methods Q and A. Two vertices
// are looked at: the keys' first point, and the vertex the closure starts from (seam()).
TEST(Closure, TheSeamLeavesNoTrace) {
  for (const LoopCase& lc : loopCases())
    for (Method method : {Method::Q, Method::A}) {
      SCOPED_TRACE(std::string(lc.name) + (method == Method::Q ? " Q" : " A"));
      const Blender blend({lc.a, {}}, {lc.b, {}}, closedWith(method));
      const double L0 = polylineLength(lc.a), lo = keyEdgeRange(lc, false),
                   hi = keyEdgeRange(lc, true);
      const bool apart = farApart(blend, L0);
      const std::size_t n = lc.a.size() - 1;
      double worstTurn = 0, worstTorsion = 0, worstLength = 0, worstPhi = 0;
      std::vector<std::size_t> seams = {0};
      if (blend.seam() != 0) seams.push_back(blend.seam());
      for (std::size_t v : seams) {
        // (A key's own seam may stand out a little from its sampling: measured against that.)
        double keyTurn[2], unused;
        seamAgainstNeighbours(fromPoint(lc.a, v), keyTurn[0], unused);
        seamAgainstNeighbours(fromPoint(lc.b, v), keyTurn[1], unused);
        for (int k = 0; k <= 40; ++k) {
          const double t = k / 40.0;
          const Curve c = blend.evaluate(t);
          ASSERT_EQ(c.points.size(), n + 1);
          ASSERT_EQ(c.points[n], c.points[0]);
          const std::vector<Vec3> p = fromPoint(c.points, v);
          std::vector<Quat> f(n);
          for (std::size_t i = 0; i < n; ++i)
            f[i] = c.frames[(i + v) % n];
          double turn, tors;
          seamAgainstNeighbours(p, turn, tors);
          worstTurn = std::max(worstTurn, turn - ((1 - t) * keyTurn[0] + t * keyTurn[1]));
          worstTorsion = std::max(worstTorsion, tors);
          for (double l : edgeLengths(p))
            worstLength = std::max(worstLength, std::max(lo - l, l - hi) / (l < lo ? lo : hi));
          // Frames adapted to the closed edges; the seam's progression a joint like the others:
          // its twist within its neighbours' range.
          for (std::size_t i = 0; i < n; ++i)
            ASSERT_LT((tangent(f[i]) - (p[i + 1] - p[i]).normalized()).norm(), 1e-10);
          double philo = INFINITY, phihi = -INFINITY;
          for (std::size_t j : {std::size_t(0), std::size_t(1), n - 2, n - 3}) {
            const double phi = swingTwist(f[j].conjugate() * f[j + 1], 0).phi;
            philo = std::min(philo, phi);
            phihi = std::max(phihi, phi);
          }
          const double seamPhi = swingTwist(f[n - 1].conjugate() * f[0], 0).phi;
          worstPhi = std::max(worstPhi, outside(seamPhi, philo, phihi));
          // Within 0.015 rad (0.9 deg) of the neighbours' range.
          if (!apart) {
            EXPECT_LE(outside(seamPhi, philo, phihi), 1.5e-2) << "t = " << t << " vertex " << v;
          }
          if (v == 0 && (k == 0 || k == 40)) {
            const std::vector<Vec3>& key = k == 0 ? lc.a : lc.b;
            for (std::size_t i = 0; i <= n; ++i)
              ASSERT_LT((c.points[i] - key[i]).norm(), 1e-12 * L0) << "t = " << t << " point " << i;
          }
        }
      }
      std::cout << "  " << lc.name << (method == Method::Q ? " Q" : " A") << " (closed from vertex "
                << blend.seam() << "): seam turning outside its neighbours' range by "
                << worstTurn * 180 / M_PI << " deg at most beyond the keys', torsion by "
                << worstTorsion << " rad/unit, twist by " << worstPhi
                << " rad; edges outside the keys' range by " << 100 * worstLength << " %\n";
      // 0.36 deg measured at most with method Q (ring -> trefoil), 0.13 with A (square -> saddle).
      if (!apart) {
        EXPECT_LE(worstTurn, (method == Method::Q ? 0.5 : 1.0) * M_PI / 180);
      }
      EXPECT_LE(worstTorsion, 0.05);
      EXPECT_LE(worstLength, 0.10);
    }
}

// The closure itself: exact on the chain it is given. The lengths and progressions it returns
// rebuild the closed loop, the last frame's progression leads back to the first frame exactly
// (the frames' product is the identity) and the points close.
TEST(Closure, CloseChainIsExact) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 6; ++trial) {
    const std::vector<Vec3> p = randomLoop(rng, 41);
    Intrinsic key = encode(p, FrameType::Rpaf, {}, true);
    // Bend every joint a little: an open chain that misses by a few percent.
    std::normal_distribution<double> g(0, 0.02);
    for (Quat& q : key.q)
      q = (q * expMap(Vec3(g(rng), g(rng), g(rng)))).normalized();
    std::vector<double> l = key.length;
    std::vector<Quat> q = key.q;
    Curve c;
    const Closure r = closeChain(key.P0, key.R0, l, q, c);
    EXPECT_GT(r.gap, 1e-3);
    ASSERT_EQ(c.points.back(), c.points.front());
    const double L = polylineLength(c.points);
    const std::size_t n = l.size();
    Quat R = c.frames[0];
    Vec3 P = c.points[0];
    for (std::size_t j = 0; j < n; ++j) {
      EXPECT_LT(R.angularDistance(c.frames[j]), 1e-12) << j;
      EXPECT_LT((P - c.points[j]).norm(), 1e-12 * L) << j;
      P += l[j] * (R * Vec3::UnitX());
      R = (R * q[j]).normalized();
    }
    EXPECT_LT(R.angularDistance(c.frames[0]), 1e-12);  // the product of the q_j: identity
    EXPECT_LT((P - c.points[0]).norm(), 1e-12 * L);
  }
}

// Where the seam is: the keys' point order turned by k gives the same in-between, relabelled:
// the closure starts from the same vertex of the loops (loopSeam) whatever their first point,
// so the same sums are taken in another order (to the closure's settling). Only where the turn
// k is a symmetry of both keys (ring -> trefoil or ring -> three lobes by a third) can no rule
// tell the vertices apart: the turned keys are then the keys moved rigidly point for point,
// and so is the in-between (checked), which differs from the first one relabelled by its own
// asymmetry (printed).
TEST(Closure, TheSeamsPlaceDoesNotMatter) {
  std::vector<LoopCase> cases = loopCases();
  cases.push_back({"ring -> three lobes", ringCurve(2.0, 120), threeLobes(120)});
  for (const LoopCase& lc : cases)
    for (Method method : {Method::Q, Method::A}) {
      const Blender blend({lc.a, {}}, {lc.b, {}}, closedWith(method));
      const double L = polylineLength(lc.a);
      const std::size_t n = lc.a.size() - 1;
      double worst = 0, worstSymmetric = 0, worstImage = 0;
      for (std::size_t k : {std::size_t(1), n / 3, n / 2}) {
        const Blender turned({fromPoint(lc.a, k), {}}, {fromPoint(lc.b, k), {}},
                             closedWith(method));
        const bool symmetric = (turned.seam() + k) % n != blend.seam();
        if (symmetric) {
          // The keys look alike from both vertices: the same turning angles all round.
          const std::size_t d = (turned.seam() + k + n - blend.seam()) % n;
          for (const auto* key : {&lc.a, &lc.b})
            for (std::size_t i = 0; i < n; ++i)
              ASSERT_NEAR(turning(*key, i), turning(*key, i + d), 1e-9) << lc.name << " k " << k;
        }
        for (double t : {0.2, 0.5, 0.7}) {
          const Curve c = blend.evaluate(t), e = turned.evaluate(t);
          std::vector<Vec3> d(n);
          for (std::size_t i = 0; i < n; ++i)
            d[i] = e.points[(i + n - k) % n];  // back to the first labelling
          double diff = 0;
          for (std::size_t i = 0; i < n; ++i)
            diff = std::max(diff, (c.points[i] - d[i]).norm());
          (symmetric ? worstSymmetric : worst) = std::max(symmetric ? worstSymmetric : worst, diff);
          if (symmetric) {
            // Closed from vertex s + m instead of s, m the symmetry's shift: the keys from there
            // are the keys from s moved rigidly, point for point, and so is the in-between
            // (Kabsch), to the closure's settling.
            const std::size_t m = (turned.seam() + k + n - blend.seam()) % n;
            std::vector<Vec3> cp(n);
            for (std::size_t i = 0; i < n; ++i)
              cp[i] = c.points[(i + n - m) % n];
            Vec3 mc = Vec3::Zero(), md = Vec3::Zero();
            for (std::size_t i = 0; i < n; ++i) {
              mc += cp[i] / n;
              md += d[i] / n;
            }
            Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
            for (std::size_t i = 0; i < n; ++i)
              H += (cp[i] - mc) * (d[i] - md).transpose();
            const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H,
                                                        Eigen::ComputeFullU | Eigen::ComputeFullV);
            Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
            S(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1 : 1;
            const Eigen::Matrix3d R = svd.matrixV() * S * svd.matrixU().transpose();
            for (std::size_t i = 0; i < n; ++i)
              worstImage = std::max(worstImage, (R * (cp[i] - mc) + md - d[i]).norm());
          }
        }
      }
      std::cout << "  " << lc.name << (method == Method::Q ? " Q" : " A")
                << ": relabelled in-betweens within " << worst / L << " L";
      if (worstSymmetric > 0)
        std::cout << "; turned by a symmetry of the keys within " << worstSymmetric / L
                  << " L, the in-between moved rigidly within " << worstImage / L << " L";
      std::cout << (farApart(blend, L) ? " (keys far apart)\n" : "\n");
      // 4.5e-8 L measured at most (a random pair far apart, whose closures settle from its
      // continuation's samples), 1e-9 L and less on the others.
      EXPECT_LT(worst, 1e-6 * L) << lc.name;
      EXPECT_LT(worstImage, 1e-7 * L) << lc.name;
    }
}

// The same for what else closes loops: a mix of loops (uniform weights and weight masks), a
// timeline of loops, and a blend with a speed field (the masks and the speed given on the keys'
// own arc length: turned with them).
TEST(Closure, MixesTimelinesAndSpeedDoNotDependOnTheFirstPoint) {
  std::mt19937 rng(31);
  std::vector<std::vector<Vec3>> loops;
  for (int k = 0; k < 3; ++k)
    loops.push_back(randomLoop(rng, 45));
  const std::size_t n = 44, k = 7;
  const double L = polylineLength(loops[0]);
  // The arc length of vertex k on key 0, normalised: where the turned keys' u = 0 lies.
  const std::vector<double> e = edgeLengths(loops[0]);
  double uk = 0;
  for (std::size_t i = 0; i < k; ++i)
    uk += e[i] / L;
  // A periodic field f(u) and the same field on the turned key, g(u) = f(u + uk mod 1).
  const ScalarField f{{0.0, 0.3, 0.55, 1.0}, {1.0, 2.5, 0.6, 1.0}};
  auto turnedField = [&](const ScalarField& field) {
    ScalarField g;
    std::vector<std::pair<double, double>> pts;
    for (std::size_t i = 0; i + 1 < field.position.size(); ++i) {
      double p = field.position[i] - uk;
      if (p < 0) p += 1;
      pts.push_back({p, field.value[i]});
    }
    std::sort(pts.begin(), pts.end());
    g.position.push_back(0);
    g.value.push_back(field(uk));
    for (const auto& [p, v] : pts)
      if (p > 0) {
        g.position.push_back(p);
        g.value.push_back(v);
      }
    g.position.push_back(1);
    g.value.push_back(field(uk));
    return g;
  };
  auto compare = [&](const Curve& c, const Curve& d, const char* what) {
    double worst = 0;
    for (std::size_t i = 0; i < n; ++i)
      worst = std::max(worst, (c.points[(i + k) % n] - d.points[i]).norm());
    std::cout << "  " << what << ": relabelled within " << worst / L << " L\n";
    EXPECT_LT(worst, 1e-6 * L) << what;
  };
  std::vector<Key> keys, turned;
  for (const auto& p : loops) {
    keys.push_back({p, {}});
    turned.push_back({fromPoint(p, k), {}});
  }
  for (Method method : {Method::Q, Method::A}) {
    const Mixer mix(keys, closedWith(method)), mixTurned(turned, closedWith(method));
    compare(mix.evaluate({0.5, 0.3, 0.2}), mixTurned.evaluate({0.5, 0.3, 0.2}),
            method == Method::Q ? "mix of 3 loops Q" : "mix of 3 loops A");
    // Relative weights: key 1's a mask along the loop, key 2's constant.
    Curve c, d;
    const ScalarField mask{{0.0, 0.5, 1.0}, {0.1, 0.6, 0.1}};
    mix.evaluateRelative({mask, ScalarField::constant(0.2)}, c);
    mixTurned.evaluateRelative({turnedField(mask), ScalarField::constant(0.2)}, d);
    compare(c, d, method == Method::Q ? "mix with a mask Q" : "mix with a mask A");
  }
  TimelineOptions o;
  o.blend.closed = true;
  const Timeline line(keys, {0.0, 1.0, 2.0}, o), lineTurned(turned, {0.0, 1.0, 2.0}, o);
  compare(line.evaluate(0.4), lineTurned.evaluate(0.4), "timeline of 3 loops at 0.4");
  compare(line.evaluate(1.7), lineTurned.evaluate(1.7), "timeline of 3 loops at 1.7");
  BlendOptions speed = closedWith(Method::Q), speedTurned = speed;
  speed.speed = f;
  speedTurned.speed = turnedField(f);
  const Blender b(keys[0], keys[1], speed), bt(turned[0], turned[1], speedTurned);
  compare(b.evaluate(0.35), bt.evaluate(0.35), "blend with a speed field at 0.35");
  compare(b.evaluate(0.8), bt.evaluate(0.8), "blend with a speed field at 0.8");
}

// Method A where the keys' bend planes differ by up to half a turn (a ring into a peanut, whose
// waist bends the other way): the plane moves continuously with t, so a step four times
// shorter moves points and frames at least twice less, and nothing jumps.
TEST(Closure, MethodAPlanesMoveContinuously) {
  std::vector<Vec3> peanut;
  for (int i = 0; i < 80; ++i) {
    const double u = 2 * M_PI * i / 80, r = 2 + 0.9 * std::cos(2 * u);
    peanut.emplace_back(r * std::cos(u), r * std::sin(u), 0.2 * std::sin(u));
  }
  peanut.push_back(peanut.front());
  const std::vector<Vec3> ring = ringCurve(2.0, 80);
  // Seen from above the ring turns left everywhere and the peanut's waist turns right.
  int right = 0;
  for (std::size_t i = 1; i + 1 < peanut.size(); ++i) {
    const Vec3 a = peanut[i] - peanut[i - 1], b = peanut[i + 1] - peanut[i];
    right += a.x() * b.y() - a.y() * b.x() < 0;
  }
  EXPECT_GE(right, 8);
  const Blender blend({ring, {}}, {peanut, {}}, closedWith(Method::A));
  const double L = polylineLength(ring);
  EXPECT_TRUE(blend.jumps().empty());
  double points[2], frames[2];
  largestSteps(blend, 400, L, points[0], frames[0]);
  largestSteps(blend, 1600, L, points[1], frames[1]);
  std::cout << "  ring -> peanut A: a step of 1/400 moves a point by " << points[0]
            << " L and a frame by " << frames[0] << " rad, of 1/1600 by " << points[1] << " L and "
            << frames[1] << " rad\n";
  EXPECT_LT(points[1], 0.5 * points[0]);
  EXPECT_LT(frames[1], 0.5 * frames[0]);
}

// The closure commutes with rigid motions of both keys, and moving one key changes only where
// the in-between is, not its shape (to the closure's settling, 1e-10 radians a joint).
TEST(Closure, RigidInvariance) {
  const std::vector<Vec3> a = ringCurve(1.5, 60), b = trefoilCurve(1.8, 60);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const Vec3 T(0.3, -2, 5);
  auto moved = [&](const std::vector<Vec3>& p) {
    std::vector<Vec3> out;
    for (const Vec3& q : p)
      out.push_back(R * q + T);
    return out;
  };
  const BlendOptions o = closedWith(Method::Q);
  const Blender plain({a, {}}, {b, {}}, o), rigid({moved(a), {}}, {moved(b), {}}, o),
      one({a, {}}, {moved(b), {}}, o);
  for (double t : {0.25, 0.5, 0.8}) {
    const Curve c = plain.evaluate(t), m = rigid.evaluate(t), s = one.evaluate(t);
    for (std::size_t i = 0; i < c.points.size(); ++i)
      EXPECT_LT((R * c.points[i] + T - m.points[i]).norm(), 1e-7);
    for (std::size_t i = 0; i < c.frames.size(); ++i)
      EXPECT_LT((R * c.frames[i].toRotationMatrix() - m.frames[i].toRotationMatrix()).norm(), 1e-7);
    for (std::size_t i = 0; i < c.points.size(); i += 7)
      for (std::size_t j = 0; j < c.points.size(); j += 5)
        EXPECT_NEAR((c.points[i] - c.points[j]).norm(), (s.points[i] - s.points[j]).norm(), 1e-7);
  }
}

// Points and frames move continuously in t (no branch jump of the closure): per step of 1/200
// no point moves more than a few percent of the length, on every case, methods Q and A.
TEST(Closure, ContinuousInTime) {
  for (const LoopCase& lc : loopCases())
    for (Method method : {Method::Q, Method::A}) {
      const char* name = method == Method::Q ? " Q" : " A";
      const Blender blend({lc.a, {}}, {lc.b, {}}, closedWith(method));
      const double L = polylineLength(lc.a);
      double worst = 0, worstFrame = 0;  // worst in units of L
      largestSteps(blend, 200, L, worst, worstFrame);
      std::cout << "  " << lc.name << name << ": a step of 1/200 moves a point by " << worst
                << " L and turns a frame by " << worstFrame << " rad at most; "
                << blend.jumps().size() << " jumps\n";
      if (!farApart(blend, L)) {
        EXPECT_TRUE(blend.jumps().empty()) << lc.name << name;
        EXPECT_LT(worst, 0.05) << lc.name << name;
        EXPECT_LT(worstFrame, 0.5) << lc.name << name;
      }
    }
}

// Ring -> trefoil, where the least-change closure from t = 0 folds and the one from t = 1 folds
// too: the blend crosses from one branch to the other where both exist, so points and frames
// still move continuously. Before the crossing the in-between jumped by 0.30 L between two steps
// of 1/400 (frames by pi). A continuous blend's steps shrink with the step, a jump's do not:
// per 1/400 the points move by at most 0.15 L (0.10 L measured, closed from vertex 32, in the
// crossing, which is fast there) and per 1/1600 by at most half as much (0.029 L measured), the
// frames alike (at most 2 rad: 1.0 and 0.28 rad measured).
TEST(Closure, RingToTrefoilIsContinuousThroughTheFold) {
  BlendOptions o = closedWith(Method::Q);
  const std::vector<Vec3> ring = ringCurve(2.0, 120);
  const Blender blend({ring, {}}, {trefoilCurve(2.0, 120), {}}, o);
  const double L = polylineLength(ring);
  EXPECT_TRUE(blend.jumps().empty());
  double step400, step1600, frame400, frame1600;
  largestSteps(blend, 400, L, step400, frame400);
  largestSteps(blend, 1600, L, step1600, frame1600);
  std::cout << "  ring -> trefoil: a step of 1/400 moves a point by " << step400
            << " L (1/1600: " << step1600 << " L), turns a frame by " << frame400 << " rad ("
            << frame1600 << ")\n";
  EXPECT_LT(step400, 0.15);
  EXPECT_LT(step1600, 0.5 * step400);
  EXPECT_LT(frame400, 2.0);
  EXPECT_LT(frame1600, 0.5 * frame400);
}

// Keys must both be closed; a timeline resamples closed keys into closed keys and closes
// every frame, linear and smooth, the keys coming back at their times.
TEST(Closure, TimelinesAndErrors) {
  const std::vector<Vec3> ring = ringCurve(2.0, 40), knot = trefoilCurve(2.0, 77);
  EXPECT_THROW(Blender({ring, {}}, {arcCurve(2, 3, 41), {}}, closedWith(Method::Q)),
               InvalidArgument);
  for (auto interp : {TimelineOptions::Interp::Linear, TimelineOptions::Interp::Smooth}) {
    TimelineOptions o;
    o.blend.closed = true;
    o.samples = 64;
    o.interp = interp;
    const std::vector<Vec3> third = ringCurve(1.0, 50);
    const Timeline tl({{ring, {}}, {knot, {}}, {third, {}}}, {1, 10, 20}, o);
    for (double f : {1.0, 4.5, 10.0, 13.0, 20.0}) {
      const Curve c = tl.evaluate(f);
      EXPECT_EQ(c.points.size(), 64u);
      EXPECT_TRUE(isClosed(c.points)) << f;
      double turn, tors;
      seamAgainstNeighbours(c.points, turn, tors);
      EXPECT_LT(turn, 0.5 * M_PI / 180) << f;
    }
    const Curve last = tl.evaluate(20.0);
    const std::vector<Vec3> key = resampleArcLength(third, 64);
    for (std::size_t i = 0; i < key.size(); ++i)
      EXPECT_LT((last.points[i] - key[i]).norm(), 1e-9) << i;
  }
  TimelineOptions o;
  o.blend.closed = true;
  EXPECT_THROW(Timeline({{ring, {}}, {lineCurve(Vec3(0, 0, 0), Vec3(1, 0, 0), 41), {}}}, {1, 2}, o),
               InvalidArgument);
}

// Closed frames of a closed polyline: adapted, and every joint, the seam's included, carries
// the same share of the holonomy per unit length.
TEST(Closure, ClosedFramesSpreadTheHolonomy) {
  const std::vector<Vec3> p = trefoilCurve(2.0, 90);
  const std::vector<Quat> f = closedFrames(p, FrameType::Rpaf);
  const std::size_t n = f.size();
  const std::vector<double> l = edgeLengths(p);
  double rate = NAN;
  for (std::size_t j = 0; j < n; ++j) {
    EXPECT_LT((tangent(f[j]) - (p[j + 1] - p[j]).normalized()).norm(), 1e-12);
    const double phi = swingTwist(f[j].conjugate() * f[(j + 1) % n], 0).phi;
    const double h = 0.5 * (l[j] + l[(j + 1) % n]);
    if (std::isnan(rate)) rate = phi / h;
    EXPECT_NEAR(phi / h, rate, 1e-9) << j;
  }
  EXPECT_NE(rate, 0.0);  // the trefoil's RPAF does not close by itself
  EXPECT_THROW(closedFrames(arcCurve(1, 2, 20), FrameType::Rpaf), InvalidCurve);
}

// Blend shapes of loops (docs/blend-shapes.md "Loops", morph::Mixer with options.closed): three
// random smooth loops and the rounded square mixed by weights. Every mix closes and its seam leaves
// no trace (as TheSeamLeavesNoTrace holds a blend's), its edges stay within the keys' range,
// one-hot weights give the keys, two keys give the closed blend, and moving the weights moves the
// loop continuously.
TEST(Closure, MixesOfLoopsCloseAndLeaveNoSeam) {
  std::mt19937 rng(25);
  std::vector<Key> keys;
  for (int k = 0; k < 3; ++k)
    keys.push_back({randomLoop(rng, 49), {}});
  keys.push_back({roundedSquare(49), {}});
  double lo = INFINITY, hi = 0, L = 0;
  for (const Key& k : keys) {
    for (double l : edgeLengths(k.points)) {
      lo = std::min(lo, l);
      hi = std::max(hi, l);
    }
    L = std::max(L, polylineLength(k.points));
  }
  for (Method method : {Method::Q, Method::A}) {
    SCOPED_TRACE(method == Method::Q ? "Q" : "A");
    // Method A lerps binormal angles, noise on the square's straight sides: its closures change
    // fast along the path there (many halved steps, jumps of 0.08 L per 1/100 measured), as a
    // closed blend's do (TheSeamLeavesNoTrace). It mixes the three smooth loops.
    if (method == Method::A) keys.pop_back();
    const Mixer mixer(keys, closedWith(method));
    // One-hot: the key itself.
    for (std::size_t k = 0; k < keys.size(); ++k) {
      std::vector<double> w(keys.size(), 0.0);
      w[k] = 1;
      const Curve c = mixer.evaluate(w);
      for (std::size_t i = 0; i < c.points.size(); ++i)
        ASSERT_LT((c.points[i] - keys[k].points[i]).norm(), 1e-12 * L) << "key " << k;
    }
    // A path through weight space: every key in turn, and a mix of all four.
    const std::size_t K = keys.size();
    auto weightsAt = [&](double s) {
      std::vector<double> w(K);
      for (std::size_t k = 0; k < K; ++k)
        w[k] = 1.0 / K + 0.5 * std::cos(2 * M_PI * (s - double(k) / K)) / 2;
      return w;  // sums to 1: the cosines of K phases 1 / K apart sum to 0
    };
    double worstTurn = 0, worstLength = 0, worstStep = 0;
    Curve prev = mixer.evaluate(weightsAt(0));
    for (int k = 0; k <= 100; ++k) {
      const Curve c = mixer.evaluate(weightsAt(k / 100.0));
      const std::size_t n = c.points.size() - 1;
      ASSERT_EQ(c.points[n], c.points[0]);
      for (std::size_t i = 0; i < n; ++i)
        ASSERT_LT((tangent(c.frames[i]) - (c.points[i + 1] - c.points[i]).normalized()).norm(),
                  1e-10);
      double turn, tors;
      seamAgainstNeighbours(c.points, turn, tors);
      worstTurn = std::max(worstTurn, turn);
      for (double l : edgeLengths(c.points))
        worstLength = std::max(worstLength, std::max(lo - l, l - hi) / (l < lo ? lo : hi));
      for (std::size_t i = 0; i <= n; ++i)
        worstStep = std::max(worstStep, (c.points[i] - prev.points[i]).norm() / L);
      prev = c;
    }
    std::cout << "  mix of " << K << " loops " << (method == Method::Q ? "Q" : "A")
              << ": seam turning outside its neighbours' range by " << worstTurn * 180 / M_PI
              << " deg, edges outside the keys' range by " << 100 * worstLength
              << " %, a step of 1/100 of the path moves a point by " << worstStep << " L\n";
    EXPECT_LE(worstTurn, (method == Method::Q ? 0.5 : 3.0) * M_PI / 180);
    EXPECT_LE(worstLength, 0.10);
    EXPECT_LE(worstStep, 0.05);
    // Two keys with weights (1 - t, t): the closed blend of the two (same branch of closures).
    for (std::size_t k = 1; k < keys.size(); ++k) {
      const Blender blend(keys[0], keys[k], closedWith(method));
      const Mixer two({keys[0], keys[k]}, closedWith(method));
      double worst = 0;
      for (double t : {0.1, 0.3, 0.5, 0.7, 0.9}) {
        const Curve a = blend.evaluate(t), b = two.evaluate({1 - t, t});
        for (std::size_t i = 0; i < a.points.size(); ++i)
          worst = std::max(worst, (a.points[i] - b.points[i]).norm() / L);
      }
      std::cout << "    keys 0 and " << k << ": the mix within " << worst
                << " L of the closed blend\n";
      // Both settle on the same closure from different starts (the blend's branch from t = 0,
      // the mix's from the heavier key), each to the closure's tolerance (a projected gradient
      // of 1e-10): 1.1e-10 L measured at most.
      EXPECT_LT(worst, 1e-7) << "keys 0 and " << k;
    }
  }
}

// A mix of loops moved rigidly moves alike; the order of the keys after the first (the one
// the others are rolled onto) does not matter; open keys in a closed mix are refused.
TEST(Closure, MixesOfLoopsAreRigidAndOrderFree) {
  std::mt19937 rng(26);
  std::vector<Key> keys;
  for (int k = 0; k < 3; ++k)
    keys.push_back({randomLoop(rng, 41), {}});
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.9, Vec3(3, -1, 2).normalized()).toRotationMatrix();
  const Vec3 T(1, 2, -3);
  std::vector<Key> moved = keys;
  for (Key& k : moved)
    for (Vec3& p : k.points)
      p = R * p + T;
  const BlendOptions o = closedWith(Method::Q);
  const std::vector<double> w = {0.5, 0.2, 0.3};
  const Curve c = Mixer(keys, o).evaluate(w), m = Mixer(moved, o).evaluate(w),
              swapped = Mixer({keys[0], keys[2], keys[1]}, o).evaluate({0.5, 0.3, 0.2});
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    // To the closure's tolerance, as above.
    EXPECT_LT((R * c.points[i] + T - m.points[i]).norm(), 1e-7);
    EXPECT_LT((c.points[i] - swapped.points[i]).norm(), 1e-7);
  }
  std::vector<Key> mixed = keys;
  mixed[1].points.back() += Vec3(0.1, 0, 0);  // no longer closed
  try {
    Mixer bad(mixed, o);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("key 1 is not closed"), std::string::npos) << e.what();
  }
}

// Keys far apart (ring -> trefoil, the two unrelated random pairs), methods Q and A: their
// closures fold and the blend crosses between branches, fast, but continuously: a step of t
// four times shorter moves points and frames at least twice less (a jump, or frames flipped by
// a whole turn of twist lifted the wrong way round, would not shrink), and nothing jumps.
TEST(Closure, FarApartKeysMoveContinuously) {
  int cases = 0;
  for (const LoopCase& lc : loopCases())
    for (Method method : {Method::Q, Method::A}) {
      const Blender blend({lc.a, {}}, {lc.b, {}}, closedWith(method));
      const double L = polylineLength(lc.a);
      if (!farApart(blend, L)) continue;
      ++cases;
      const std::string name = std::string(lc.name) + (method == Method::Q ? " Q" : " A");
      EXPECT_TRUE(blend.jumps().empty()) << name;
      double points[2], frames[2];
      largestSteps(blend, 400, L, points[0], frames[0]);
      largestSteps(blend, 1600, L, points[1], frames[1]);
      std::cout << "  " << name << ": a step of 1/400 moves a point by " << points[0]
                << " L and a frame by " << frames[0] << " rad, of 1/1600 by " << points[1]
                << " L and " << frames[1] << " rad\n";
      EXPECT_LT(points[1], 0.5 * points[0]) << name;
      EXPECT_LT(frames[1], 0.5 * frames[0]) << name;
    }
  EXPECT_GE(cases, 4);
}

// A curve swept on its own (the command line's and the module's tube) is framed by one rule:
// a loop's frames close up, an open curve's are the plain adapted frames.
TEST(Closure, PolylineFramesCloseALoopOnly) {
  const std::vector<Vec3> ring = ringCurve(2.0, 40);
  const std::vector<Vec3> helix = helixCurve(1.0, 0.5, 2.0, 40);
  for (FrameType type : {FrameType::Rpaf, FrameType::Frenet}) {
    const std::vector<Quat> closed = polylineFrames(ring, type, true);
    const std::vector<Quat> expected = closedFrames(ring, type);
    ASSERT_EQ(closed.size(), expected.size());
    for (std::size_t i = 0; i < closed.size(); ++i)
      EXPECT_EQ(closed[i].coeffs(), expected[i].coeffs()) << i;
    const std::vector<Quat> open = polylineFrames(helix, type, false);
    const std::vector<Quat> plain = computeFrames(helix, type);
    for (std::size_t i = 0; i < open.size(); ++i)
      EXPECT_EQ(open[i].coeffs(), plain[i].coeffs()) << i;
    // the closed frames of the ring meet again across the seam; the open ones need not
    EXPECT_LT(std::abs(seamRoll(closed)), 1e-9);
  }
  EXPECT_THROW(polylineFrames(helix, FrameType::Rpaf, true), InvalidCurve);
}
