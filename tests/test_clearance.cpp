// Clearance (skin::findContacts): analytic oracles — straight lines, circles, a hairpin,
// crossing lines, a figure eight, corners between long segments, children on their parents —
// and an all-pairs reference of the header's rule on random curves.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "skelmorph/io/error.h"
#include "skelmorph/io/interrupter.h"
#include "skelmorph/morph/shapes.h"
#include "skelmorph/skin/clearance.h"
#include "skelmorph/skin/error.h"

using namespace skelmorph;

using morph::Vec3;
using skin::ClearanceCurve;
using skin::ClearanceStats;
using skin::Contact;
using skin::findContacts;

namespace {

ClearanceCurve withReach(std::vector<Vec3> points, double r, bool closed = false) {
  ClearanceCurve c;
  c.reach.assign(points.size(), r);
  c.points = std::move(points);
  c.closed = closed;
  return c;
}

// Straight pieces through `corners`, each cut into pieces of about `step`.
std::vector<Vec3> path(const std::vector<Vec3>& corners, double step) {
  std::vector<Vec3> out{corners[0]};
  for (std::size_t k = 0; k + 1 < corners.size(); ++k) {
    const int n =
        std::max(1, static_cast<int>(std::lround((corners[k + 1] - corners[k]).norm() / step)));
    for (int i = 1; i <= n; ++i)
      out.push_back(corners[k] + (corners[k + 1] - corners[k]) * (double(i) / n));
  }
  return out;
}

std::vector<Vec3> circle(double R, int segments, double angle = 2 * M_PI) {
  std::vector<Vec3> p;
  for (int k = 0; k <= segments; ++k)
    p.emplace_back(R * std::cos(angle * k / segments), R * std::sin(angle * k / segments), 0);
  if (angle == 2 * M_PI) p.back() = p.front();
  return p;
}

// Arc length at point k of a polyline.
double arcAt(const std::vector<Vec3>& p, std::size_t k) {
  double s = 0;
  for (std::size_t i = 0; i < k; ++i)
    s += (p[i + 1] - p[i]).norm();
  return s;
}

double smallestClearance(const std::vector<Contact>& cs) {
  double c = INFINITY;
  for (const Contact& x : cs)
    c = std::min(c, x.clearance);
  return c;
}

}  // namespace

// A straight line: the distance between two points is their separation, so no reach makes
// it touch itself.
TEST(Clearance, StraightLineNeverTouchesItself) {
  for (double r : {0.01, 0.1, 1.0, 100.0})
    EXPECT_TRUE(
        findContacts({withReach(morph::lineCurve(Vec3(0, 0, 0), Vec3(3, 1, 2), 200), r)}).empty())
        << "reach " << r;
}

// On a closed circle the chord 2 R sin(s / 2R) >= (2/pi) s for the shorter arc s <= pi R, so
// points within r_a + r_b are always neighbours, whatever the reach: a reach beyond R is a
// tight bend everywhere (the tube's warning), not a contact. The same points as an open curve
// meet across the seam (separation L there).
TEST(Clearance, ClosedCircleNeverTouchesItselfOpenOneAtItsSeam) {
  const double R = 1;
  const std::vector<Vec3> loop = circle(R, 400);
  for (double r : {0.3, 0.9, 1.5, 5.0}) {
    EXPECT_TRUE(findContacts({withReach(loop, r, true)}).empty()) << "reach " << r;
  }
  const double r = 0.3, L = arcAt(loop, loop.size() - 1);
  const std::vector<Contact> seam = findContacts({withReach(loop, r, false)});
  ASSERT_EQ(seam.size(), 1u);
  EXPECT_NEAR(seam[0].clearance, -2 * r, 1e-12);
  EXPECT_NEAR(seam[0].a0, 0, 1e-12);
  EXPECT_NEAR(seam[0].b1, L, 1e-12);
  EXPECT_NEAR(seam[0].atA, 0, 1e-12);
  EXPECT_NEAR(seam[0].atB, L, 1e-12);
}

// An open circle of angle 2 pi - gamma: the ends, a chord c = 2 R sin(gamma / 2) apart, are
// the closest non-neighbours; they touch iff c < 2r, with clearance c - 2r.
TEST(Clearance, OpenCircleTouchesAcrossItsGap) {
  const double R = 1, gamma = 0.2, chord = 2 * R * std::sin(gamma / 2);
  const std::vector<Vec3> arc = circle(R, 300, 2 * M_PI - gamma);
  EXPECT_TRUE(findContacts({withReach(arc, 0.09)}).empty());  // 0.18 < chord
  const std::vector<Contact> c = findContacts({withReach(arc, 0.15)});
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].clearance, chord - 0.3, 1e-12);
  EXPECT_NEAR(c[0].atA, 0, 1e-12);
  EXPECT_NEAR(c[0].atB, arcAt(arc, arc.size() - 1), 1e-12);
}

