#include "skelmorph/skin/axial.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

#include <charconv>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include "axial_kernel.h"
#include "axial_search.h"
#include "skelmorph/io/text.h"
#include "skelmorph/morph/closure.h"
#include "skelmorph/morph/error.h"
#include "skelmorph/morph/frames.h"
#include "skelmorph/morph/rotation.h"
#include "skelmorph/skin/error.h"

namespace skelmorph::skin {

using morph::Quat;
using morph::Vec3;

namespace {

constexpr double kAdapted = 1e-6;        // how far a frame's first column may be off its edge
constexpr std::size_t kPoseBlock = 512;  // edges a block of fillPose

// The bisector of the joint between edges of tangents Ta, Tb (frame Ra of the first): where
// the curve reverses, Ra's normal (any direction across both edges would do).
Vec3 bisector(const Vec3& Ta, const Vec3& Tb, const Quat& Ra) {
  const Vec3 s = Ta + Tb;
  if (s.norm() > 1e-8) return s.normalized();
  const Vec3 n = Ra * Vec3::UnitY();
  return (n - Ta * Ta.dot(n)).normalized();
}

// The roll rho at a joint: M(Tb -> b) Rb = M(Ta -> b) Ra rotX(rho), in (-pi, pi].
double jointRoll(const Vec3& Ta, const Quat& Ra, const Vec3& Tb, const Quat& Rb, const Vec3& b) {
  const Quat Qa = Quat::FromTwoVectors(Ta, b) * Ra, Qb = Quat::FromTwoVectors(Tb, b) * Rb;
  Quat D = Qa.conjugate() * Qb;
  if (D.w() < 0) D.coeffs() = -D.coeffs();
  return 2 * std::atan2(D.x(), D.w());
}

void setEdge(AxialPose::Edge& E, const Quat& R, const Vec3& bs, const Vec3& be, double rs,
             double re) {
  const Vec3 T = E.e / E.length;
  const Quat A = R * morph::rotX(-0.5 * rs);
  Quat B = R * morph::rotX(0.5 * re);
  if (A.coeffs().dot(B.coeffs()) < 0) B.coeffs() = -B.coeffs();
  B.coeffs() -= A.coeffs();  // G(u) = A + u B
  // L(u) = (T.n(u), T x n(u)) = L0 + u L1; A(u) = L(u) G(u) expanded in u.
  const Vec3 c0 = T.cross(bs), c1 = T.cross(be) - c0;
  const double t0 = T.dot(bs), t1 = T.dot(be) - t0;
  const Quat L0(t0, c0.x(), c0.y(), c0.z()), L1(t1, c1.x(), c1.y(), c1.z());
  const Quat q0 = L0 * A, q1a = L0 * B, q1b = L1 * A, q2 = L1 * B;
  const auto put = [](double* to, const Quat& q) {
    to[0] = q.w(), to[1] = q.x(), to[2] = q.y(), to[3] = q.z();
  };
  put(E.A0, q0), put(E.A2, q2), put(E.g0, A), put(E.dg, B);
  Quat q1;
  q1.coeffs() = q1a.coeffs() + q1b.coeffs();
  put(E.A1, q1);
  E.b0 = bs, E.db = be - bs;
  E.k0 = bs.squaredNorm(), E.k1 = 2 * bs.dot(E.db), E.k2 = E.db.squaredNorm();
  E.en0 = E.e.dot(bs), E.den = E.e.dot(be) - E.en0;
}

// The sweep of a curve with n + 1 points and n adapted frames (skin/axial.h), into pose.edges.
// Edges and joints are independent: made in parallel blocks (the same operations on each, so
// the same bits), the arc lengths summed and a bad frame reported in order after them.
void fillPose(const std::vector<Vec3>& p, const std::vector<Quat>& frames, bool closed,
              AxialPose& pose, const std::string& what) {
  const std::size_t n = p.size() - 1;
  if (frames.size() != n)
    throw InvalidOptions(what + ": " + std::to_string(frames.size()) + " frames for " +
                         std::to_string(n) + " edges");
  auto& edges = pose.edges;
  edges.resize(n);
  std::vector<Quat>& R = pose.frames;  // the adapted frames (the curve's own, or its given ones)
  if (&R != &frames) R.resize(n);
  std::vector<double>& off = pose.rolls;  // first: each frame's first column off its edge
  off.resize(n + 1);
  pose.bisectors.resize(n + 1);
  const auto blocks = [&](std::size_t count, const auto& body) {
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, count, kPoseBlock),
        [&](const auto& r) {
          for (std::size_t i = r.begin(); i < r.end(); ++i)
            body(i);
        },
        tbb::simple_partitioner());
  };
  blocks(n, [&](std::size_t i) {
    AxialPose::Edge& E = edges[i];
    E.P = p[i], E.e = p[i + 1] - p[i], E.length = E.e.norm();
    const Vec3 T = E.e / E.length;
    const Quat q = frames[i].normalized();
    const Vec3 c = morph::firstColumn(q);
    off[i] = q.coeffs().allFinite() ? (c - T).norm() : std::numeric_limits<double>::quiet_NaN();
    R[i] = (Quat::FromTwoVectors(c, T) * q).normalized();
  });
  double s = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!(off[i] <= kAdapted))
      throw InvalidOptions(
          what + ": frame " + std::to_string(i) + " is not adapted to edge " + std::to_string(i) +
          " (its first column is off the edge's direction by " + io::number(off[i]) + ")");
    edges[i].s0 = s;
    s += edges[i].length;
  }
  const auto T = [&](std::size_t i) { return Vec3(edges[i].e / edges[i].length); };
  // Joint j's bisector and roll (joint 0 and n: the ends, or a loop's seam joint).
  blocks(n + 1, [&](std::size_t j) {
    Vec3& b = pose.bisectors[j];
    double& rho = pose.rolls[j];
    if (!closed && (j == 0 || j == n)) {
      b = T(j == 0 ? 0 : n - 1), rho = 0;
      return;
    }
    const std::size_t a = j == 0 || j == n ? n - 1 : j - 1, c = j == n ? 0 : j;
    b = bisector(T(a), T(c), R[a]);
    rho = jointRoll(T(a), R[a], T(c), R[c], b);
  });
  blocks(n, [&](std::size_t i) {
    setEdge(edges[i], R[i], pose.bisectors[i], pose.bisectors[i + 1], pose.rolls[i],
            pose.rolls[i + 1]);
  });
}

