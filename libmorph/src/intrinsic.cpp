#include "skelmorph/morph/intrinsic.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

#include "frames_detail.h"
#include "skelmorph/morph/closure.h"
#include "skelmorph/morph/error.h"
#include "skelmorph/morph/rotation.h"

namespace skelmorph::morph {

double Intrinsic::totalLength() const {
  double total = 0;
  for (double l : length)
    total += l;
  return total;
}

namespace {

double wrapNear(double angle, double reference) {
  return angle - 2.0 * M_PI * std::round((angle - reference) / (2.0 * M_PI));
}

// The joints of a loop from its closed frames: q_j = R_j^-1 R_{j+1} (R_n = R_0), each split
// into (alpha, theta, phi) with theta unwrapped along the loop.
void encodeLoopJoints(const std::vector<Quat>& frames, Intrinsic& key) {
  const std::size_t n = frames.size();
  key.q.resize(n);
  key.alpha.resize(n);
  key.theta.resize(n);
  key.phi.resize(n);
  double thetaLast = 0;
  for (std::size_t j = 0; j < n; ++j) {
    key.q[j] = (frames[j].conjugate() * frames[(j + 1) % n]).normalized();
    const SwingTwist st = swingTwist(key.q[j], thetaLast);
    key.alpha[j] = st.alpha;
    key.theta[j] = thetaLast = wrapNear(st.theta, thetaLast);
    key.phi[j] = st.phi;
  }
}

// R_i -> R_i rotX(rho_i) for every edge (rho has n + 1 values, rho_n the roll of the edge
// after the last joint: edge 0 again for a loop, plus any whole turns).
Intrinsic rolledEdges(const Intrinsic& key, const std::vector<double>& rho) {
  Intrinsic out = key;
  out.R0 = (key.R0 * rotX(rho[0])).normalized();
  for (std::size_t i = 0; i < key.q.size(); ++i) {
    out.q[i] = (rotX(-rho[i]) * key.q[i] * rotX(rho[i + 1])).normalized();
    out.theta[i] = key.theta[i] - rho[i];
    out.phi[i] = key.phi[i] + rho[i + 1] - rho[i];
  }
  return out;
}

}  // namespace

Intrinsic encode(const std::vector<Vec3>& points, FrameType frame, const ScalarField& twist,
                 bool closed, int turns) {
  twist.validate("twist field");
  Intrinsic key;
  key.frame = frame;
  key.closed = closed;
  key.P0 = points[0];
  key.length = edgeLengths(points);
  if (closed) {
    const std::vector<Quat> frames = closedFrames(points, frame, turns);
    key.R0 = frames[0];
    encodeLoopJoints(frames, key);
  } else {
    detail::Propagation p = detail::propagate(points, frame);
    key.R0 = p.frames[0];
    key.q = std::move(p.q);
    key.alpha = std::move(p.alpha);
    key.theta = std::move(p.theta);
    key.phi = std::move(p.phi);
  }
  const std::size_t n = key.length.size();
  key.twist.assign(n, 0.0);
  if (!twist.empty()) {
    const double L = key.totalLength();
    double s = 0;
    for (std::size_t i = 0; i < n; ++i) {
      key.twist[i] = twist((s + 0.5 * key.length[i]) / L);  // at the edge midpoint
      s += key.length[i];
    }
  }
  return key;
}

Intrinsic wound(const Intrinsic& key, int turns) {
  if (!key.closed || turns == 0) return key;
  const std::size_t n = key.length.size();
  const double L = key.totalLength();
  std::vector<double> rho(n + 1);
  double sigma = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) sigma += 0.5 * (key.length[i - 1] + key.length[i]);
    rho[i] = 2 * M_PI * turns * sigma / L;
  }
  rho[n] = 2 * M_PI * turns;
  return rolledEdges(key, rho);
}

Intrinsic rolled(const Intrinsic& key, double rho) {
  Intrinsic out = key;
  const Quat r = rotX(rho), rInv = rotX(-rho);
  out.R0 = (key.R0 * r).normalized();
  for (std::size_t i = 0; i < key.q.size(); ++i) {
    out.q[i] = (rInv * key.q[i] * r).normalized();
    out.theta[i] = key.theta[i] - rho;
  }
  return out;
}

Intrinsic bakeTwist(const Intrinsic& key) {
  std::vector<double> rho = key.twist;
  rho.push_back(key.twist[key.closed ? 0 : key.twist.size() - 1]);
  Intrinsic out = rolledEdges(key, rho);
  out.twist.assign(key.twist.size(), 0.0);
  return out;
}

Intrinsic fromVertex(const Intrinsic& key, std::size_t c, double thetaNear) {
  const std::size_t n = key.length.size();
  if (!key.closed) throw InvalidArgument("fromVertex: the key is open; only a loop has no end");
  if (c >= n)
    throw InvalidArgument("fromVertex: vertex " + std::to_string(c) + " of a loop of " +
                          std::to_string(n) + " edges");
  Intrinsic out = key;
  if (c > 0) {
    const Curve c0 = reconstruct(key, false);
    out.P0 = c0.points[c];
    out.R0 = c0.frames[c];
  }
  auto turn = [&](auto& v) { std::rotate(v.begin(), v.begin() + c, v.end()); };
  turn(out.length);
  turn(out.q);
  turn(out.alpha);
  turn(out.theta);
  turn(out.phi);
  turn(out.twist);
  double last = thetaNear;
  for (double& theta : out.theta)
    theta = last = wrapNear(theta, last);
  return out;
}

