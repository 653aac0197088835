#include "morph/closure.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "morph/error.h"

namespace morph {
namespace {

Vec3 tangentOf(const Quat& R) {
  return R * Vec3::UnitX();
}

// rho in R_0 = M R_{n-1} rotX(rho), M the minimal rotation from T_{n-1} to T_0.
double rollAcrossSeam(const std::vector<Quat>& frames) {
  const Quat& last = frames.back();
  const Quat carried = Quat::FromTwoVectors(tangentOf(last), tangentOf(frames.front())) * last;
  const Quat d = carried.conjugate() * frames.front();  // about x, up to rounding
  return 2 * std::atan2(d.x(), d.w());
}

}  // namespace

double seamRoll(const Curve& c) {
  if (c.frames.size() < 3) return 0;
  return std::remainder(rollAcrossSeam(c.frames), 2 * M_PI);
}

std::vector<double> rollTable(const std::function<Curve(double)>& open, double t0, double t1,
                              int samples) {
  std::vector<double> table(std::size_t(samples) + 1);
  for (int k = 0; k <= samples; ++k) {
    Curve c = open(t0 + (t1 - t0) * k / samples);
    table[k] = closeLoop(c, k == 0 ? 0.0 : table[k - 1]).roll;  // measured as closeLoop does
  }
  return table;
}

double rollHint(const std::vector<double>& table, double t0, double t1, double t) {
  if (table.empty()) return 0;
  const int samples = static_cast<int>(table.size()) - 1;
  const double x = std::clamp((t - t0) / (t1 - t0), 0.0, 1.0) * samples;
  const int k = std::min(static_cast<int>(x), samples - 1);
  return samples == 0 ? table[0] : table[k] + (x - k) * (table[k + 1] - table[k]);
}

Closure closeLoop(Curve& c, double rollHint) {
  const std::size_t n = c.points.size() - 1;
  if (c.points.size() < 4)
    throw InvalidCurve("a closed curve needs at least 3 edges, got " + std::to_string(n));
  std::vector<double> s(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    s[i + 1] = s[i] + (c.points[i + 1] - c.points[i]).norm();
  const double L = s[n];
  Closure out;
  const Vec3 E = c.points[n] - c.points[0];
  out.gap = E.norm();
  for (std::size_t i = 1; i < n; ++i)
    c.points[i] -= E * (s[i] / L);
  c.points[n] = c.points[0];
  if (c.frames.size() != n) return out;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 T = (c.points[i + 1] - c.points[i]).normalized();
    c.frames[i] = (Quat::FromTwoVectors(tangentOf(c.frames[i]), T) * c.frames[i]).normalized();
  }
  const double tau = rollHint + std::remainder(rollAcrossSeam(c.frames) - rollHint, 2 * M_PI);
  out.roll = tau;
  double sigma = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) sigma += 0.5 * ((s[i] - s[i - 1]) + (s[i + 1] - s[i]));
    const double a = 0.5 * tau * sigma / L;
    c.frames[i] = (c.frames[i] * Quat(std::cos(a), std::sin(a), 0, 0)).normalized();
  }
  return out;
}

}  // namespace morph