double smoothFall(double distance, const AxialOptions& o) {
  if (distance <= o.zone) return 1;
  if (!(o.falloff > 0) || distance >= o.zone + o.falloff) return 0;
  const double t = (distance - o.zone) / o.falloff;
  return 1 - t * t * (3 - 2 * t);
}

void checkOptions(const AxialOptions& o) {
  if (o.falloffOfZone)
    throw InvalidOptions("falloff: a fraction of the zone left unresolved (resolveFalloff)");
  if (!(o.zone > 0))
    throw InvalidOptions("zone must be > 0 (world units; infinite for no zone), got " +
                         io::number(o.zone));
  if (!(o.falloff >= 0) || !std::isfinite(o.falloff))
    throw InvalidOptions("falloff must be a finite number >= 0 (world units), got " +
                         io::number(o.falloff));
  if (!(o.ambiguity >= 0) || !std::isfinite(o.ambiguity))
    throw InvalidOptions("ambiguity must be a finite number >= 0, got " + io::number(o.ambiguity));
}

void checkVertices(const std::vector<Vec3>& vertices, const std::vector<Vec3>* normals,
                   const std::vector<double>* weights) {
  const std::size_t V = vertices.size();
  if (V > std::size_t(std::numeric_limits<std::uint32_t>::max()))
    throw InvalidOptions("vertices: " + std::to_string(V) + " is more than 2^32 - 1");
  for (std::size_t v = 0; v < V; ++v)
    if (!vertices[v].allFinite())
      throw InvalidOptions("vertices: vertex " + std::to_string(v) + " is not finite");
  if (normals && normals->size() != V)
    throw InvalidOptions("normals: " + std::to_string(normals->size()) + " for " +
                         std::to_string(V) + " vertices");
  if (normals)
    for (std::size_t v = 0; v < V; ++v)
      if (!(*normals)[v].allFinite())
        throw InvalidOptions("normals: normal " + std::to_string(v) + " is not finite");
  if (weights && weights->size() != V)
    throw InvalidOptions("weights: " + std::to_string(weights->size()) + " for " +
                         std::to_string(V) + " vertices");
  if (weights)
    for (std::size_t v = 0; v < V; ++v)
      if (!((*weights)[v] >= 0 && (*weights)[v] <= 1))
        throw InvalidOptions("weights: weight " + std::to_string(v) + " is " +
                             io::number((*weights)[v]) + ", not in [0, 1]");
}

}  // namespace

