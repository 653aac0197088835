#include "skelmorph/morph/curve.h"

#include <algorithm>

#include <cmath>
#include <string>

#include "skelmorph/morph/error.h"

namespace skelmorph::morph {

void validatePolyline(const std::vector<Vec3>& points, const char* what, double relTol) {
  const std::string name(what);
  if (points.size() < 2)
    throw InvalidCurve(name + " has " + std::to_string(points.size()) +
                       " point(s); at least 2 are needed");
  if (points.size() > static_cast<std::size_t>(kMaxCurvePoints))
    throw InvalidCurve(name + " has " + std::to_string(points.size()) +
                       " points; the largest curve accepted has " +
                       std::to_string(kMaxCurvePoints));
  Vec3 lo = points[0], hi = points[0];
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite())
      throw InvalidCurve(
          name + ": point " + std::to_string(i) + " has a NaN or infinite coordinate", i);
    lo = lo.cwiseMin(points[i]);
    hi = hi.cwiseMax(points[i]);
  }
  const double diagonal = (hi - lo).norm();
  if (!std::isfinite(diagonal))
    throw InvalidCurve(name + ": coordinates are too large (bounding box overflows)");
  const double minEdge = relTol * diagonal;
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    if ((points[i + 1] - points[i]).norm() <= minEdge)
      throw InvalidCurve(name + ": points " + std::to_string(i) + " and " + std::to_string(i + 1) +
                             " coincide (zero-length edge " + std::to_string(i) + ")",
                         i + 1);
  }
}

double polylineLength(const std::vector<Vec3>& points) {
  double total = 0;
  for (std::size_t i = 0; i + 1 < points.size(); ++i)
    total += (points[i + 1] - points[i]).norm();
  return total;
}

std::vector<double> edgeLengths(const std::vector<Vec3>& points) {
  std::vector<double> out;
  for (std::size_t i = 0; i + 1 < points.size(); ++i)
    out.push_back((points[i + 1] - points[i]).norm());
  return out;
}

std::vector<double> turningAngles(const std::vector<Vec3>& points) {
  std::vector<double> out;
  for (std::size_t i = 0; i + 2 < points.size(); ++i) {
    const Vec3 a = points[i + 1] - points[i], b = points[i + 2] - points[i + 1];
    out.push_back(std::atan2(a.cross(b).norm(), a.dot(b)));
  }
  return out;
}

std::vector<double> dihedralAngles(const std::vector<Vec3>& points) {
  std::vector<double> out;
  for (std::size_t i = 0; i + 3 < points.size(); ++i) {
    const Vec3 e0 = points[i + 1] - points[i], e1 = points[i + 2] - points[i + 1],
               e2 = points[i + 3] - points[i + 2];
    const Vec3 n0 = e0.cross(e1), n1 = e1.cross(e2);
    if (n0.norm() <= 1e-12 * e0.norm() * e1.norm() || n1.norm() <= 1e-12 * e1.norm() * e2.norm()) {
      out.push_back(0.0);
      continue;
    }
    out.push_back(std::atan2(n0.cross(n1).dot(e1.normalized()), n0.dot(n1)));
  }
  return out;
}

void frameAt(const Curve& c, double u, Vec3& P, Quat& R) {
  const double L = polylineLength(c.points), target = std::clamp(u, 0.0, 1.0) * L;
  double s = 0;
  for (std::size_t i = 0; i + 1 < c.points.size(); ++i) {
    const double l = (c.points[i + 1] - c.points[i]).norm();
    if (s + l >= target || i + 2 == c.points.size()) {
      const double f = l > 0 ? std::clamp((target - s) / l, 0.0, 1.0) : 0.0;
      P = (1 - f) * c.points[i] + f * c.points[i + 1];
      R = c.frames[i];
      return;
    }
    s += l;
  }
}

}  // namespace skelmorph::morph