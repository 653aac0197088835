#include "skelmorph/morph/resample.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

#include "kernels.h"
#include "skelmorph/morph/error.h"
#include "skelmorph/morph/quadrature.h"

namespace skelmorph::morph {

CubicSpline::CubicSpline(const std::vector<Vec3>& points) {
  validatePolyline(points, "spline points");
  const std::size_t n = points.size();  // n knots, n - 1 segments
  knots_.resize(n);
  knots_[0] = 0;
  for (std::size_t k = 1; k < n; ++k)
    knots_[k] = knots_[k - 1] + (points[k] - points[k - 1]).norm();
  // Second derivatives M_k from h_{k-1} M_{k-1} + 2 (h_{k-1} + h_k) M_k + h_k M_{k+1} =
  // 6 (d_k - d_{k-1}), with not-a-knot ends (third derivative continuous at the second and
  // the second-to-last knot): M_0 = ((h_0 + h_1) M_1 - h_0 M_2) / h_1 and its mirror.
  // Solved for M_1..M_{n-2} by the Thomas algorithm. Three points give one parabola.
  std::vector<Vec3> M(n, Vec3::Zero());
  std::vector<double> h(n - 1);
  for (std::size_t k = 0; k + 1 < n; ++k)
    h[k] = knots_[k + 1] - knots_[k];
  auto rhs = [&](std::size_t k) {
    return Vec3(6 * ((points[k + 1] - points[k]) / h[k] - (points[k] - points[k - 1]) / h[k - 1]));
  };
  if (n == 3) {
    M[0] = M[1] = M[2] = rhs(1) / (3 * (h[0] + h[1]));
  } else if (n > 3) {
    const std::size_t m = n - 2;  // unknowns M_1..M_{n-2}, row r is knot r + 1
    std::vector<double> lower(m), diag(m), upper(m);
    std::vector<Vec3> r(m);
    for (std::size_t k = 1; k + 1 < n; ++k) {
      lower[k - 1] = h[k - 1];
      diag[k - 1] = 2 * (h[k - 1] + h[k]);
      upper[k - 1] = h[k];
      r[k - 1] = rhs(k);
    }
    diag[0] += h[0] * (h[0] + h[1]) / h[1];
    upper[0] -= h[0] * h[0] / h[1];
    const double ha = h[n - 3], hb = h[n - 2];
    diag[m - 1] += hb * (ha + hb) / ha;
    lower[m - 1] -= hb * hb / ha;
    for (std::size_t k = 1; k < m; ++k) {
      const double w = lower[k] / diag[k - 1];
      diag[k] -= w * upper[k - 1];
      r[k] -= w * r[k - 1];
    }
    M[m] = r[m - 1] / diag[m - 1];
    for (std::size_t k = m - 1; k >= 1; --k)
      M[k] = (r[k - 1] - upper[k - 1] * M[k + 1]) / diag[k - 1];
    M[0] = ((h[0] + h[1]) * M[1] - h[0] * M[2]) / h[1];
    M[n - 1] = ((ha + hb) * M[n - 2] - hb * M[n - 3]) / ha;
  }
  a_.resize(n - 1);
  b_.resize(n - 1);
  c_.resize(n - 1);
  d_.resize(n - 1);
  for (std::size_t k = 0; k + 1 < n; ++k) {
    a_[k] = points[k];
    b_[k] = (points[k + 1] - points[k]) / h[k] - h[k] * (2 * M[k] + M[k + 1]) / 6;
    c_[k] = M[k] / 2;
    d_[k] = (M[k + 1] - M[k]) / (6 * h[k]);
  }
  // The sub-intervals' arc lengths in parallel (each alone), then summed in order: the same
  // bits on any number of threads.
  table_.assign((n - 1) * kSub + 1, 0.0);
  tbb::task_group_context own(tbb::task_group_context::isolated);  // never cut short
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, n - 1, 256),
      [&](const auto& r) {
        for (std::size_t k = r.begin(); k < r.end(); ++k)
          subLengths(static_cast<int>(k), &table_[k * kSub + 1]);
      },
      own);
  cumulative_.assign(n, 0.0);
  for (std::size_t k = 0; k + 1 < n; ++k) {
    for (int j = 0; j < kSub; ++j)
      table_[k * kSub + j + 1] += table_[k * kSub + j];
    cumulative_[k + 1] = table_[(k + 1) * kSub];
  }
}

int CubicSpline::segmentOf(double u) const {
  const int last = static_cast<int>(knots_.size()) - 2;
  const int k =
      static_cast<int>(std::upper_bound(knots_.begin(), knots_.end(), u) - knots_.begin()) - 1;
  return std::clamp(k, 0, last);
}

int CubicSpline::segmentNear(double u, int k) const {
  const int last = static_cast<int>(knots_.size()) - 2;
  while (k < last && knots_[k + 1] <= u)
    ++k;
  while (k > 0 && knots_[k] > u)
    --k;
  return k;
}

Vec3 CubicSpline::eval(double u) const {
  return evalIn(segmentOf(u), u);
}

Vec3 CubicSpline::evalIn(int k, double u) const {
  const double h = u - knots_[k];
  return a_[k] + h * (b_[k] + h * (c_[k] + h * d_[k]));
}

Vec3 CubicSpline::derivative(double u) const {
  return derivativeIn(segmentOf(u), u);
}

Vec3 CubicSpline::derivativeIn(int k, double u) const {
  const double h = u - knots_[k];
  return b_[k] + h * (2 * c_[k] + 3 * h * d_[k]);
}