Curve reconstruct(const Intrinsic& key, bool withTwist) {
  const std::size_t n = key.length.size();
  Curve out;
  out.points.resize(n + 1);
  out.frames.resize(n);
  Quat R = key.R0;
  out.points[0] = key.P0;
  for (std::size_t i = 0; i < n; ++i) {
    out.frames[i] = withTwist ? (R * rotX(key.twist[i])) : R;
    out.points[i + 1] = out.points[i] + key.length[i] * firstColumn(R);  // eq. 1
    if (i + 1 < n) R = (R * key.q[i]).normalized();                      // eq. 8
  }
  return out;
}

double deformationMeasure(const Intrinsic& k0, const Intrinsic& k1) {
  if (k0.q.size() != k1.q.size())
    throw InvalidArgument("deformation measure: keys have " + std::to_string(k0.length.size()) +
                          " and " + std::to_string(k1.length.size()) + " edges");
  double total = 0;
  for (std::size_t i = 0; i < k0.q.size(); ++i)
    total += sphereDistance(k0.q[i], k1.q[i]);
  return total;
}

double minimalRoll(const Intrinsic& k0, const Intrinsic& k1) {
  if (k0.q.size() != k1.q.size())
    throw InvalidArgument("minimal roll: keys have " + std::to_string(k0.length.size()) + " and " +
                          std::to_string(k1.length.size()) + " edges");
  // q0 . (rotX(-rho) q1 rotX(rho)) = A + B cos(rho) + C sin(rho): conjugation turns the
  // (y, z) part of q1 by -rho about x and keeps w and x.
  const std::size_t m = k0.q.size();
  std::vector<double> A(m), B(m), C(m);
  for (std::size_t i = 0; i < m; ++i) {
    const Quat &a = k0.q[i], &b = k1.q[i];
    A[i] = a.w() * b.w() + a.x() * b.x();
    B[i] = a.y() * b.y() + a.z() * b.z();
    C[i] = a.y() * b.z() - a.z() * b.y();
  }
  auto measure = [&](double rho) {
    const double c = std::cos(rho), s = std::sin(rho);
    double total = 0;
    for (std::size_t i = 0; i < m; ++i)
      total += std::acos(std::min(1.0, std::abs(A[i] + B[i] * c + C[i] * s)));
    return total;
  };
  // d/drho of the measure: sum of -sign(x) x' / sqrt(1 - x^2), x' = -B sin + C cos.
  auto slope = [&](double rho) {
    const double c = std::cos(rho), s = std::sin(rho);
    double total = 0;
    for (std::size_t i = 0; i < m; ++i) {
      const double x = A[i] + B[i] * c + C[i] * s, dx = -B[i] * s + C[i] * c;
      const double root = std::sqrt(std::max(1.0 - x * x, 1e-300));
      total -= (x < 0 ? -dx : dx) / root;
    }
    return total;
  };
  // Every local minimum of a fine grid, refined by bisection on the slope's sign change
  // (function values alone cannot locate a minimum better than sqrt(epsilon)).
  constexpr int kGrid = 720;
  const double step = 2.0 * M_PI / kGrid;
  std::vector<double> grid(kGrid);  // each value alone, in parallel: the same bits on any threads
  tbb::task_group_context own(tbb::task_group_context::isolated);  // never cut short
  tbb::parallel_for(
      tbb::blocked_range<int>(0, kGrid, 8),
      [&](const auto& r) {
        for (int k = r.begin(); k < r.end(); ++k)
          grid[k] = measure(-M_PI + step * k);
      },
      own);
  std::vector<std::pair<double, double>> minima;  // (measure, rho)
  for (int k = 0; k < kGrid; ++k) {
    const double prev = grid[(k + kGrid - 1) % kGrid], next = grid[(k + 1) % kGrid];
    if (!(grid[k] <= prev && grid[k] <= next)) continue;
    const double center = -M_PI + step * k;
    double lo = center - step, hi = center + step;
    double rho = center;
    if (slope(lo) < 0 && slope(hi) > 0) {
      for (int it = 0; it < 100 && hi - lo > 1e-15; ++it) {
        const double mid = 0.5 * (lo + hi);
        (slope(mid) > 0 ? hi : lo) = mid;
      }
      rho = 0.5 * (lo + hi);
    }
    const double value = measure(rho);
    minima.push_back(value <= grid[k] ? std::pair{value, rho} : std::pair{grid[k], center});
  }
  // Ties (symmetric keys) go to the smallest roll, then to the positive one, so that the
  // choice does not depend on rounding.
  double bestValue = minima.front().first;
  for (const auto& mv : minima)
    bestValue = std::min(bestValue, mv.first);
  double best = 0;
  bool found = false;
  for (const auto& [value, raw] : minima) {
    if (value > bestValue + 1e-9 * (1.0 + bestValue)) continue;
    const double rho = std::remainder(raw, 2.0 * M_PI);
    if (!found || std::abs(rho) < std::abs(best) - 1e-9 ||
        (std::abs(std::abs(rho) - std::abs(best)) <= 1e-9 && rho > best)) {
      best = rho;
      found = true;
    }
  }
  return best;
}

}  // namespace skelmorph::morph