// Two straight legs d apart joined by a half circle of radius d/2, reach r. Points x1, x2
// along the legs (from the bend) are |x1 - x2| < w = sqrt(4r^2 - d^2) close and not
// neighbours when x1 + x2 + H > pi r (H: the half circle's arc length): the legs touch iff
// 2r > d, with clearance d - 2r where x1 = x2. For r >= pi (d/2) / (pi - 2) the half circle
// touches nothing, and the contact covers each leg from its free end to x = (pi r - H - w) / 2.
TEST(Clearance, HairpinLegsTouchIffTwiceTheReachExceedsTheGap) {
  const double legs = 6, d = 1, h = 0.05;
  std::vector<Vec3> p;
  const int legSegments = static_cast<int>(std::lround(legs / h)), half = 40;
  for (int k = 0; k <= legSegments; ++k)
    p.emplace_back(legs - k * h, 0, 0);
  for (int k = 1; k < half; ++k) {
    const double phi = M_PI * k / half;
    p.emplace_back(-0.5 * d * std::sin(phi), 0.5 * d - 0.5 * d * std::cos(phi), 0);
  }
  for (int k = 0; k <= legSegments; ++k)
    p.emplace_back(k * h, d, 0);
  const double H = arcAt(p, legSegments + half) - arcAt(p, legSegments);
  const double L = arcAt(p, p.size() - 1);

  for (double r : {0.45, 0.49})
    EXPECT_TRUE(findContacts({withReach(p, r)}).empty()) << "reach " << r;
  for (double r : {0.51, 0.55, 0.8}) {
    const std::vector<Contact> c = findContacts({withReach(p, r)});
    ASSERT_FALSE(c.empty()) << "reach " << r;
    EXPECT_NEAR(smallestClearance(c), d - 2 * r, 1e-9) << "reach " << r;
  }

  const double r = 1.5, w = std::sqrt(4 * r * r - d * d), xMin = (M_PI * r - H - w) / 2;
  ASSERT_GT(xMin, 0);
  const std::vector<Contact> c = findContacts({withReach(p, r)});
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].curveA, 0);
  EXPECT_EQ(c[0].curveB, 0);
  EXPECT_NEAR(c[0].clearance, d - 2 * r, 1e-9);
  EXPECT_NEAR(c[0].a0, 0, 1e-12);                // leg 1 from its free end...
  EXPECT_NEAR(c[0].a1, legs - xMin, 2 * h);      // ...to x = xMin
  EXPECT_NEAR(c[0].b0, legs + H + xMin, 2 * h);  // leg 2 from x = xMin...
  EXPECT_NEAR(c[0].b1, L, 1e-9);                 // ...to its free end
  const double x1 = legs - c[0].atA, x2 = c[0].atB - legs - H;
  EXPECT_NEAR(x1, x2, 1e-9);  // the smallest clearance is straight across
  EXPECT_GT(x1, xMin);
}

// Perpendicular unrelated lines at distance d: one contact iff d < rA + rB, clearance
// d - (rA + rB) at the crossing.
TEST(Clearance, CrossingLinesTouchOnce) {
  const double rA = 0.2, rB = 0.3;
  for (double d : {0.1, 0.4, 0.6}) {
    ClearanceCurve a = withReach(morph::lineCurve(Vec3(-2, 0, 0), Vec3(2, 0, 0), 81), rA);
    ClearanceCurve b = withReach(morph::lineCurve(Vec3(0.3, -2, d), Vec3(0.3, 2, d), 81), rB);
    const std::vector<Contact> c = findContacts({a, b});
    if (d >= rA + rB) {
      EXPECT_TRUE(c.empty()) << "d " << d;
      continue;
    }
    ASSERT_EQ(c.size(), 1u) << "d " << d;
    EXPECT_EQ(c[0].curveA, 0);
    EXPECT_EQ(c[0].curveB, 1);
    EXPECT_NEAR(c[0].clearance, d - (rA + rB), 1e-12);
    EXPECT_NEAR(c[0].atA, 2.3, 1e-12);
    EXPECT_NEAR(c[0].atB, 2.0, 1e-12);
    EXPECT_LE(c[0].a0, 2.3);
    EXPECT_GE(c[0].a1, 2.3);
    // the lines touch where the other is within rA + rB: |x - 0.3| < sqrt((rA+rB)^2 - d^2)
    const double w = std::sqrt((rA + rB) * (rA + rB) - d * d);
    EXPECT_NEAR(c[0].a0, 2.3 - w, 0.05 + 1e-9);
    EXPECT_NEAR(c[0].a1, 2.3 + w, 0.05 + 1e-9);
  }
}

