#include "morph/shapes.h"

#include <cmath>
#include <string>

#include "morph/error.h"

namespace morph {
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

}  // namespace morph
