#include "skelmorph/skin/clearance.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <sstream>
#include <string>
#include <tuple>

#include "skelmorph/skin/error.h"

namespace skelmorph::skin {
namespace {

using morph::Vec3;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kHalfPi = 0.5 * M_PI;
constexpr double kFoldCos = 8 / (M_PI * M_PI) - 1;  // cos alpha where cos(alpha / 2) = 2/pi
constexpr double kQuarter = 0.25;   // pieces are halved down to a quarter of the smaller reach
constexpr int kMaxHalvings = 4096;  // per segment pair
constexpr double kCellScale = 1.5;  // cell size over the typical grown box
// Items between two polls of the interrupter: each item's pairs take microseconds (at most
// 4096 halvings a pair), so a stop is seen within milliseconds.
constexpr std::size_t kPollEvery = 64;

std::string curveName(std::size_t k) {
  return "clearance curve " + std::to_string(k);
}

std::string num(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

struct CurveInfo {
  int first = 0, segments = 0;  // global index of segment 0, segment count
  int firstPoint = 0;           // global index of point 0
  double length = 0;            // world units
  bool closed = false;
  int parent = -1, root = 0, depth = 0;
  double attach = 0;
  double toRoot = 0;  // arc length from point 0 to the root's point 0 through the attachments
};

struct Segment {
  Vec3 p0, d;                 // P_i and P_{i+1} - P_i
  double r0 = 0, dr = 0;      // reach at P_i, reach(P_{i+1}) - reach(P_i)
  double s0 = 0, len = 0;     // arc length at P_i, |d|
  double grow = 0, rmin = 0;  // largest and smallest reach
  int curve = 0, index = 0;   // curve, segment index on it
  int pieces = 1;             // cut into this many pieces in the grid
};

// The segments of all curves in curve order (a global index g1 < g2 means curve(g1) <=
// curve(g2)), read from the curves on demand: only arc lengths and curve indices are stored.
class Skeleton {
 public:
  Skeleton(const std::vector<ClearanceCurve>& curves, std::vector<CurveInfo>& info)
      : curves_(curves), info_(info) {
    std::size_t points = 0;
    for (const ClearanceCurve& c : curves)
      points += c.points.size();
    arc_.reserve(points);
    curveOf_.reserve(points - curves.size());
    for (std::size_t k = 0; k < curves.size(); ++k) {
      const std::vector<Vec3>& p = curves[k].points;
      info[k].firstPoint = static_cast<int>(arc_.size());
      double s = 0;
      arc_.push_back(0);
      for (std::size_t i = 0; i + 1 < p.size(); ++i) {
        s += (p[i + 1] - p[i]).norm();
        arc_.push_back(s);
      }
      curveOf_.insert(curveOf_.end(), p.size() - 1, static_cast<int>(k));
    }
  }
  std::size_t size() const { return curveOf_.size(); }
  /// Segments longer than this are cut into ceil(length / pieceLength) pieces in the grid.
  void setPieceLength(double l) { pieceLength_ = l; }
  int pieces(std::size_t g) const {
    const CurveInfo& c = info_[curveOf_[g]];
    const std::size_t p = c.firstPoint + (g - c.first);
    const double length = arc_[p + 1] - arc_[p];
    return pieceLength_ > 0 && length > pieceLength_
               ? static_cast<int>(std::min(std::ceil(length / pieceLength_), 1e9))
               : 1;
  }
  Segment operator[](std::size_t g) const {
    Segment s;
    s.curve = curveOf_[g];
    const CurveInfo& c = info_[s.curve];
    s.index = static_cast<int>(g) - c.first;
    const ClearanceCurve& curve = curves_[s.curve];
    const double r1 = curve.reach[s.index + 1];
    s.p0 = curve.points[s.index];
    s.d = curve.points[s.index + 1] - s.p0;
    s.r0 = curve.reach[s.index];
    s.dr = r1 - s.r0;
    s.s0 = arc_[c.firstPoint + s.index];
    s.len = arc_[c.firstPoint + s.index + 1] - s.s0;
    s.grow = std::max(s.r0, r1);
    s.rmin = std::min(s.r0, r1);
    s.pieces = pieces(g);
    return s;
  }

 private:
  const std::vector<ClearanceCurve>& curves_;
  const std::vector<CurveInfo>& info_;
  std::vector<double> arc_;   // per global point
  std::vector<int> curveOf_;  // per segment
  double pieceLength_ = 0;
};

// The separation of the header between a point of curve x (arc sx) and one of curve y (sy):
// the path climbs from x and y to their lowest common curve z and runs along z.
struct Link {
  bool related = false;
  bool xOnZ = true, yOnZ = true;          // x (y) is z itself
  double cx = 0, cy = 0, ux = 0, uy = 0;  // climbing cost past sx, arrival arc on z
  double length = 0;                      // of z
  bool closed = false;
  double operator()(double sx, double sy) const {
    if (!related) return kInf;
    const double u = xOnZ ? sx : ux, v = yOnZ ? sy : uy;
    double d = std::abs(u - v);
    if (closed) d = std::min(d, length - d);
    return d + (xOnZ ? 0 : sx + cx) + (yOnZ ? 0 : sy + cy);
  }
  /// At least operator(), and convex: its largest value over a box of (sx, sy) is at a corner.
  double upper(double sx, double sy) const {
    if (!related) return kInf;
    const double u = xOnZ ? sx : ux, v = yOnZ ? sy : uy;
    return std::abs(u - v) + (xOnZ ? 0 : sx + cx) + (yOnZ ? 0 : sy + cy);
  }
};

// Roots, depths and ancestors (binary lifting) of the parent forest.
class Hierarchy {
 public:
  explicit Hierarchy(std::vector<CurveInfo>& info) : info_(info) {
    const int M = static_cast<int>(info.size());
    std::vector<char> state(M, 0);  // 0 new, 1 on the current chain, 2 done
    std::vector<int> chain;
    int maxDepth = 0;
    for (int k = 0; k < M; ++k) {
      int x = k;
      chain.clear();
      while (x != -1 && state[x] == 0) {
        state[x] = 1;
        chain.push_back(x);
        x = info[x].parent;
      }
      if (x != -1 && state[x] == 1)
        throw InvalidOptions(curveName(k) + ": its parent chain loops (curve " + std::to_string(x) +
                             " is its own ancestor)");
      for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
        CurveInfo& c = info[*it];
        if (c.parent >= 0) {
          const CurveInfo& p = info[c.parent];
          c.root = p.root;
          c.depth = p.depth + 1;
          c.toRoot = c.attach + p.toRoot;
        } else {
          c.root = *it;
        }
        maxDepth = std::max(maxDepth, c.depth);
        state[*it] = 2;
      }
    }
    while ((1 << levels_) <= maxDepth)
      ++levels_;
    up_.resize(static_cast<std::size_t>(levels_) * M);
    for (int x = 0; x < M; ++x)
      up_[x] = info[x].parent >= 0 ? info[x].parent : x;
    for (int j = 1; j < levels_; ++j)
      for (int x = 0; x < M; ++x)
        up(j, x) = up(j - 1, up(j - 1, x));
  }

  Link link(int x, int y) const {
    Link l;
    if (info_[x].root != info_[y].root) return l;
    l.related = true;
    const int z = lca(x, y);
    l.length = info_[z].length;
    l.closed = info_[z].closed;
    if (x != z) climb(x, z, l.xOnZ, l.cx, l.ux);
    if (y != z) climb(y, z, l.yOnZ, l.cy, l.uy);
    return l;
  }

 private:
  int& up(int j, int x) { return up_[static_cast<std::size_t>(j) * info_.size() + x]; }
  int up(int j, int x) const { return up_[static_cast<std::size_t>(j) * info_.size() + x]; }
  int ancestor(int x, int depth) const {
    for (int j = 0, k = info_[x].depth - depth; k > 0; ++j, k >>= 1)
      if (k & 1) x = up(j, x);
    return x;
  }
  int lca(int x, int y) const {
    if (info_[x].depth > info_[y].depth) std::swap(x, y);
    y = ancestor(y, info_[x].depth);
    if (x == y) return x;
    for (int j = levels_ - 1; j >= 0; --j)
      if (up(j, x) != up(j, y)) x = up(j, x), y = up(j, y);
    return info_[x].parent;
  }
  // From curve x up to its ancestor z: cost past the arc on x, and the arc where it arrives.
  void climb(int x, int z, bool& onZ, double& cost, double& arrive) const {
    const int a = ancestor(x, info_[z].depth + 1);  // the child of z on the way
    onZ = false;
    cost = info_[x].toRoot - info_[a].toRoot;
    arrive = info_[a].attach;
  }

  const std::vector<CurveInfo>& info_;
  int levels_ = 1;
  std::vector<int> up_;  // up(j, x): the 2^j-th ancestor of x (a root is its own)
};

// Throws InvalidOptions for anything the header refuses; fills the per-curve facts.
std::vector<CurveInfo> validate(const std::vector<ClearanceCurve>& curves) {
  std::vector<CurveInfo> info(curves.size());
  std::size_t total = 0;
  for (std::size_t k = 0; k < curves.size(); ++k) {
    const ClearanceCurve& c = curves[k];
    const std::size_t n = c.points.size();
    if (n < 2)
      throw InvalidOptions(curveName(k) + " has " + std::to_string(n) +
                           " point(s); at least 2 are needed");
    if (n > static_cast<std::size_t>(morph::kMaxCurvePoints))
      throw InvalidOptions(curveName(k) + " has " + std::to_string(n) +
                           " points; the largest curve accepted has " +
                           std::to_string(morph::kMaxCurvePoints));
    if (c.reach.size() != n)
      throw InvalidOptions(curveName(k) + " has " + std::to_string(c.reach.size()) +
                           " reach values for " + std::to_string(n) + " points");
    for (std::size_t i = 0; i < n; ++i) {
      if (!c.points[i].allFinite())
        throw InvalidOptions(curveName(k) + ", point " + std::to_string(i) +
                             ": a coordinate is NaN or infinite");
      if (!(std::isfinite(c.reach[i]) && c.reach[i] > 0))
        throw InvalidOptions(curveName(k) + ", point " + std::to_string(i) + ": reach " +
                             num(c.reach[i]) + " is not a finite value > 0");
    }
    if (c.closed && c.points.back() != c.points.front())
      throw InvalidOptions(curveName(k) + " is closed but its last point (" +
                           std::to_string(n - 1) + ") differs from point 0");
    if (c.parent < -1 || c.parent >= static_cast<int>(curves.size()))
      throw InvalidOptions(curveName(k) + ": parent " + std::to_string(c.parent) +
                           " is out of range (" + std::to_string(curves.size()) + " curves)");
    if (c.parent == static_cast<int>(k))
      throw InvalidOptions(curveName(k) + ": parent " + std::to_string(c.parent) +
                           " is the curve itself");
    double length = 0;
    for (std::size_t i = 0; i + 1 < n; ++i)
      length += (c.points[i + 1] - c.points[i]).norm();
    if (!std::isfinite(length))
      throw InvalidOptions(curveName(k) + ": coordinates are too large (its length overflows)");
    info[k].first = static_cast<int>(total);
    info[k].segments = static_cast<int>(n - 1);
    info[k].length = length;
    info[k].closed = c.closed;
    info[k].parent = c.parent;
    info[k].attach = c.attachArc;
    total += n - 1;
    if (total > (std::size_t(1) << 30))
      throw InvalidOptions("clearance curves: more than 2^30 segments in all");
  }
  for (std::size_t k = 0; k < curves.size(); ++k) {
    const double a = curves[k].attachArc;
    if (curves[k].parent < 0) continue;
    const double L = info[curves[k].parent].length;
    if (!(std::isfinite(a) && a >= 0 && a <= L * (1 + 1e-12)))
      throw InvalidOptions(curveName(k) + ": attachArc " + num(a) + " is outside its parent " +
                           std::to_string(curves[k].parent) + " (arc length 0 to " + num(L) + ")");
  }
  return info;
}

// A contacting segment pair (i on curve cA, j on cB) and its smallest clearance.
struct Hit {
  int cA = 0, cB = 0, i = 0, j = 0;
  double clearance = 0, atA = 0, atB = 0;
};
bool operator<(const Hit& x, const Hit& y) {
  return std::tie(x.cA, x.cB, x.i, x.j) < std::tie(y.cA, y.cB, y.i, y.j);
}

// Closest points p + t dp, q + s dq (t, s in [0, 1]) of two segments: the interior solution
// when the segments are not parallel and it lies inside both, else the best of each endpoint
// with its closest point on the other segment (parallel and zero-length segments included).
struct Closest {
  double t = 0, s = 0, dist2 = kInf;
};
Closest closest(const Vec3& p, const Vec3& dp, const Vec3& q, const Vec3& dq) {
  const Vec3 w0 = p - q;
  const double aa = dp.squaredNorm(), bb = dq.squaredNorm(), ab = dp.dot(dq);
  const double da = dp.dot(w0), db = dq.dot(w0);
  const auto clamp01 = [](double x) { return std::min(1.0, std::max(0.0, x)); };
  Closest best;
  const auto consider = [&](double t, double s) {
    const double d2 = (w0 + t * dp - s * dq).squaredNorm();
    if (d2 < best.dist2) best = {t, s, d2};
  };
  const double denom = aa * bb - ab * ab;
  if (denom > 1e-12 * aa * bb) {
    const double t = (ab * db - bb * da) / denom, s = (aa * db - ab * da) / denom;
    if (t >= 0 && t <= 1 && s >= 0 && s <= 1) consider(t, s);
  }
  consider(0, bb > 0 ? clamp01(db / bb) : 0);
  consider(1, bb > 0 ? clamp01((db + ab) / bb) : 0);
  consider(aa > 0 ? clamp01(-da / aa) : 0, 0);
  consider(aa > 0 ? clamp01((ab - da) / aa) : 0, 1);
  return best;
}

// The pair test of the header on the pieces u in [u0, u1] of A and v in [v0, v1] of B, whose
// closest points `c` are given (parameters of the pieces). The closest points decide; when
// they are neighbours while the pieces are longer than `lambda`, the longer piece is halved
// and both halves are judged, so that a sharp fold between long segments is not missed.
// Pieces with no point pair closer than the largest reach sum, or only neighbours, are
// skipped: that changes no result, only the cost. `budget` bounds the halvings.
void judge(const Segment& A, const Segment& B, const Link& link, double u0, double u1, double v0,
           double v1, const Closest& c, double lambda, int& budget, Hit& hit) {
  const double rA0 = A.r0 + u0 * A.dr, rA1 = A.r0 + u1 * A.dr;
  const double rB0 = B.r0 + v0 * B.dr, rB1 = B.r0 + v1 * B.dr;
  const double Rmax = std::max(rA0, rA1) + std::max(rB0, rB1);
  if (c.dist2 >= Rmax * Rmax) return;
  const double u = u0 + c.t * (u1 - u0), v = v0 + c.s * (v1 - v0);
  const double R = A.r0 + u * A.dr + B.r0 + v * B.dr;
  const double sA = A.s0 + u * A.len, sB = B.s0 + v * B.len;
  if (link(sA, sB) > kHalfPi * R) {
    if (c.dist2 < R * R && std::sqrt(c.dist2) - R < hit.clearance)
      hit.clearance = std::sqrt(c.dist2) - R, hit.atA = sA, hit.atB = sB;
    return;
  }
  // Every point pair of the pieces a neighbour: upper - (pi/2) R is convex, so at most 0
  // everywhere when it is at the corners.
  const double a0 = A.s0 + u0 * A.len, a1 = A.s0 + u1 * A.len;
  const double b0 = B.s0 + v0 * B.len, b1 = B.s0 + v1 * B.len;
  if (std::max({link.upper(a0, b0) - kHalfPi * (rA0 + rB0),
                link.upper(a0, b1) - kHalfPi * (rA0 + rB1),
                link.upper(a1, b0) - kHalfPi * (rA1 + rB0),
                link.upper(a1, b1) - kHalfPi * (rA1 + rB1)}) <= 0)
    return;
  const double lenA = (u1 - u0) * A.len, lenB = (v1 - v0) * B.len;
  if (std::max(lenA, lenB) <= lambda || --budget < 0) return;
  const auto halves = [&](double p0, double p1, double q0, double q1) {
    const Closest h = closest(A.p0 + p0 * A.d, (p1 - p0) * A.d, B.p0 + q0 * B.d, (q1 - q0) * B.d);
    judge(A, B, link, p0, p1, q0, q1, h, lambda, budget, hit);
  };
  if (lenA >= lenB) {
    const double um = 0.5 * (u0 + u1);
    halves(u0, um, v0, v1);
    halves(um, u1, v0, v1);
  } else {
    const double vm = 0.5 * (v0 + v1);
    halves(u0, u1, v0, vm);
    halves(u0, u1, vm, v1);
  }
}

struct Box {
  Vec3 lo, hi;
};

// The uniform hash grid in levels: level l has cells of size c0 2^l; an item (a piece of a
// segment, its box grown by the segment's reach) sits at the lowest level whose cell is at
// least its extent, in at most 2 x 2 x 2 cells. Buckets of a hash of (cell, level), filled by
// a counting sort (items ascending in each bucket); cells sharing a bucket only cost time. The
// hash keeps each 4 x 4 x 4 block of cells in 64 consecutive buckets, so that neighbouring
// cells of a curve share cache lines.
class Grid {
 public:
  Grid(const std::vector<Box>& boxes, double c0) : boxes_(boxes) {
    const std::size_t n = boxes.size();
    level_.resize(n);
    std::vector<char> used;
    for (std::size_t a = 0; a < n; ++a) {
      const double extent = (boxes[a].hi - boxes[a].lo).maxCoeff();
      int l = 0;
      for (double side = c0; extent > side; side *= 2)
        ++l;
      if (l > std::numeric_limits<std::uint16_t>::max())
        throw InvalidOptions("clearance curves: reach and segment lengths too far apart in scale");
      level_[a] = static_cast<std::uint16_t>(l);
      if (l >= static_cast<int>(used.size())) used.resize(l + 1, 0);
      used[l] = 1;
    }
    for (std::size_t l = 0; l < used.size(); ++l) {
      if (used[l]) used_.push_back(static_cast<int>(l));
      inv_.push_back(1 / std::ldexp(c0, static_cast<int>(l)));
    }
    // Count the items' distinct buckets, then place the items (a counting sort by bucket).
    std::size_t cells = 0;
    for (std::size_t a = 0; a < n; ++a) {
      const double inv = inv_[level_[a]];
      const Vec3 &lo = boxes[a].lo, &hi = boxes[a].hi;
      cells += (cell(hi.x(), inv) - cell(lo.x(), inv) + 1) *
               (cell(hi.y(), inv) - cell(lo.y(), inv) + 1) *
               (cell(hi.z(), inv) - cell(lo.z(), inv) + 1);
    }
    std::size_t size = 1024;
    while (size < cells)
      size *= 2;
    mask_ = size - 1;
    start_.assign(size + 1, 0);
    std::uint32_t b[27];
    for (std::size_t a = 0; a < n; ++a)
      for (int k = 0, m = buckets(boxes[a], level_[a], b); k < m; ++k)
        ++start_[b[k] + 1];
    std::partial_sum(start_.begin(), start_.end(), start_.begin());
    entries_.resize(start_.back());
    for (std::size_t a = 0; a < n; ++a)
      for (int k = 0, m = buckets(boxes[a], level_[a], b); k < m; ++k)
        entries_[start_[b[k]]++] = static_cast<std::uint32_t>(a);
    // start_[h] is now where bucket h + 1 begins.
  }