// A closed figure eight (lemniscate of Gerono) lifted to z = (g/2) sin t: its branches cross
// at the origin g apart, half a loop away along the curve. Exactly one contact, clearance
// g - 2r (up to the sagitta of the sampling), nothing across the seam (t = 0, a lobe tip).
TEST(Clearance, PinchedLoopTouchesOnceAtItsCrossing) {
  const double g = 0.2, r = 0.15;
  const int n = 600;
  std::vector<Vec3> p;
  for (int k = 0; k <= n; ++k) {
    const double t = 2 * M_PI * k / n;
    p.emplace_back(std::cos(t), std::sin(t) * std::cos(t), 0.5 * g * std::sin(t));
  }
  p.back() = p.front();
  const std::vector<Contact> c = findContacts({withReach(p, r, true)});
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(c[0].clearance, g - 2 * r, 1e-4);
  EXPECT_LE(c[0].clearance, g - 2 * r + 1e-12);
  EXPECT_NEAR(c[0].atA, arcAt(p, n / 4), 0.02);
  EXPECT_NEAR(c[0].atB, arcAt(p, 3 * n / 4), 0.02);
  EXPECT_LT(c[0].a0, c[0].a1);  // not across the seam
  EXPECT_LT(c[0].b0, c[0].b1);
  // With the gap wider than 2r, nothing.
  EXPECT_TRUE(findContacts({withReach(p, 0.09, true)}).empty());

  // The seam moved to the crossing: still one contact, one side of it across point 0.
  std::vector<Vec3> q(p.begin() + n / 4, p.end() - 1);
  q.insert(q.end(), p.begin(), p.begin() + n / 4 + 1);
  const std::vector<Contact> d = findContacts({withReach(q, r, true)});
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NEAR(d[0].clearance, c[0].clearance, 1e-12);
  EXPECT_LT(d[0].a0, d[0].a1);  // around the middle of the loop
  EXPECT_GT(d[0].b0, d[0].b1);  // from before the end, past point 0
  EXPECT_NEAR(d[0].atA, arcAt(q, n / 2), 0.02);
}

// Two long segments (length 5) at a corner, reach r. Points tA, tB from the corner are
// neighbours while tA + tB <= pi r. At a right angle the points within 2r of each other
// (tA^2 + tB^2 < 4r^2) all are: no contact. Folded to 10 degrees the legs pass within 2r
// beyond that: the smallest clearance is at tA = tB = pi r / 2, 2 tA sin(5 deg) - 2r — found
// although the segments' closest points (the corner) are neighbours.
TEST(Clearance, CornersBetweenLongSegments) {
  const double r = 0.2, len = 5;
  const auto corner = [&](double angle) {
    return withReach(
        {Vec3(len, 0, 0), Vec3(0, 0, 0), Vec3(len * std::cos(angle), len * std::sin(angle), 0)}, r);
  };
  EXPECT_TRUE(findContacts({corner(M_PI / 2)}).empty());
  const double theta = 10 * M_PI / 180, t = M_PI * r / 2;
  const double expected = 2 * t * std::sin(theta / 2) - 2 * r;
  const std::vector<Contact> c = findContacts({corner(theta)});
  ASSERT_EQ(c.size(), 1u);
  EXPECT_GE(c[0].clearance, expected - 1e-9);
  EXPECT_LE(c[0].clearance, expected + 0.02);
  EXPECT_NEAR(c[0].atA, len - t, 0.15);  // leg 1 runs towards the corner
  EXPECT_NEAR(c[0].atB, len + t, 0.15);
}

