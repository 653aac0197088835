// The shared test curves that every morph test loops over, and random curves with fixed seeds.
#pragma once

#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "skelmorph/morph/curve.h"

using namespace skelmorph;

namespace fixtures {

using morph::Vec3;

struct TestCurve {
  std::string name;
  std::vector<Vec3> points;
};

/// Samples a curve given by its arc-length parametrisation p(s), s in [0, L], at n points.
inline std::vector<Vec3> sampleByArcLength(const std::function<Vec3(double)>& p, double L, int n) {
  std::vector<Vec3> out(n);
  for (int k = 0; k < n; ++k)
    out[k] = p(L * k / (n - 1));
  return out;
}

inline std::vector<Vec3> sampleByParameter(const std::function<Vec3(double)>& p, double a, double b,
                                           int n) {
  std::vector<Vec3> out(n);
  for (int k = 0; k < n; ++k)
    out[k] = p(a + (b - a) * k / (n - 1));
  return out;
}

inline std::vector<Vec3> straight(int n) {
  return sampleByParameter([](double s) { return Vec3(3 * s, 1 * s, 2 * s); }, 0, 1, n);
}
inline std::vector<Vec3> planarArc(int n) {
  return sampleByParameter([](double a) { return Vec3(2 * std::cos(a), 2 * std::sin(a), 0); }, 0,
                           1.5 * M_PI, n);
}
inline std::vector<Vec3> helix(int n) {
  return sampleByParameter([](double a) { return Vec3(std::cos(a), std::sin(a), a / (2 * M_PI)); },
                           0, 4 * M_PI, n);
}
/// An open trefoil: the knot with a gap, so it is an open curve.
inline std::vector<Vec3> knotLike(int n) {
  return sampleByParameter(
      [](double t) {
        return Vec3(std::sin(t) + 2 * std::sin(2 * t), std::cos(t) - 2 * std::cos(2 * t),
                    -std::sin(3 * t));
      },
      0, 1.8 * M_PI, n);
}
/// A quarter circle in xy, a straight stretch of length 2, a quarter circle in xz.
inline std::vector<Vec3> straightInBent(int n) {
  const double a = 0.5 * M_PI, L = a + 2 + a;
  return sampleByArcLength(
      [a](double s) {
        if (s <= a) return Vec3(std::sin(s), 1 - std::cos(s), 0);
        if (s <= a + 2) return Vec3(1, 1 + (s - a), 0);
        const double u = s - a - 2;
        return Vec3(1, 3 + std::sin(u), 1 - std::cos(u));  // bends towards +z
      },
      L, n);
}
/// Two parallel legs of length 2 joined by a half circle of radius 0.3.
inline std::vector<Vec3> hairpin(int n) {
  const double r = 0.3, legs = 2, half = M_PI * r, L = 2 * legs + half;
  return sampleByArcLength(
      [=](double s) {
        if (s <= legs) return Vec3(0, s, 0);
        if (s <= legs + half) {
          const double a = (s - legs) / r;
          return Vec3(r - r * std::cos(a), legs + r * std::sin(a), 0);
        }
        return Vec3(2 * r, legs - (s - legs - half), 0);
      },
      L, n);
}

inline std::vector<TestCurve> testCurves(int n = 40) {
  return {{"straight", straight(n)},
          {"planar_arc", planarArc(n)},
          {"helix", helix(n)},
          {"knot_like", knotLike(n)},
          {"straight_in_bent", straightInBent(n)},
          {"hairpin", hairpin(n)}};
}

/// A random walk with steps in [0.5, 1.5] turning by at most maxTurn radians at each point.
inline std::vector<Vec3> randomCurve(std::mt19937& rng, int n, double maxTurn = 1.0) {
  std::uniform_real_distribution<double> unit(0, 1);
  std::normal_distribution<double> gauss(0, 1);
  std::vector<Vec3> out{Vec3(gauss(rng), gauss(rng), gauss(rng))};
  Vec3 T = Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized();
  for (int k = 1; k < n; ++k) {
    out.push_back(out.back() + (0.5 + unit(rng)) * T);
    Vec3 axis = T.cross(Vec3(gauss(rng), gauss(rng), gauss(rng))).normalized();
    T = Eigen::AngleAxisd(maxTurn * unit(rng), axis) * T;
  }
  return out;
}

/// A random rigid motion p -> R p + d.
struct Rigid {
  Eigen::Matrix3d R;
  Vec3 d;
  std::vector<Vec3> apply(const std::vector<Vec3>& pts) const {
    std::vector<Vec3> out;
    for (const Vec3& p : pts)
      out.push_back(R * p + d);
    return out;
  }
};
inline Rigid randomRigid(std::mt19937& rng) {
  std::normal_distribution<double> gauss(0, 1);
  const morph::Quat q = morph::Quat(gauss(rng), gauss(rng), gauss(rng), gauss(rng)).normalized();
  return {q.toRotationMatrix(), Vec3(5 * gauss(rng), 5 * gauss(rng), 5 * gauss(rng))};
}

inline double maxDistance(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double d = 0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i)
    d = std::max(d, (a[i] - b[i]).norm());
  return a.size() == b.size() ? d : INFINITY;
}

inline double maxAbsDiff(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i)
    d = std::max(d, std::abs(a[i] - b[i]));
  return a.size() == b.size() ? d : INFINITY;
}

}  // namespace fixtures