  /// Calls f(q) once for every item q whose box overlaps item a's, each unordered pair once
  /// over all a: at the coarser item's level, in the cell holding max(lo_a, lo_q).
  template <class F>
  void forOverlaps(std::size_t a, F&& f) const {
    const Box& A = boxes_[a];
    const int la = level_[a];
    for (int l : used_) {
      if (l < la) continue;
      const double inv = inv_[l];
      forCells(A, l, [&](std::int64_t x, std::int64_t y, std::int64_t z) {
        const auto consider = [&](std::uint32_t q) {
          const Box& Q = boxes_[q];
          if ((A.lo.array() > Q.hi.array()).any() || (Q.lo.array() > A.hi.array()).any()) return;
          const Vec3 ref = A.lo.cwiseMax(Q.lo);
          if (cell(ref.x(), inv) != x || cell(ref.y(), inv) != y || cell(ref.z(), inv) != z) return;
          f(q);
        };
        const std::uint64_t h = bucket(x, y, z, l);
        const std::uint32_t begin = h ? start_[h - 1] : 0, end = start_[h];
        if (l == la) {  // the items after a, from the end of the ascending bucket
          for (std::uint32_t e = end; e > begin;) {
            const std::uint32_t q = entries_[--e];
            if (q <= a) break;
            if (level_[q] == l) consider(q);
          }
        } else {
          for (std::uint32_t e = begin; e < end; ++e)
            if (level_[entries_[e]] == l) consider(entries_[e]);
        }
      });
    }
  }