// A child starting on its parent: the joint is not a contact (separation s_child +
// |s_parent - attachArc|), but the child bending back down onto the parent far from the joint
// is. As unrelated curves, the joint touches too. Siblings joined at one point do not touch
// there (separation s_a + s_b).
TEST(Clearance, ChildTouchesItsParentOnlyAwayFromTheJoint) {
  const double r = 0.2, h = 0.05;
  ClearanceCurve parent = withReach(path({Vec3(0, 0, 0), Vec3(4, 0, 0)}, h), r);
  ClearanceCurve up = withReach(path({Vec3(2, 0, 0), Vec3(2, 1, 0), Vec3(3.5, 1, 0)}, h), r);
  up.parent = 0;
  up.attachArc = 2;
  EXPECT_TRUE(findContacts({parent, up}).empty());

  ClearanceCurve back =
      withReach(path({Vec3(2, 0, 0), Vec3(2, 1, 0), Vec3(3.5, 1, 0), Vec3(3.5, 0.3, 0)}, h), r);
  back.parent = 0;
  back.attachArc = 2;
  std::vector<Contact> c = findContacts({parent, back});
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].curveA, 0);
  EXPECT_EQ(c[0].curveB, 1);
  EXPECT_NEAR(c[0].clearance, 0.3 - 2 * r, 1e-9);
  EXPECT_NEAR(c[0].atA, 3.5, 1e-9);
  EXPECT_NEAR(c[0].atB, 1 + 1.5 + 0.7, 1e-9);

  back.parent = -1;  // unrelated: the joint touches as well (distance 0 there)
  c = findContacts({parent, back});
  ASSERT_EQ(c.size(), 2u);
  EXPECT_NEAR(c[0].clearance, -2 * r, 1e-9);
  EXPECT_NEAR(c[0].atA, 2, 1e-9);
  EXPECT_NEAR(c[0].atB, 0, 1e-9);
  EXPECT_NEAR(c[1].atA, 3.5, 1e-9);

  ClearanceCurve down = withReach(path({Vec3(2, 0, 0), Vec3(2, -1, 0)}, h), r);
  down.parent = 0;
  down.attachArc = 2;
  EXPECT_TRUE(findContacts({parent, up, down}).empty());
  // A grandchild on a stub shorter than the reach: separation from the grandparent
  // s + 0.05 + |s_parent - 1|, through the stub; the corners are right angles, no contact.
  ClearanceCurve stub = withReach({Vec3(1, 0, 0), Vec3(1, 0.05, 0)}, r);
  stub.parent = 0;
  stub.attachArc = 1;
  ClearanceCurve grandchild = withReach(path({Vec3(1, 0.05, 0), Vec3(1, 0.05, 1)}, h), r);
  grandchild.parent = 3;
  grandchild.attachArc = 0.05;
  EXPECT_TRUE(findContacts({parent, up, down, stub, grandchild}).empty());
  grandchild.parent = -1;
  c = findContacts({parent, up, down, stub, grandchild});
  ASSERT_EQ(c.size(), 2u);  // with the grandparent and the stub
  EXPECT_NEAR(c[0].clearance, 0.05 - 2 * r, 1e-9);
  down.parent = -1;
  c = findContacts({parent, up, down});
  ASSERT_EQ(c.size(), 2u);  // down with the parent and with its former sibling, at the joint
  EXPECT_EQ(std::tie(c[0].curveA, c[0].curveB), std::make_tuple(0, 2));
  EXPECT_EQ(std::tie(c[1].curveA, c[1].curveB), std::make_tuple(1, 2));
}

namespace {

// The all-pairs reference: every segment pair judged by the rule of skin/clearance.h (with
// its halving of long pieces, without the skipping that only saves time), contacting pairs
// merged by breadth-first search. Hierarchies of parents, children and siblings only.
namespace reference {

struct Seg {
  Vec3 p, q;
  double rp = 0, rq = 0, sp = 0, sq = 0;
  int curve = 0, index = 0;
  Vec3 at(double t) const { return p + t * (q - p); }
  double reach(double t) const { return rp + t * (rq - rp); }
  double arc(double t) const { return sp + t * (sq - sp); }
};

struct Pair {
  int cA, cB, i, j;
  double clearance, atA, atB;
};

struct Reference {
  const std::vector<ClearanceCurve>& curves;
  std::vector<double> length;
  std::vector<std::vector<Seg>> segs;

  explicit Reference(const std::vector<ClearanceCurve>& c) : curves(c) {
    for (std::size_t k = 0; k < c.size(); ++k) {
      segs.emplace_back();
      double s = 0;
      for (std::size_t i = 0; i + 1 < c[k].points.size(); ++i) {
        const double l = (c[k].points[i + 1] - c[k].points[i]).norm();
        segs[k].push_back({c[k].points[i], c[k].points[i + 1], c[k].reach[i], c[k].reach[i + 1], s,
                           s + l, static_cast<int>(k), static_cast<int>(i)});
        s += l;
      }
      length.push_back(s);
    }
  }

