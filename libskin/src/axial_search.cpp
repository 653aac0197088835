#include "axial_search.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace skelmorph::skin::axial {

namespace {

constexpr int kLeaf = 4;         // edges a leaf, at most
constexpr int kCandidates = 32;  // places kept a vertex while searching
constexpr double kRootSlack = 1e-9;

double boxDistance2(const Vec3& lo, const Vec3& hi, const Vec3& x) {
  const Vec3 d = (lo - x).cwiseMax(x - hi).cwiseMax(0.0);
  return d.squaredNorm();
}

struct Candidate {
  int edge;
  double u, distance, arc;
  Kind kind;
};

// The places found so far for one vertex, those within the tolerance of the nearest kept.
class Candidates {
 public:
  explicit Candidates(double ambiguity) : grow_(1 + ambiguity) {}
  double bound2() const { return bound2_; }
  double best() const { return best_; }
  int size() const { return count_; }
  const Candidate& operator[](int k) const { return c_[k]; }

  void add(const Candidate& c) {
    if (c.distance > best_ * grow_) return;
    if (c.distance < best_) {
      best_ = c.distance;
      bound2_ = best_ * grow_ * best_ * grow_;
    }
    if (count_ == kCandidates) prune();
    if (count_ < kCandidates) {
      c_[count_++] = c;
      return;
    }
    // Full of near places (a vertex at a loop's centre): keep those with the smaller arcs.
    int worst = 0;
    for (int k = 1; k < count_; ++k)
      if (c_[k].arc > c_[worst].arc) worst = k;
    if (c.arc < c_[worst].arc) c_[worst] = c;
  }

 private:
  void prune() {
    int m = 0;
    for (int k = 0; k < count_; ++k)
      if (c_[k].distance <= best_ * grow_) c_[m++] = c_[k];
    count_ = m;
  }
  double grow_;
  double best_ = std::numeric_limits<double>::infinity();
  double bound2_ = std::numeric_limits<double>::infinity();
  Candidate c_[kCandidates];
  int count_ = 0;
};

}  // namespace

EdgeTree::EdgeTree(const AxialPose& rest, bool closed, double ambiguity)
    : rest_(rest), closed_(closed), ambiguity_(ambiguity) {
  const auto n = static_cast<std::int32_t>(rest.edges.size());
  total_ = rest.edges.back().s0 + rest.edges.back().length;
  order_.resize(n);
  std::vector<Vec3> centre(n);
  for (std::int32_t i = 0; i < n; ++i) {
    order_[i] = i;
    centre[i] = rest.edges[i].P + 0.5 * rest.edges[i].e;
  }
  nodes_.reserve(2 * (n / kLeaf + 1));
  build(0, n, centre);
}

std::int32_t EdgeTree::build(std::int32_t first, std::int32_t count, std::vector<Vec3>& centre) {
  const auto id = static_cast<std::int32_t>(nodes_.size());
  nodes_.emplace_back();
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  Vec3 clo = lo, chi = hi;
  for (std::int32_t k = first; k < first + count; ++k) {
    const Edge& E = rest_.edges[order_[k]];
    lo = lo.cwiseMin(E.P).cwiseMin(E.P + E.e);
    hi = hi.cwiseMax(E.P).cwiseMax(E.P + E.e);
    clo = clo.cwiseMin(centre[order_[k]]);
    chi = chi.cwiseMax(centre[order_[k]]);
  }
  nodes_[id].lo = lo;
  nodes_[id].hi = hi;
  if (count <= kLeaf) {
    nodes_[id].first = first;
    nodes_[id].count = count;
    return id;
  }
  int axis = 0;
  (chi - clo).maxCoeff(&axis);
  const std::int32_t half = count / 2;
  std::nth_element(order_.begin() + first, order_.begin() + first + half,
                   order_.begin() + first + count, [&](std::int32_t a, std::int32_t b) {
                     return centre[a][axis] < centre[b][axis] ||
                            (centre[a][axis] == centre[b][axis] && a < b);
                   });
  const std::int32_t left = build(first, half, centre);
  const std::int32_t right = build(first + half, count - half, centre);
  nodes_[id].left = left;
  nodes_[id].right = right;
  return id;
}