 private:
  static std::int64_t cell(double c, double inv) {  // floor; |c inv| < 2^52 here
    const double x = c * inv;
    const auto i = static_cast<std::int64_t>(x);
    return i - (x < static_cast<double>(i));
  }
  std::uint64_t bucket(std::int64_t x, std::int64_t y, std::int64_t z, int l) const {
    std::uint64_t h = static_cast<std::uint64_t>(x >> 2) * 0x9E3779B97F4A7C15ull ^
                      static_cast<std::uint64_t>(y >> 2) * 0xC2B2AE3D27D4EB4Full ^
                      static_cast<std::uint64_t>(z >> 2) * 0x165667B19E3779F9ull ^
                      static_cast<std::uint64_t>(l) * 0x27D4EB2F165667C5ull;
    h ^= h >> 31;
    h *= 0xBF58476D1CE4E5B9ull;
    h ^= h >> 29;
    const std::uint64_t local = (x & 1) | (y & 1) << 1 | (z & 1) << 2 | (x & 2) << 2 |
                                (y & 2) << 3 | (z & 2) << 4;  // Morton order in the block
    return (h << 6 | local) & mask_;
  }
  template <class F>
  void forCells(const Box& b, int l, F&& f) const {
    const double inv = inv_[l];
    const std::int64_t x0 = cell(b.lo.x(), inv), x1 = cell(b.hi.x(), inv);
    const std::int64_t y0 = cell(b.lo.y(), inv), y1 = cell(b.hi.y(), inv);
    const std::int64_t z0 = cell(b.lo.z(), inv), z1 = cell(b.hi.z(), inv);
    for (std::int64_t x = x0; x <= x1; ++x)
      for (std::int64_t y = y0; y <= y1; ++y)
        for (std::int64_t z = z0; z <= z1; ++z)
          f(x, y, z);
  }
  // The distinct buckets of a box at level l (at most 2 cells a side, 3 with rounding) into
  // out; returns their count.
  int buckets(const Box& box, int l, std::uint32_t* out) const {
    int m = 0;
    forCells(box, l, [&](std::int64_t x, std::int64_t y, std::int64_t z) {
      if (m < 27) out[m++] = static_cast<std::uint32_t>(bucket(x, y, z, l));
    });
    std::sort(out, out + m);
    return static_cast<int>(std::unique(out, out + m) - out);
  }