  double along(int c, double u, double v) const {
    const double d = std::abs(u - v);
    return curves[c].closed ? std::min(d, length[c] - d) : d;
  }
  double separation(int x, double sx, int y, double sy) const {
    const ClearanceCurve &X = curves[x], &Y = curves[y];
    if (x == y) return along(x, sx, sy);
    if (X.parent == y) return sx + along(y, X.attachArc, sy);
    if (Y.parent == x) return sy + along(x, Y.attachArc, sx);
    if (X.parent >= 0 && X.parent == Y.parent)
      return sx + sy + along(X.parent, X.attachArc, Y.attachArc);
    return INFINITY;
  }

  // Closest points of two segments, parameters in [0, 1]: the stationary point of the squared
  // distance if inside, else the best point-to-segment projection of the four endpoints.
  static std::tuple<double, double, double> closest(const Vec3& a0, const Vec3& a1, const Vec3& b0,
                                                    const Vec3& b1) {
    const Vec3 da = a1 - a0, db = b1 - b0, w = a0 - b0;
    const auto dist2 = [&](double t, double s) { return (w + t * da - s * db).squaredNorm(); };
    const auto project = [](const Vec3& x, const Vec3& o, const Vec3& dir) {
      const double dd = dir.squaredNorm();
      return dd > 0 ? std::clamp(dir.dot(x - o) / dd, 0.0, 1.0) : 0.0;
    };
    std::vector<std::pair<double, double>> cand;
    Eigen::Matrix2d M;
    M << da.dot(da), -da.dot(db), -da.dot(db), db.dot(db);
    const double det = M.determinant();
    if (det > 1e-12 * da.squaredNorm() * db.squaredNorm()) {
      const Eigen::Vector2d ts = M.inverse() * Eigen::Vector2d(-da.dot(w), db.dot(w));
      if (ts.x() >= 0 && ts.x() <= 1 && ts.y() >= 0 && ts.y() <= 1)
        cand.emplace_back(ts.x(), ts.y());
    }
    cand.emplace_back(0, project(a0, b0, db));
    cand.emplace_back(1, project(a1, b0, db));
    cand.emplace_back(project(b0, a0, da), 0);
    cand.emplace_back(project(b1, a0, da), 1);
    std::tuple<double, double, double> best{0, 0, INFINITY};
    for (auto [t, s] : cand)
      if (dist2(t, s) < std::get<2>(best)) best = {t, s, dist2(t, s)};
    return best;
  }

  void judge(const Seg& A, const Seg& B, double u0, double u1, double v0, double v1, double lambda,
             Pair& out) const {
    auto [t, s, d2] = closest(A.at(u0), A.at(u1), B.at(v0), B.at(v1));
    const double u = u0 + t * (u1 - u0), v = v0 + s * (v1 - v0);
    const double R = A.reach(u) + B.reach(v);
    if (separation(A.curve, A.arc(u), B.curve, B.arc(v)) > M_PI / 2 * R) {
      if (std::sqrt(d2) < R && std::sqrt(d2) - R < out.clearance)
        out.clearance = std::sqrt(d2) - R, out.atA = A.arc(u), out.atB = B.arc(v);
      return;
    }
    const double lenA = (u1 - u0) * (A.sq - A.sp), lenB = (v1 - v0) * (B.sq - B.sp);
    if (std::max(lenA, lenB) <= lambda) return;
    if (lenA >= lenB) {
      judge(A, B, u0, (u0 + u1) / 2, v0, v1, lambda, out);
      judge(A, B, (u0 + u1) / 2, u1, v0, v1, lambda, out);
    } else {
      judge(A, B, u0, u1, v0, (v0 + v1) / 2, lambda, out);
      judge(A, B, u0, u1, (v0 + v1) / 2, v1, lambda, out);
    }
  }

  // Contacting ordered pairs (both orders on one curve).
  std::vector<Pair> pairs() const {
    std::vector<Pair> out;
    for (std::size_t x = 0; x < segs.size(); ++x)
      for (std::size_t y = x; y < segs.size(); ++y)
        for (const Seg& A : segs[x])
          for (const Seg& B : segs[y]) {
            if (x == y && B.index <= A.index) continue;
            Pair p{A.curve, B.curve, A.index, B.index, INFINITY, 0, 0};
            const double lambda = 0.25 * std::min({A.rp, A.rq, B.rp, B.rq});
            judge(A, B, 0, 1, 0, 1, lambda, p);
            if (!(p.clearance < 0)) continue;
            out.push_back(p);
            if (x == y) out.push_back({p.cA, p.cB, p.j, p.i, p.clearance, p.atB, p.atA});
          }
    std::sort(out.begin(), out.end(), [](const Pair& a, const Pair& b) {
      return std::tie(a.cA, a.cB, a.i, a.j) < std::tie(b.cA, b.cB, b.i, b.j);
    });
    return out;
  }