// The speeds |P'(u)| of segment k at count parameters: derivative(u).norm(), bit for bit
// (detail::splineSpeeds), several at a time; the arc-length table's 128 a segment are most
// of a key's resampling (docs/performance.md, "A key's edit").
void CubicSpline::speeds(int k, const double* u, double* out, int count) const {
  detail::splineSpeeds(static_cast<std::size_t>(count), knots_[k], b_[k], 2 * c_[k], d_[k], u, out);
}

namespace {

// The 8 Gauss-Legendre nodes of [u0, u1], in the order gaussLegendre8 sums them.
void gaussNodes(double u0, double u1, double* u) {
  const double mid = 0.5 * (u0 + u1), half = 0.5 * (u1 - u0);
  for (int j = 0; j < 4; ++j) {
    u[2 * j] = mid - half * kGaussNode[j];
    u[2 * j + 1] = mid + half * kGaussNode[j];
  }
}

// gaussLegendre8's sum of the speeds f at gaussNodes(u0, u1): the same operations.
double gaussSum(double u0, double u1, const double* f) {
  const double half = 0.5 * (u1 - u0);
  double total = 0;
  for (int j = 0; j < 4; ++j)
    total += kGaussWeight[j] * (f[2 * j] + f[2 * j + 1]);
  return total * half;
}

}  // namespace

double CubicSpline::segmentArcLength(int k, double u0, double u1) const {
  double u[8], f[8];
  gaussNodes(u0, u1, u);
  speeds(k, u, f, 8);
  return gaussSum(u0, u1, f);
}

void CubicSpline::subLengths(int k, double* out) const {
  double u[8 * kSub], f[8 * kSub], ends[kSub + 1];
  const double sub = (knots_[k + 1] - knots_[k]) / kSub;
  for (int j = 0; j <= kSub; ++j)
    ends[j] = knots_[k] + j * sub;
  for (int j = 0; j < kSub; ++j)
    gaussNodes(ends[j], ends[j] + sub, u + 8 * j);
  speeds(k, u, f, 8 * kSub);
  for (int j = 0; j < kSub; ++j)
    out[j] = gaussSum(ends[j], ends[j] + sub, f + 8 * j);
}

double CubicSpline::arcLengthAt(double u) const {
  u = std::clamp(u, knots_.front(), knots_.back());
  const int k = segmentOf(u);
  const double h = (knots_[k + 1] - knots_[k]) / kSub;
  const int j = std::min(kSub - 1, static_cast<int>((u - knots_[k]) / h));
  const double u0 = knots_[k] + j * h;
  return table_[k * kSub + j] + segmentArcLength(k, u0, u);
}

double CubicSpline::parameterAtArcLength(double s) const {
  int k = 0;
  return parameterAtArcLength(s, k);
}

Vec3 CubicSpline::pointAtArcLength(double s) const {
  int k = 0;
  const double u = parameterAtArcLength(s, k);
  return evalIn(segmentNear(u, k), u);  // eval(u), without its search
}

double CubicSpline::parameterAtArcLength(double s, int& seg) const {
  seg = 0;
  if (s <= 0) return knots_.front();
  seg = static_cast<int>(knots_.size()) - 2;
  if (s >= length()) return knots_.back();
  const std::size_t idx = std::min<std::size_t>(
      std::upper_bound(table_.begin(), table_.end(), s) - table_.begin() - 1, table_.size() - 2);
  const int k = static_cast<int>(idx / kSub), j = static_cast<int>(idx % kSub);
  seg = k;
  const double h = (knots_[k + 1] - knots_[k]) / kSub;
  double lo = knots_[k] + j * h, hi = lo + h;
  const double base = table_[idx], uStart = lo;
  // Newton on arc(u) - s with a bisection safeguard inside [lo, hi]. Converged when Newton's
  // own step is below the tolerance: tested before the bracket, since a converged step lands
  // on u, which is now an end of [lo, hi], and taking that for a step out of the bracket sent
  // the search back to bisection (31 to 34 iterations a sample instead of 3 to 5).
  const double tol = 1e-15 * std::max(1.0, std::abs(hi));
  double u = lo + h * (s - base) / (table_[idx + 1] - base);
  for (int it = 0; it < 50; ++it) {
    const double f = base + segmentArcLength(k, uStart, u) - s;
    if (f == 0) return u;
    (f > 0 ? hi : lo) = u;
    const double speed = derivativeIn(segmentNear(u, k), u).norm();  // derivative(u)
    if (speed > 0) {
      const double next = u - f / speed;
      if (std::abs(next - u) <= tol) return next;
      if (next > lo && next < hi) {
        u = next;
        continue;
      }
    }
    const double mid = 0.5 * (lo + hi);
    if (std::abs(mid - u) <= tol) return mid;
    u = mid;
  }
  return u;
}

std::vector<Vec3> resampleArcLength(const std::vector<Vec3>& points, int count) {
  if (count < 2)
    throw InvalidArgument("resampling needs at least 2 samples, got " + std::to_string(count));
  if (count > kMaxCurvePoints)
    throw InvalidArgument("resampling to " + std::to_string(count) +
                          " samples; the largest curve accepted has " +
                          std::to_string(kMaxCurvePoints));
  const CubicSpline spline(points);
  std::vector<Vec3> out(count);
  const double L = spline.length();
  tbb::task_group_context own(tbb::task_group_context::isolated);  // never cut short
  tbb::parallel_for(
      tbb::blocked_range<int>(0, count, 256),
      [&](const auto& r) {
        for (int k = r.begin(); k < r.end(); ++k)
          out[k] = spline.pointAtArcLength(L * k / (count - 1));
      },
      own);
  out.front() = points.front();
  out.back() = points.back();
  return out;
}

}  // namespace skelmorph::morph