  const std::vector<Box>& boxes_;
  std::vector<std::uint16_t> level_;  // per item
  std::vector<int> used_;             // levels in use, ascending
  std::vector<double> inv_;           // 1 / cell size, per level
  std::uint64_t mask_ = 0;
  std::vector<std::uint32_t> start_, entries_;
};

double median(std::vector<double> v) {
  auto mid = v.begin() + v.size() / 2;
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// Union-find with path halving.
struct Components {
  explicit Components(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::size_t find(std::size_t x) {
    while (parent[x] != x)
      x = parent[x] = parent[parent[x]];
    return x;
  }
  void join(std::size_t x, std::size_t y) {
    x = find(x), y = find(y);
    if (x != y) parent[std::max(x, y)] = std::min(x, y);
  }
  std::vector<std::size_t> parent;
};

// First and last segment of a contiguous (on a closed curve: circular) set of segment indices.
std::pair<int, int> indexRange(std::vector<int>& idx, int n, bool closed) {
  std::sort(idx.begin(), idx.end());
  idx.erase(std::unique(idx.begin(), idx.end()), idx.end());
  if (!closed || static_cast<int>(idx.size()) == n) return {idx.front(), idx.back()};
  int gap = idx.front() + n - idx.back(), first = idx.front(), last = idx.back();
  for (std::size_t k = 0; k + 1 < idx.size(); ++k)
    if (idx[k + 1] - idx[k] > gap) gap = idx[k + 1] - idx[k], first = idx[k + 1], last = idx[k];
  return {first, last};
}

// The grid's items: the pieces of the segments (item = segment when none is cut) and their
// boxes, relative to the curves' lower corner.
struct Items {
  std::vector<std::uint32_t> seg, piece;  // empty: item = segment
  std::vector<Box> boxes;
  double cell = 0;  // the grid's cell size (world units)
  std::size_t segOf(std::size_t a) const { return seg.empty() ? a : std::size_t(seg[a]); }
  int pieceOf(std::size_t a) const { return seg.empty() ? 0 : int(piece[a]); }
  std::size_t size() const { return boxes.size(); }
};

// Cell size: 1.5 typical grown boxes (median segment length + 2 median reach, over a sample
// of at most 4096 segments), so that a typical box is in 3 or 4 cells. Segments longer than
// 4 median lengths (or than the mean) are cut into pieces, at most 2 N of them; reach that
// varies sends boxes to coarser levels.
Items gridItems(const std::vector<ClearanceCurve>& curves, const std::vector<CurveInfo>& info,
                Skeleton& segs) {
  const std::size_t N = segs.size();
  Vec3 lo = curves[0].points[0], hi = lo;
  for (const ClearanceCurve& c : curves)
    for (const Vec3& p : c.points)
      lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  std::vector<double> lens, grows;
  const std::size_t stride = (N + 4095) / 4096;
  for (std::size_t g = 0; g < N; g += stride) {
    const Segment sg = segs[g];
    lens.push_back(sg.len);
    grows.push_back(sg.grow);
  }
  double total = 0;
  for (const CurveInfo& c : info)
    total += c.length;
  const double medianLen = median(lens), diagonal = (hi - lo).norm();
  segs.setPieceLength(std::max(4 * medianLen, total / static_cast<double>(N)));
  Items items;
  items.cell = std::max({kCellScale * (medianLen + 2 * median(grows)), std::ldexp(diagonal, -50),
                         std::numeric_limits<double>::min()});
  const double eps = 1e-9 * (diagonal + items.cell);

  for (std::size_t g = 0; g < N; ++g) {
    const int K = segs.pieces(g);
    if (K > 1 && items.seg.empty())
      for (std::size_t h = 0; h < g; ++h)
        items.seg.push_back(static_cast<std::uint32_t>(h)), items.piece.push_back(0);
    if (!items.seg.empty())
      for (int k = 0; k < K; ++k)
        items.seg.push_back(static_cast<std::uint32_t>(g)), items.piece.push_back(k);
  }
  items.boxes.resize(items.seg.empty() ? N : items.seg.size());
  for (std::size_t a = 0; a < items.size(); ++a) {
    const Segment sg = segs[items.segOf(a)];
    const int k = items.pieceOf(a);
    const double t0 = double(k) / sg.pieces, t1 = double(k + 1) / sg.pieces;
    const Vec3 p = sg.p0 + t0 * sg.d - lo,
               q = (t1 == 1 ? Vec3(sg.p0 + sg.d) : Vec3(sg.p0 + t1 * sg.d)) - lo;
    const Vec3 grow = Vec3::Constant(sg.grow + eps);
    items.boxes[a] = {p.cwiseMin(q) - grow, p.cwiseMax(q) + grow};
    if (!(items.boxes[a].hi - items.boxes[a].lo).allFinite())
      throw InvalidOptions(curveName(sg.curve) + ", point " + std::to_string(sg.index) +
                           ": coordinates or reach are too large");
  }
  return items;
}

// The pair test of the header for segments g1 < g2 (items a, q their pieces in the grid).
class PairTest {
 public:
  PairTest(const Skeleton& segs, const Items& items, const std::vector<CurveInfo>& info,
           const Hierarchy& hierarchy)
      : segs_(segs), items_(items), info_(info), hierarchy_(hierarchy) {}

  void operator()(std::size_t a, std::size_t q, std::vector<Hit>& hits,
                  std::uint64_t& tested) const {
    std::size_t g1 = items_.segOf(a), g2 = items_.segOf(q);
    if (g1 == g2) return;
    if (g1 > g2) std::swap(g1, g2), std::swap(a, q);
    const Segment A = segs_[g1], B = segs_[g2];
    if (A.curve == B.curve && neighbours(A, B)) return;
    const Closest c = closest(A.p0, A.d, B.p0, B.d);
    if (A.pieces > 1 || B.pieces > 1) {  // tested once: at the grid pieces of the closest points
      const auto piece = [](double t, int K) { return std::min(K - 1, static_cast<int>(t * K)); };
      if (piece(c.t, A.pieces) != items_.pieceOf(a) || piece(c.s, B.pieces) != items_.pieceOf(q))
        return;
    }
    ++tested;
    const double reachMax = A.grow + B.grow;
    if (c.dist2 >= reachMax * reachMax) return;
    Hit h;
    h.clearance = kInf;
    int budget = kMaxHalvings;
    judge(A, B, hierarchy_.link(A.curve, B.curve), 0, 1, 0, 1, c,
          kQuarter * std::min(A.rmin, B.rmin), budget, h);
    if (!(h.clearance < 0)) return;
    h.cA = A.curve, h.cB = B.curve, h.i = A.index, h.j = B.index;
    if (hits.size() >= kMaxContactPairs)
      throw InvalidOptions("the skeletons are a tangle: more than " +
                           std::to_string(kMaxContactPairs) +
                           " segment pairs pass within the skin's reach of each other");
    hits.push_back(h);
  }

 private:
  // Two segments of one curve that cannot touch: every point pair a neighbour (as in judge,
  // at the corners), or consecutive segments that do not fold.
  bool neighbours(const Segment& A, const Segment& B) const {
    const double rA1 = A.r0 + A.dr, rB1 = B.r0 + B.dr, a1 = A.s0 + A.len, b1 = B.s0 + B.len;
    if (std::max({B.s0 - A.s0 - kHalfPi * (A.r0 + B.r0), b1 - A.s0 - kHalfPi * (A.r0 + rB1),
                  B.s0 - a1 - kHalfPi * (rA1 + B.r0), b1 - a1 - kHalfPi * (rA1 + rB1)}) <= 0)
      return true;
    // Consecutive segments turning by alpha: points tA, tB from the joint are
    // |P(a) - P(b)| >= (tA + tB) cos(alpha / 2) >= s cos(alpha / 2) apart; a contact needs
    // s > (pi/2) |P(a) - P(b)|, so cos(alpha / 2) < 2/pi (alpha > 101 degrees).
    const int n = info_[A.curve].segments;
    return (B.index == A.index + 1 ||
            (info_[A.curve].closed && A.index == 0 && B.index == n - 1)) &&
           A.d.dot(B.d) >= kFoldCos * A.len * B.len;
  }

  const Skeleton& segs_;
  const Items& items_;
  const std::vector<CurveInfo>& info_;
  const Hierarchy& hierarchy_;
};

// Hits grouped into contacts: hits of neighbouring segment pairs join one component.
struct HitGroups {
  std::vector<Hit> hits;  // sorted, with the mirror image (j, i) of each hit on one curve
  std::vector<std::size_t> compOf, firstHit, bestHit;  // per hit; per component (twice)

  HitGroups(std::vector<Hit> found, const std::vector<CurveInfo>& info) : hits(std::move(found)) {
    // On one curve each pair also stands mirrored (j, i), so that a contact and its mirror
    // image are both components; the one whose A side comes first is reported.
    const std::size_t unmirrored = hits.size();
    for (std::size_t k = 0; k < unmirrored; ++k)
      if (hits[k].cA == hits[k].cB) {
        const Hit h = hits[k];
        hits.push_back({h.cA, h.cB, h.j, h.i, h.clearance, h.atB, h.atA});
      }
    std::sort(hits.begin(), hits.end());
    Components uf(hits.size());
    const auto wrap = [&](int i, int curve) {
      const int n = info[curve].segments;
      if (info[curve].closed) return (i + n) % n;
      return i >= 0 && i < n ? i : -1;
    };
    const int steps[4][2] = {{0, 1}, {1, -1}, {1, 0}, {1, 1}};
    for (std::size_t k = 0; k < hits.size(); ++k)
      for (const auto& st : steps) {
        Hit key = hits[k];
        key.i = wrap(key.i + st[0], key.cA);
        key.j = wrap(key.j + st[1], key.cB);
        if (key.i < 0 || key.j < 0) continue;
        const std::ptrdiff_t other = find(key);
        if (other >= 0) uf.join(k, static_cast<std::size_t>(other));
      }
    // Components in order of their first hit; each one's smallest clearance.
    compOf.resize(hits.size());
    for (std::size_t k = 0; k < hits.size(); ++k) {
      const std::size_t root = uf.find(k);
      if (root == k) {
        compOf[k] = firstHit.size();
        firstHit.push_back(k);
      } else {
        compOf[k] = compOf[root];  // the root is the component's smallest index
      }
    }
    bestHit.resize(firstHit.size());
    for (std::size_t k = 0; k < hits.size(); ++k) {
      const std::size_t c = compOf[k];
      if (k == firstHit[c] || hits[k].clearance < hits[bestHit[c]].clearance) bestHit[c] = k;
    }
  }

  std::ptrdiff_t find(const Hit& key) const {
    const auto it = std::lower_bound(hits.begin(), hits.end(), key);
    return it != hits.end() && !(key < *it) ? static_cast<std::ptrdiff_t>(it - hits.begin())
                                            : std::ptrdiff_t(-1);
  }
};

// The contacts of the components: arc-length ranges on both sides and the smallest
// clearance; of a contact and its mirror image on one curve, the one whose A side comes first.
std::vector<Contact> contactsOf(const HitGroups& groups, const std::vector<CurveInfo>& info,
                                const Skeleton& segs) {
  const std::vector<Hit>& hits = groups.hits;
  const std::size_t C = groups.firstHit.size();
  std::vector<std::vector<int>> sideA(C), sideB(C);
  for (std::size_t k = 0; k < hits.size(); ++k) {
    sideA[groups.compOf[k]].push_back(hits[k].i);
    sideB[groups.compOf[k]].push_back(hits[k].j);
  }
  std::vector<Contact> out(C);
  for (std::size_t c = 0; c < C; ++c) {
    const Hit& h = hits[groups.firstHit[c]];
    const auto arcs = [&](std::vector<int>& side, int curve, double& s0, double& s1) {
      const auto [first, last] = indexRange(side, info[curve].segments, info[curve].closed);
      s0 = segs[info[curve].first + first].s0;
      const Segment end = segs[info[curve].first + last];
      s1 = end.s0 + end.len;
    };
    Contact& x = out[c];
    x.curveA = h.cA, x.curveB = h.cB;
    arcs(sideA[c], h.cA, x.a0, x.a1);
    arcs(sideB[c], h.cB, x.b0, x.b1);
    const Hit& b = hits[groups.bestHit[c]];
    x.clearance = b.clearance, x.atA = b.atA, x.atB = b.atB;
  }
  std::vector<Contact> contacts;
  for (std::size_t c = 0; c < C; ++c) {
    const Contact& x = out[c];
    if (x.curveA == x.curveB) {
      const Hit& h = hits[groups.firstHit[c]];
      const std::size_t mirror = groups.compOf[groups.find({h.cA, h.cB, h.j, h.i, 0, 0, 0})];
      if (mirror != c &&
          std::tie(x.b0, x.b1, x.a0, x.a1, mirror) < std::tie(x.a0, x.a1, x.b0, x.b1, c))
        continue;
    }
    contacts.push_back(x);
  }
  std::sort(contacts.begin(), contacts.end(), [](const Contact& x, const Contact& y) {
    return std::tie(x.curveA, x.curveB, x.a0, x.a1, x.b0, x.b1) <
           std::tie(y.curveA, y.curveB, y.a0, y.a1, y.b0, y.b1);
  });
  return contacts;
}

}  // namespace

std::vector<Contact> findContacts(const std::vector<ClearanceCurve>& curves, ClearanceStats* stats,
                                  const io::Interrupter* interrupter) {
  std::vector<CurveInfo> info = validate(curves);
  if (stats) *stats = {};
  if (curves.empty()) return {};
  const Hierarchy hierarchy(info);
  Skeleton segs(curves, info);
  const Items items = gridItems(curves, info, segs);
  const Grid grid(items.boxes, items.cell);
  const PairTest test(segs, items, info, hierarchy);
  std::vector<Hit> hits;
  std::uint64_t tested = 0;
  for (std::size_t a = 0; a < items.size(); ++a) {
    if (a % kPollEvery == 0) io::checkInterrupt(interrupter);
    grid.forOverlaps(a, [&](std::size_t q) { test(a, q, hits, tested); });
  }
  io::checkInterrupt(interrupter);
  if (stats) stats->segmentPairsTested = tested;
  return contactsOf(HitGroups(std::move(hits), info), info, segs);
}

}  // namespace skelmorph::skin