  bool near(int c, int i, int k) const {
    const int n = static_cast<int>(segs[c].size()), d = std::abs(i - k);
    return d <= 1 || (curves[c].closed && n - d <= 1);
  }
  // First and last segment of a contiguous run of indices (circular on a closed curve).
  std::pair<int, int> run(int c, std::vector<int> idx) const {
    const int n = static_cast<int>(segs[c].size());
    std::vector<char> in(n, 0);
    for (int i : idx)
      in[i] = 1;
    if (!curves[c].closed) {
      return {*std::min_element(idx.begin(), idx.end()), *std::max_element(idx.begin(), idx.end())};
    }
    for (int i = 0; i < n; ++i)
      if (in[i] && !in[(i + n - 1) % n]) {
        int last = i;
        while (in[(last + 1) % n])
          last = (last + 1) % n;
        return {i, last};
      }
    return {0, n - 1};
  }

  std::vector<Contact> contacts() const {
    const std::vector<Pair> p = pairs();
    std::vector<int> comp(p.size(), -1);
    int C = 0;
    for (std::size_t k = 0; k < p.size(); ++k) {
      if (comp[k] >= 0) continue;
      std::vector<std::size_t> queue{k};
      comp[k] = C;
      while (!queue.empty()) {
        const Pair& a = p[queue.back()];
        queue.pop_back();
        for (std::size_t m = 0; m < p.size(); ++m)
          if (comp[m] < 0 && p[m].cA == a.cA && p[m].cB == a.cB && near(a.cA, a.i, p[m].i) &&
              near(a.cB, a.j, p[m].j)) {
            comp[m] = C;
            queue.push_back(m);
          }
      }
      ++C;
    }
    std::vector<Contact> all(C);
    std::vector<int> mirror(C, -1);
    for (int c = 0; c < C; ++c) {
      std::vector<int> is, js;
      const Pair* best = nullptr;
      for (std::size_t k = 0; k < p.size(); ++k)
        if (comp[k] == c) {
          is.push_back(p[k].i);
          js.push_back(p[k].j);
          if (!best || p[k].clearance < best->clearance) best = &p[k];
          if (p[k].cA == p[k].cB)
            for (std::size_t m = 0; m < p.size(); ++m)
              if (p[m].cA == p[k].cA && p[m].i == p[k].j && p[m].j == p[k].i) mirror[c] = comp[m];
        }
      Contact& x = all[c];
      x.curveA = best->cA, x.curveB = best->cB;
      const auto [ia, ja] = run(x.curveA, is);
      const auto [ib, jb] = run(x.curveB, js);
      x.a0 = segs[x.curveA][ia].sp, x.a1 = segs[x.curveA][ja].sq;
      x.b0 = segs[x.curveB][ib].sp, x.b1 = segs[x.curveB][jb].sq;
      x.clearance = best->clearance, x.atA = best->atA, x.atB = best->atB;
    }
    std::vector<Contact> out;
    for (int c = 0; c < C; ++c) {
      const Contact& x = all[c];
      if (mirror[c] >= 0 && mirror[c] != c &&
          std::tie(x.b0, x.b1, x.a0, x.a1) < std::tie(x.a0, x.a1, x.b0, x.b1))
        continue;
      out.push_back(x);
    }
    std::sort(out.begin(), out.end(), [](const Contact& a, const Contact& b) {
      return std::tie(a.curveA, a.curveB, a.a0, a.a1, a.b0, a.b1) <
             std::tie(b.curveA, b.curveB, b.a0, b.a1, b.b0, b.b1);
    });
    return out;
  }
};

}  // namespace reference

// A smooth random curve: Fourier modes 1..4 with amplitudes ~ 1.5 / k, t over [0, span].
std::vector<Vec3> fourierCurve(std::mt19937& rng, int n, double span, const Vec3& start) {
  std::normal_distribution<double> gauss(0, 1);
  std::vector<Vec3> a, b;
  for (int k = 1; k <= 4; ++k) {
    a.push_back(Vec3(gauss(rng), gauss(rng), gauss(rng)) * (1.5 / k));
    b.push_back(Vec3(gauss(rng), gauss(rng), gauss(rng)) * (1.5 / k));
  }
  const auto f = [&](double t) {
    Vec3 x = Vec3::Zero();
    for (int k = 1; k <= 4; ++k)
      x += a[k - 1] * std::cos(k * t) + b[k - 1] * std::sin(k * t);
    return x;
  };
  std::vector<Vec3> p;
  for (int i = 0; i < n; ++i)
    p.push_back(f(span * i / (n - 1)) - f(0) + start);
  return p;
}

ClearanceCurve randomReach(std::mt19937& rng, std::vector<Vec3> p, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  ClearanceCurve c;
  c.points = std::move(p);
  for (std::size_t i = 0; i < c.points.size(); ++i)
    c.reach.push_back(u(rng));
  return c;
}

void expectSame(const std::vector<Contact>& got, const std::vector<Contact>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t k = 0; k < got.size(); ++k) {
    SCOPED_TRACE("contact " + std::to_string(k));
    EXPECT_EQ(got[k].curveA, want[k].curveA);
    EXPECT_EQ(got[k].curveB, want[k].curveB);
    EXPECT_NEAR(got[k].a0, want[k].a0, 1e-9);
    EXPECT_NEAR(got[k].a1, want[k].a1, 1e-9);
    EXPECT_NEAR(got[k].b0, want[k].b0, 1e-9);
    EXPECT_NEAR(got[k].b1, want[k].b1, 1e-9);
    EXPECT_NEAR(got[k].clearance, want[k].clearance, 1e-9);
    EXPECT_NEAR(got[k].atA, want[k].atA, 1e-9);
    EXPECT_NEAR(got[k].atB, want[k].atB, 1e-9);
  }
}

}  // namespace

