#include "skelmorph/skin/profile.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>
#include <unordered_map>

#include "skelmorph/io/error.h"
#include "skelmorph/io/input.h"
#include "skelmorph/morph/error.h"
#include "skelmorph/skin/error.h"

namespace skelmorph::skin {
namespace {

double cross(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

double signedArea(const std::vector<Vec2>& p) {
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    a += cross(p[i], p[(i + 1) % p.size()]);
  return 0.5 * a;
}

// Proper intersection of segments ab and cd (shared end points excluded by the caller).
bool segmentsCross(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a);
  const double d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0)) && d1 != 0 && d2 != 0 && d3 != 0 &&
         d4 != 0;
}

// The first pair of edges (a, c) that cross, a < c, not neighbours; {-1, -1} when the polygon
// is simple. Edges go into the cells of a uniform grid (about one edge a cell) over their
// bounding boxes; only edges that share a cell are tested, so a fine profile costs about
// linear time where the all-pairs test was quadratic (a 1e6-point profile took 30 minutes).
std::pair<long, long> firstCrossing(const std::vector<Vec2>& p) {
  const std::size_t m = p.size();
  Vec2 lo = p[0], hi = p[0];
  for (const Vec2& q : p)
    lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  const double side = std::max((hi - lo).maxCoeff(), 1e-300);
  const double cells = std::clamp(std::sqrt(double(m)), 1.0, 4096.0);
  const double cell = side / cells;
  auto cellOf = [&](double v, double from) {
    return std::clamp(static_cast<long>((v - from) / cell), 0L, static_cast<long>(cells));
  };
  std::unordered_map<long, std::vector<long>> grid;
  const long stride = static_cast<long>(cells) + 1;
  for (std::size_t e = 0; e < m; ++e) {
    const Vec2 &a = p[e], &b = p[(e + 1) % m];
    const long x0 = cellOf(std::min(a.x(), b.x()), lo.x()),
               x1 = cellOf(std::max(a.x(), b.x()), lo.x());
    const long y0 = cellOf(std::min(a.y(), b.y()), lo.y()),
               y1 = cellOf(std::max(a.y(), b.y()), lo.y());
    for (long x = x0; x <= x1; ++x)
      for (long y = y0; y <= y1; ++y)
        grid[x * stride + y].push_back(static_cast<long>(e));
  }
  std::pair<long, long> first(-1, -1);
  auto neighbours = [m](long a, long c) {
    return c == a + 1 || (a == 0 && c == static_cast<long>(m) - 1);
  };
  for (const auto& [cellKey, edges] : grid)
    for (std::size_t i = 0; i < edges.size(); ++i)
      for (std::size_t j = i + 1; j < edges.size(); ++j) {
        const long a = std::min(edges[i], edges[j]), c = std::max(edges[i], edges[j]);
        if (a == c || neighbours(a, c)) continue;
        if (first.first >= 0 && std::make_pair(a, c) >= first) continue;
        if (segmentsCross(p[a], p[a + 1], p[c], p[(c + 1) % m])) first = {a, c};
      }
  return first;
}

}  // namespace

Profile::Profile(std::vector<Vec2> points) : points_(std::move(points)) {
  const std::size_t m = points_.size();
  normals_.resize(m);
  u_.resize(m);
  std::vector<double> edge(m);
  for (std::size_t j = 0; j < m; ++j) {
    edge[j] = (points_[(j + 1) % m] - points_[j]).norm();
    perimeter_ += edge[j];
    extent_ = std::max(extent_, points_[j].norm());
  }
  double s = 0;
  star_ = true;
  for (std::size_t j = 0; j < m; ++j) {
    u_[j] = s / perimeter_;
    s += edge[j];
    const Vec2 a = points_[(j + m - 1) % m], b = points_[j], c = points_[(j + 1) % m];
    const Vec2 e0 = (b - a).normalized(), e1 = (c - b).normalized();
    // Outward normal of a CCW edge (dy, dz) is (dz, -dy).
    const Vec2 n = Vec2(e0.y(), -e0.x()) + Vec2(e1.y(), -e1.x());
    normals_[j] = n.norm() > 1e-12 ? Vec2(n.normalized()) : Vec2(e1.y(), -e1.x());
    if (!(cross(b, c) > 0)) star_ = false;
  }
  area_ = signedArea(points_);
}