Found EdgeTree::find(const Vec3& x) const {
  Candidates cand(ambiguity_);
  const auto last = static_cast<int>(rest_.edges.size()) - 1;
  double nearest2 = std::numeric_limits<double>::infinity(), nearestU = 0;
  int nearestEdge = 0;
  const auto consider = [&](int i) {
    const Edge& E = rest_.edges[i];
    const Vec3 w = x - E.P;
    const double t = std::clamp(w.dot(E.e) / (E.length * E.length), 0.0, 1.0);
    const double d2 = (w - t * E.e).squaredNorm();
    if (d2 < nearest2) nearest2 = d2, nearestU = t, nearestEdge = i;
    // (w - u e) . (b0 + u db) = 0: a u^2 + b u + c = 0.
    const double a = -E.den, b = w.dot(E.db) - E.en0, c = w.dot(E.b0);
    const auto root = [&](double u) {
      if (!(u >= -kRootSlack && u <= 1 + kRootSlack)) return;
      u = std::clamp(u, 0.0, 1.0);
      cand.add({i, u, (w - u * E.e).norm(), E.s0 + u * E.length, Kind::Plane});
    };
    if (a == 0) {
      if (b != 0) root(-c / b);
    } else {
      const double disc = b * b - 4 * a * c;
      if (disc >= 0) {
        const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
        root(q / a);
        if (q != 0) root(c / q);
      }
    }
    if (closed_) return;
    if (i == 0 && c < 0) cand.add({0, 0, w.norm(), 0, Kind::BeforeStart});
    if (i == last && (w - E.e).dot(E.b0 + E.db) > 0)
      cand.add({last, 1, (w - E.e).norm(), total_, Kind::AfterEnd});
  };

  std::int32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& N = nodes_[stack[--top]];
    if (boxDistance2(N.lo, N.hi, x) > cand.bound2()) continue;
    if (N.left < 0) {
      for (std::int32_t k = N.first; k < N.first + N.count; ++k)
        consider(order_[k]);
      continue;
    }
    const double dl = boxDistance2(nodes_[N.left].lo, nodes_[N.left].hi, x);
    const double dr = boxDistance2(nodes_[N.right].lo, nodes_[N.right].hi, x);
    const bool leftFirst = dl <= dr;  // pushed last, popped first
    stack[top++] = leftFirst ? N.right : N.left;
    stack[top++] = leftFirst ? N.left : N.right;
  }

  Found f;
  if (cand.size() == 0) {
    const Edge& E = rest_.edges[nearestEdge];
    f.edge = nearestEdge, f.u = nearestU, f.distance = std::sqrt(nearest2);
    f.arc = E.s0 + nearestU * E.length, f.kind = Kind::OffPlane;
    return f;
  }
  // The nearest place; among places as near (the tolerance), the one with the smaller arc.
  const double limit = cand.best() * (1 + ambiguity_);
  int chosen = -1;
  for (int k = 0; k < cand.size(); ++k)
    if (cand[k].distance <= limit && (chosen < 0 || cand[k].arc < cand[chosen].arc)) chosen = k;
  const Candidate& c = cand[chosen];
  f.edge = c.edge, f.u = c.u, f.distance = c.distance, f.arc = c.arc, f.kind = c.kind;
  const double apart = 0.5 * M_PI * cand.best();
  double widest = 0;
  for (int k = 0; k < cand.size(); ++k) {
    if (cand[k].distance > limit) continue;
    double s = std::abs(cand[k].arc - c.arc);
    if (closed_) s = std::min(s, total_ - s);
    if (s > apart && s > widest) widest = s, f.ambiguous = true, f.otherArc = cand[k].arc;
  }
  return f;
}

}  // namespace skelmorph::skin::axial