// Random hierarchies (an open curve with two sibling children, a closed loop with a child, two
// unrelated curves; about 600 points, random reach): the grid finds what all pairs find.
TEST(Clearance, AgreesWithAllPairsOnRandomCurves) {
  int total = 0;
  for (unsigned seed : {1u, 2u, 3u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    std::vector<ClearanceCurve> cs;
    cs.push_back(randomReach(rng, fourierCurve(rng, 200, 1.8 * M_PI, Vec3::Zero()), 0.05, 0.25));
    std::vector<Vec3> loop = fourierCurve(rng, 151, 2 * M_PI, Vec3(1, 0, 0));
    loop.back() = loop.front();
    cs.push_back(randomReach(rng, loop, 0.05, 0.25));
    cs[1].closed = true;
    for (auto [parent, at, n] :
         {std::tuple{0, 60, 80}, std::tuple{1, 100, 60}, std::tuple{0, 60, 50}}) {
      cs.push_back(
          randomReach(rng, fourierCurve(rng, n, 0.5 * M_PI, cs[parent].points[at]), 0.05, 0.25));
      cs.back().parent = parent;
      cs.back().attachArc = arcAt(cs[parent].points, at);
    }
    // Unrelated: one with a larger reach (coarser grid levels), one of six long segments
    // (cut into pieces in the grid).
    cs.push_back(randomReach(rng, fourierCurve(rng, 100, 1.5 * M_PI, Vec3(0, 1, 0)), 0.3, 0.8));
    std::normal_distribution<double> gauss(0, 2);
    std::vector<Vec3> coarse;
    for (int k = 0; k < 7; ++k)
      coarse.emplace_back(gauss(rng), gauss(rng), gauss(rng));
    cs.push_back(randomReach(rng, coarse, 0.05, 0.2));

    ClearanceStats stats;
    const std::vector<Contact> got = findContacts(cs, &stats);
    const std::vector<Contact> want = reference::Reference(cs).contacts();
    expectSame(got, want);
    total += static_cast<int>(got.size());
    std::size_t n = 0;
    for (const ClearanceCurve& c : cs)
      n += c.points.size() - 1;
    EXPECT_LT(stats.segmentPairsTested, n * (n - 1) / 20);
  }
  EXPECT_GE(total, 15);  // enough contacts for the comparison to mean something
}

// Near-linear cost: on a helix (no contacts) four times the points cost about four times the
// segment pairs tested, a few per segment; all pairs would be sixteen times.
TEST(Clearance, PairsTestedGrowLinearly) {
  const auto tested = [](int n) {
    ClearanceStats stats;
    const std::vector<Contact> c =
        findContacts({withReach(morph::helixCurve(1.0, 0.5, n / 50.0, n), 0.2)}, &stats);
    EXPECT_TRUE(c.empty());
    return static_cast<double>(stats.segmentPairsTested);
  };
  const double small = tested(5000), large = tested(20000);
  EXPECT_GT(small, 0);
  EXPECT_LT(large, 4.5 * small);
  EXPECT_LT(large, 5.0 * 20000);
}

TEST(Clearance, RefusesBadInputNamingCurveAndPoint) {
  const auto expectRefused = [](const std::vector<ClearanceCurve>& cs,
                                const std::vector<std::string>& words) {
    try {
      findContacts(cs);
      ADD_FAILURE() << "no exception; expected: " << words[0];
    } catch (const skin::InvalidOptions& e) {
      for (const std::string& w : words)
        EXPECT_NE(std::string(e.what()).find(w), std::string::npos) << e.what() << " / " << w;
    }
  };
  const ClearanceCurve good = withReach(morph::lineCurve(Vec3(0, 0, 0), Vec3(3, 0, 0), 4), 0.1);
  ClearanceCurve c = good;
  c.reach.pop_back();
  expectRefused({good, c}, {"clearance curve 1", "3 reach values for 4 points"});
  c = good;
  c.reach[2] = 0;
  expectRefused({c}, {"clearance curve 0, point 2", "reach 0"});
  c.reach[2] = -1;
  expectRefused({c}, {"point 2", "reach -1"});
  c.reach[2] = NAN;
  expectRefused({c}, {"point 2", "reach nan"});
  c.reach[2] = INFINITY;
  expectRefused({c}, {"point 2", "reach inf"});
  c = good;
  c.points[3].y() = NAN;
  expectRefused({good, c}, {"clearance curve 1, point 3", "NaN or infinite"});
  c = good;
  c.parent = 5;
  expectRefused({good, c}, {"clearance curve 1", "parent 5 is out of range (2 curves)"});
  c.parent = -2;
  expectRefused({good, c}, {"clearance curve 1", "parent -2"});
  c.parent = 1;
  expectRefused({good, c}, {"clearance curve 1", "the curve itself"});
  ClearanceCurve d = good;
  c.parent = 2, d.parent = 1;
  expectRefused({good, c, d}, {"clearance curve 1", "parent chain loops"});
  c = good;
  c.closed = true;
  expectRefused({c}, {"clearance curve 0", "closed", "point 0"});
  c = good;
  c.points.resize(1), c.reach.resize(1);
  expectRefused({good, c}, {"clearance curve 1", "1 point(s)"});
  c = good;
  c.parent = 0, c.attachArc = 10;
  expectRefused({good, c}, {"clearance curve 1", "attachArc 10", "parent 0"});
  c.attachArc = NAN;
  expectRefused({good, c}, {"clearance curve 1", "attachArc nan"});
  EXPECT_TRUE(findContacts({}).empty());
}

// A curve balled up within its own reach (every segment touching every other) is refused by
// name past kMaxContactPairs pairs, not gathered into n^2 memory.
TEST(Clearance, TangleIsRefusedNotGathered) {
  skin::ClearanceCurve c;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 6000; ++i)
    c.points.push_back(morph::Vec3(u(rng), u(rng), u(rng)));
  c.reach.assign(c.points.size(), 5.0);
  try {
    skin::findContacts({c});
    ADD_FAILURE();
  } catch (const skin::InvalidOptions& e) {
    EXPECT_NE(std::string(e.what()).find("the skeletons are a tangle"), std::string::npos);
  }
}