Profile Profile::circle(int sides) {
  if (sides < 3)
    throw InvalidOptions("a circle profile needs at least 3 sides, got " + std::to_string(sides));
  std::vector<Vec2> p(sides);
  for (int j = 0; j < sides; ++j) {
    const double a = 2 * M_PI * j / sides;
    p[j] = Vec2(std::cos(a), std::sin(a));
  }
  return Profile(std::move(p));
}

Profile Profile::square() {
  const double h = std::sqrt(0.5);
  return Profile({Vec2(h, -h), Vec2(h, h), Vec2(-h, h), Vec2(-h, -h)});
}

Profile Profile::polygon(std::vector<Vec2> points, double rotation) {
  const std::size_t m = points.size();
  if (m < 3) throw InvalidProfile("a profile needs at least 3 points, got " + std::to_string(m));
  if (m > static_cast<std::size_t>(kMaxProfilePoints))
    throw InvalidProfile("a profile of " + std::to_string(m) + " points; at most " +
                         std::to_string(kMaxProfilePoints) + " are accepted");
  if (!std::isfinite(rotation)) throw InvalidProfile("profile rotation is not finite");
  double scale = 0;
  for (std::size_t j = 0; j < m; ++j) {
    if (!points[j].allFinite())
      throw InvalidProfile("profile point " + std::to_string(j) + " is not finite");
    scale = std::max(scale, points[j].norm());
  }
  for (std::size_t j = 0; j < m; ++j)
    if ((points[(j + 1) % m] - points[j]).norm() <= 1e-12 * std::max(scale, 1e-300))
      throw InvalidProfile("profile points " + std::to_string(j) + " and " +
                           std::to_string((j + 1) % m) + " coincide");
  const double area = signedArea(points);
  if (std::abs(area) <= 1e-12 * scale * scale) throw InvalidProfile("profile encloses no area");
  const auto [ea, ec] = firstCrossing(points);
  if (ea >= 0)
    throw InvalidProfile("profile edges " + std::to_string(ea) + " and " + std::to_string(ec) +
                         " cross: the polygon must be simple");
  if (area < 0) std::reverse(points.begin() + 1, points.end());  // keep point 0 first
  const double c = std::cos(rotation), s = std::sin(rotation);
  for (Vec2& p : points)
    p = Vec2(c * p.x() - s * p.y(), s * p.x() + c * p.y());
  return Profile(std::move(points));
}

Profile Profile::named(ProfileShape shape, int sides) {
  return shape == ProfileShape::Square ? square() : circle(sides);
}

Profile resolveProfile(const ProfileChoice& c) {
  if (c.sides < 3 || c.sides > kMaxProfilePoints)
    throw InvalidOptions("sides must be in [3, " + std::to_string(kMaxProfilePoints) + "], got " +
                         std::to_string(c.sides));
  if (c.polygon) return Profile::polygon(*c.polygon, c.rotation);
  const std::optional<ProfileShape> shape = io::valueOf(kProfileShapeNames, c.name);
  if (!shape) return Profile::fromFile(c.name, c.rotation);
  Profile p = Profile::named(*shape, c.sides);
  // A polygon again: the square's (or a turned circle's) points checked as any polygon's.
  if (c.rotation != 0 || *shape == ProfileShape::Square)
    return Profile::polygon(p.points(), c.rotation);
  return p;
}

Profile Profile::fromFile(const std::string& path, double rotation) {
  // 64 MiB holds kMaxProfilePoints lines of any sensible length.
  std::istringstream in(io::readFile(path, std::uintmax_t(64) << 20, "profile"));
  std::vector<Vec2> points;
  std::string raw;
  std::size_t line = 0;
  while (std::getline(in, raw)) {
    ++line;
    if (line == 1 && raw.compare(0, 3, "\xEF\xBB\xBF") == 0) raw.erase(0, 3);  // UTF-8 BOM
    const std::string body = raw.substr(0, raw.find('#'));
    std::istringstream fields(body);
    std::string a, b, extra;
    if (!(fields >> a)) continue;
    double y = 0, z = 0;
    std::size_t ia = 0, ib = 0;
    try {
      if (!(fields >> b) || (fields >> extra)) throw std::invalid_argument("count");
      y = std::stod(a, &ia);
      z = std::stod(b, &ib);
    } catch (const std::exception&) {
      ia = ib = 0;
    }
    if (ia != a.size() || ib != b.size() || a.empty() || b.empty())
      throw morph::ParseError(path, line, "expected two numbers 'y z', got '" + body + "'");
    if (points.size() >= static_cast<std::size_t>(kMaxProfilePoints))
      throw morph::ParseError(path, line,
                              "more than " + std::to_string(kMaxProfilePoints) +
                                  " profile points; at most " + std::to_string(kMaxProfilePoints) +
                                  " are accepted");
    points.push_back(Vec2(y, z));
  }
  try {
    return polygon(std::move(points), rotation);
  } catch (const InvalidProfile& e) {
    throw InvalidProfile(path + ": " + e.what());
  }
}