void parseFalloff(const std::string& text, AxialOptions& options, const std::string& what) {
  const std::size_t first = text.find_first_not_of(" \t");
  std::size_t last = text.find_last_not_of(" \t");
  const bool percent = last != std::string::npos && text[last] == '%';
  if (percent) last = last > first ? text.find_last_not_of(" \t", last - 1) : std::string::npos;
  double value = std::numeric_limits<double>::quiet_NaN();
  if (first != std::string::npos && last != std::string::npos && last >= first) {
    const char* begin = text.data() + first;
    const char* end = text.data() + last + 1;
    const auto [stop, error] = std::from_chars(begin, end, value);  // not the locale's
    if (error != std::errc() || stop != end) value = std::numeric_limits<double>::quiet_NaN();
  }
  if (!std::isfinite(value) || !(value >= 0))
    throw InvalidOptions(what + " is '" + text +
                         "': give a distance >= 0 in world units (0.25) or a percentage of the "
                         "zone (20%)");
  options.falloff = percent ? value / 100 : value;
  options.falloffOfZone = percent;
}

AxialOptions resolveFalloff(const AxialOptions& options) {
  AxialOptions o = options;
  if (!o.falloffOfZone) return o;
  if (!(o.zone > 0) || !std::isfinite(o.zone))
    throw InvalidOptions("falloff is " + io::number(100 * o.falloff) +
                         "% of the zone, but the zone is " + io::number(o.zone) +
                         ": give a finite zone > 0, or the falloff in world units");
  o.falloff = o.falloff * o.zone;
  o.falloffOfZone = false;
  return o;
}

AxialBinding::AxialBinding(const std::vector<Vec3>& vertices, const morph::Curve& rest,
                           const AxialOptions& options, const std::vector<Vec3>* normals,
                           const std::vector<double>* weights, const io::Interrupter* interrupter)
    : options_(resolveFalloff(options)) {
  checkOptions(options_);
  morph::validatePolyline(rest.points, "rest curve");
  checkVertices(vertices, normals, weights);
  points_ = static_cast<int>(rest.points.size());
  closed_ = morph::isClosed(rest.points);
  if (rest.frames.empty()) {
    rest_.frames = morph::polylineFrames(rest.points, morph::FrameType::Rpaf, closed_);
    fillPose(rest.points, rest_.frames, closed_, rest_, "rest curve");
  } else {
    fillPose(rest.points, rest.frames, closed_, rest_, "rest curve");
  }
  bindAll(vertices, normals, weights, interrupter);
}

void AxialBinding::pose(const morph::Curve& target, AxialPose& pose) const {
  if (target.points.size() != static_cast<std::size_t>(points_))
    throw morph::InvalidCurve("target curve has " + std::to_string(target.points.size()) +
                              " points; the rest curve it deforms from has " +
                              std::to_string(points_));
  morph::validatePolyline(target.points, "target curve");
  if (!target.frames.empty()) {
    fillPose(target.points, target.frames, closed_, pose, "target curve");
    return;
  }
  if (closed_ && !morph::isClosed(target.points))
    throw morph::InvalidCurve(
        "target curve: the rest curve is a closed loop, so the target's "
        "last point must equal its first");
  pose.frames = morph::polylineFrames(target.points, morph::FrameType::Rpaf, closed_);
  fillPose(target.points, pose.frames, closed_, pose, "target curve");
}