// The search polls its interrupter as it goes (every 64 segments), not only at
// the end: asked to stop at the third poll, a 20,000-point coil stops there with
// io::Interrupted carrying the signal; with no stop the same search answers (the coil touches
// itself: a contact found, so the stop did cut real work short).
TEST(Clearance, StopsWhenAskedMidSearch) {
  struct StopAt : io::Interrupter {
    explicit StopAt(int n) : n(n) {}
    int n;
    mutable int polls = 0;
    bool stopRequested() const override { return ++polls >= n; }
    int signal() const override { return 15; }
  };
  std::vector<Vec3> coil;
  for (int i = 0; i < 20000; ++i) {
    const double a = 0.01 * i;
    coil.emplace_back(std::cos(a), std::sin(a), 0.002 * a);  // turns 0.0126 apart
  }
  const std::vector<ClearanceCurve> curves{withReach(coil, 0.01)};
  StopAt never(1 << 30);
  EXPECT_FALSE(findContacts(curves, nullptr, &never).empty());
  EXPECT_GT(never.polls, 20000 / 64);
  StopAt third(3);
  try {
    findContacts(curves, nullptr, &third);
    FAIL() << "not stopped";
  } catch (const io::Interrupted& e) {
    EXPECT_EQ(e.signal(), 15);
  }
  EXPECT_EQ(third.polls, 3);
}
