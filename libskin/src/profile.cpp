#include "skin/profile.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "io/error.h"
#include "io/input.h"
#include "morph/error.h"
#include "skin/error.h"

namespace skin {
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
  for (std::size_t a = 0; a < m; ++a)
    for (std::size_t c = a + 2; c < m; ++c) {
      if (a == 0 && c == m - 1) continue;  // neighbours through the closing edge
      if (segmentsCross(points[a], points[a + 1], points[c], points[(c + 1) % m]))
        throw InvalidProfile("profile edges " + std::to_string(a) + " and " + std::to_string(c) +
                             " cross: the polygon must be simple");
    }
  if (area < 0) std::reverse(points.begin() + 1, points.end());  // keep point 0 first
  const double c = std::cos(rotation), s = std::sin(rotation);
  for (Vec2& p : points)
    p = Vec2(c * p.x() - s * p.y(), s * p.x() + c * p.y());
  return Profile(std::move(points));
}

Profile Profile::named(ProfileShape shape, int sides) {
  return shape == ProfileShape::Square ? square() : circle(sides);
}

Profile Profile::fromFile(const std::string& path, double rotation) {
  io::requireRegularFile(path, "profile");
  std::ifstream in(path);
  if (!in) throw io::InputError(path + ": cannot open the profile for reading");
  std::vector<Vec2> points;
  std::string raw;
  std::size_t line = 0;
  while (std::getline(in, raw)) {
    ++line;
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
    points.push_back(Vec2(y, z));
  }
  try {
    return polygon(std::move(points), rotation);
  } catch (const InvalidProfile& e) {
    throw InvalidProfile(path + ": " + e.what());
  }
}

std::vector<std::array<int, 3>> triangulatePolygon(const std::vector<Vec2>& p) {
  std::vector<int> idx(p.size());
  for (std::size_t j = 0; j < p.size(); ++j)
    idx[j] = static_cast<int>(j);
  std::vector<std::array<int, 3>> out;
  auto inside = [&](const Vec2& q, const Vec2& a, const Vec2& b, const Vec2& c) {
    return cross(b - a, q - a) >= 0 && cross(c - b, q - b) >= 0 && cross(a - c, q - c) >= 0;
  };
  std::size_t guard = 0;
  while (idx.size() > 3 && guard++ < 4 * p.size() * p.size()) {
    const std::size_t k = idx.size();
    bool clipped = false;
    for (std::size_t j = 0; j < k; ++j) {
      const int a = idx[(j + k - 1) % k], b = idx[j], c = idx[(j + 1) % k];
      if (cross(p[b] - p[a], p[c] - p[b]) <= 0) continue;  // reflex or flat
      bool ear = true;
      for (int v : idx)
        if (v != a && v != b && v != c && inside(p[v], p[a], p[b], p[c])) {
          ear = false;
          break;
        }
      if (!ear) continue;
      out.push_back({a, b, c});
      idx.erase(idx.begin() + static_cast<long>(j));
      clipped = true;
      break;
    }
    if (!clipped) break;
  }
  if (idx.size() == 3) out.push_back({idx[0], idx[1], idx[2]});
  if (out.size() != p.size() - 2) throw InvalidProfile("profile could not be triangulated");
  return out;
}

}  // namespace skin