// Ear clipping on a ring of the remaining vertices, walking on from the last ear (no restart
// from vertex 0) and testing against an ear only the reflex vertices in the cells of a
// uniform grid that its bounding box covers: a convex vertex cannot lie inside an ear of a
// simple polygon. Near-linear for fine profiles where the all-vertices test was cubic.
std::vector<std::array<int, 3>> triangulatePolygon(const std::vector<Vec2>& p) {
  const int m = static_cast<int>(p.size());
  std::vector<int> prev(m), next(m);
  for (int j = 0; j < m; ++j)
    prev[j] = (j + m - 1) % m, next[j] = (j + 1) % m;
  auto convex = [&](int b) { return cross(p[b] - p[prev[b]], p[next[b]] - p[b]) > 0; };
  std::vector<char> reflex(m);
  std::size_t reflexCount = 0;
  for (int j = 0; j < m; ++j)
    reflexCount += (reflex[j] = !convex(j));
  // The grid of reflex vertices (a reflex vertex may turn convex, never back: flags suffice).
  Vec2 lo = p[0], hi = p[0];
  for (const Vec2& q : p)
    lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  const long cells = std::clamp(static_cast<long>(std::sqrt(double(reflexCount))), 1L, 2048L);
  const Vec2 size = (hi - lo).cwiseMax(Vec2::Constant(1e-300)) / double(cells);
  auto cellOf = [&](double v, double from, double step) {
    return std::clamp(static_cast<long>((v - from) / step), 0L, cells - 1);
  };
  std::vector<std::vector<int>> grid(std::size_t(cells * cells));
  for (int j = 0; j < m; ++j)
    if (reflex[j])
      grid[std::size_t(cellOf(p[j].x(), lo.x(), size.x()) * cells +
                       cellOf(p[j].y(), lo.y(), size.y()))]
          .push_back(j);
  auto inside = [&](const Vec2& q, const Vec2& a, const Vec2& b, const Vec2& c) {
    return cross(b - a, q - a) >= 0 && cross(c - b, q - b) >= 0 && cross(a - c, q - c) >= 0;
  };
  auto isEar = [&](int b) {
    if (!convex(b)) return false;
    const int a = prev[b], c = next[b];
    const Vec2 tlo = p[a].cwiseMin(p[b]).cwiseMin(p[c]), thi = p[a].cwiseMax(p[b]).cwiseMax(p[c]);
    const long x0 = cellOf(tlo.x(), lo.x(), size.x()), x1 = cellOf(thi.x(), lo.x(), size.x());
    const long y0 = cellOf(tlo.y(), lo.y(), size.y()), y1 = cellOf(thi.y(), lo.y(), size.y());
    for (long x = x0; x <= x1; ++x)
      for (long y = y0; y <= y1; ++y)
        for (int v : grid[std::size_t(x * cells + y)])
          if (reflex[v] && v != a && v != b && v != c && inside(p[v], p[a], p[b], p[c]))
            return false;
    return true;
  };
  std::vector<std::array<int, 3>> out;
  out.reserve(m > 2 ? m - 2 : 0);
  int left = m, b = 0, sinceEar = 0;
  while (left > 3 && sinceEar < left) {
    if (!isEar(b)) {
      b = next[b];
      ++sinceEar;
      continue;
    }
    const int a = prev[b], c = next[b];
    out.push_back({a, b, c});
    next[a] = c, prev[c] = a;
    --left;
    sinceEar = 0;
    for (int v : {a, c})
      if (reflex[v] && convex(v)) reflex[v] = 0;
    b = a;  // the neighbours' ear status changed: look again from the one before
  }
  if (left == 3) out.push_back({prev[b], b, next[b]});
  if (out.size() != p.size() - 2) throw InvalidProfile("profile could not be triangulated");
  return out;
}

}  // namespace skelmorph::skin