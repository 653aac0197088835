#include "skelmorph/morph/shapes.h"

#include <cmath>
#include <string>

#include "skelmorph/morph/error.h"

namespace skelmorph::morph {
namespace {
void checkCount(int count) {
  if (count < 2)
    throw InvalidArgument("a curve needs at least 2 samples, got " + std::to_string(count));
}
}  // namespace

std::vector<Vec3> lineCurve(const Vec3& a, const Vec3& b, int count) {
  checkCount(count);
  std::vector<Vec3> out(count);
  for (int k = 0; k < count; ++k) {
    const double s = static_cast<double>(k) / (count - 1);
    out[k] = (1 - s) * a + s * b;
  }
  return out;
}

std::vector<Vec3> arcCurve(double radius, double angle, int count) {
  checkCount(count);
  std::vector<Vec3> out(count);
  for (int k = 0; k < count; ++k) {
    const double a = angle * k / (count - 1);
    out[k] = Vec3(radius * std::cos(a), radius * std::sin(a), 0.0);
  }
  return out;
}

std::vector<Vec3> helixCurve(double radius, double pitch, double turns, int count) {
  checkCount(count);
  std::vector<Vec3> out(count);
  for (int k = 0; k < count; ++k) {
    const double s = static_cast<double>(k) / (count - 1), a = 2 * M_PI * turns * s;
    out[k] = Vec3(radius * std::cos(a), radius * std::sin(a), pitch * turns * s);
  }
  return out;
}

std::vector<Vec3> spiralCurve(double r0, double r1, double height, double turns, int count) {
  checkCount(count);
  std::vector<Vec3> out(count);
  for (int k = 0; k < count; ++k) {
    const double s = static_cast<double>(k) / (count - 1), a = 2 * M_PI * turns * s;
    const double r = (1 - s) * r0 + s * r1;
    out[k] = Vec3(r * std::cos(a), r * std::sin(a), height * s);
  }
  return out;
}

}  // namespace skelmorph::morph
namespace skelmorph::morph {
namespace {
// `count` points of a closed curve p(u), u in [0, 2 pi), and the first again at the end.
template <class F>
std::vector<Vec3> loop(int count, F p) {
  if (count < 3)
    throw InvalidArgument("a closed curve needs at least 3 samples, got " + std::to_string(count));
  std::vector<Vec3> out(count + 1);
  for (int k = 0; k < count; ++k)
    out[k] = p(2 * M_PI * k / count);
  out[count] = out[0];
  return out;
}
}  // namespace

std::vector<Vec3> ringCurve(double radius, int count) {
  return loop(count, [&](double u) { return Vec3(radius * std::cos(u), radius * std::sin(u), 0); });
}

std::vector<Vec3> trefoilCurve(double radius, int count) {
  const double s = radius / 3;  // the knot (sin u + 2 sin 2u, cos u - 2 cos 2u, -sin 3u) reaches 3
  return loop(count, [&](double u) {
    return Vec3(s * (std::sin(u) + 2 * std::sin(2 * u)), s * (std::cos(u) - 2 * std::cos(2 * u)),
                -s * std::sin(3 * u));
  });
}

std::vector<Vec3> figureEightCurve(double radius, double lift, int count) {
  return loop(count, [&](double u) {
    return Vec3(radius * std::sin(u), radius * std::sin(u) * std::cos(u), lift * std::cos(u));
  });
}

}  // namespace skelmorph::morph