void AxialBinding::bindAll(const std::vector<Vec3>& vertices, const std::vector<Vec3>* normals,
                           const std::vector<double>* weights, const io::Interrupter* interrupter) {
  const std::size_t V = vertices.size();
  const axial::EdgeTree tree(rest_, closed_, options_.ambiguity);
  // Not zeroed: the pages are first touched by the blocks below, in parallel and between polls
  // (zeroing 2e6 vertices' arrays took over a second here before the first poll).
  count_ = V;
  bound_.reset(new Bound[V]);
  if (normals) localNormals_.reset(new Vec3[V]);
  std::unique_ptr<double[]> distance(new double[V]);
  std::unique_ptr<std::uint8_t[]> flags(new std::uint8_t[V]);  // kind | 4 ambiguous | 8 folded
  // simple_partitioner: every block at most 4096 vertices, so that a stop is seen within one
  // (auto_partitioner hands a thread far larger ranges when nothing steals).
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, V, 4096),
      [&](const auto& r) {
        io::checkInterrupt(interrupter);
        for (std::size_t v = r.begin(); v < r.end(); ++v) {
          const axial::Found f = tree.find(vertices[v]);
          const axial::Edge& E = rest_.edges[f.edge];
          const Vec3 o = vertices[v] - axial::placeAt(E, f.u);
          const Eigen::Matrix3d F = axial::frameAt(E, f.u);
          const Vec3 d = F.transpose() * o;
          const bool end = f.kind == axial::Kind::BeforeStart || f.kind == axial::Kind::AfterEnd;
          bound_[v] = Bound{f.u, {d.x(), d.y(), d.z()}, end ? -1 - f.edge : f.edge, -1};
          if (normals) localNormals_[v] = F.transpose() * (*normals)[v];
          distance[v] = f.distance;
          flags[v] = static_cast<std::uint8_t>(static_cast<int>(f.kind) | (f.ambiguous ? 4 : 0) |
                                               (!end && axial::foldRatio(E, f.u, o) >= 1 ? 8 : 0));
        }
      },
      tbb::simple_partitioner());
  summarise(vertices, normals, weights, tree, distance.get(), flags.get());
}

// The weights (partial_, slots) and the summary, in vertex order.
void AxialBinding::summarise(const std::vector<Vec3>& vertices, const std::vector<Vec3>* normals,
                             const std::vector<double>* weights, const axial::EdgeTree& tree,
                             const double* distance, const std::uint8_t* flags) {
  AxialSummary& s = summary_;
  s.vertices = count_;
  for (std::size_t v = 0; v < count_; ++v) {
    const double w = smoothFall(distance[v], options_) * (weights ? (*weights)[v] : 1.0);
    if (w != 1) {
      bound_[v].slot = static_cast<std::int32_t>(partial_.size());
      partial_.push_back({w, vertices[v], normals ? (*normals)[v] : Vec3::Zero()});
      if (w == 0) {
        ++s.still;
        continue;
      }
      ++s.partial;
    }
    const auto kind = static_cast<axial::Kind>(flags[v] & 3);
    s.beforeStart += kind == axial::Kind::BeforeStart;
    s.afterEnd += kind == axial::Kind::AfterEnd;
    s.offPlane += kind == axial::Kind::OffPlane;
    s.maxDistance = std::max(s.maxDistance, distance[v]);
    if ((flags[v] & 4) && s.ambiguous++ < AxialSummary::kListed) {
      const axial::Found f = tree.find(vertices[v]);  // again, for the listed few
      s.ambiguousFirst.push_back({v, f.arc, f.distance, f.otherArc});
    }
    if ((flags[v] & 8) && s.folded++ < AxialSummary::kListed) {
      const Place p = place(v);
      const axial::Edge& E = rest_.edges[p.edge];
      const double ratio = axial::foldRatio(E, p.u, vertices[v] - axial::placeAt(E, p.u));
      s.foldedFirst.push_back({v, p.arc, distance[v], ratio});
    }
  }
}

AxialBinding::Place AxialBinding::place(std::size_t v) const {
  if (v >= count_)
    throw std::out_of_range("vertex " + std::to_string(v) + " of a binding of " +
                            std::to_string(count_) + " vertices");
  const Bound& b = bound_[v];
  Place p;
  p.end = b.edge < 0;
  p.edge = p.end ? -1 - b.edge : b.edge;
  p.u = b.u;
  const AxialPose::Edge& E = rest_.edges[p.edge];
  p.arc = E.s0 + b.u * E.length;
  p.weight = b.slot < 0 ? 1.0 : partial_[b.slot].weight;
  return p;
}

}  // namespace skelmorph::skin
