// Clearance (skin::findContacts): BM_ClearanceGrid/N on a helix of N points (radius 1, pitch
// 0.5, 50 points a turn, reach 0.05 as the tube benchmark's radius) with five dents that dip
// onto the turn below, 0.08 away (five real passes); BM_ClearanceAllPairs/N, the naive
// O(N^2) baseline: the closest points of every segment pair. Both on one thread.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "skelmorph/skin/clearance.h"

using namespace skelmorph;

namespace {

using morph::Vec3;

skin::ClearanceCurve dentedHelix(int n) {
  const double pitch = 0.5, depth = 0.42, perTurn = 50;
  skin::ClearanceCurve c;
  for (int i = 0; i < n; ++i) {
    const double t = 2 * M_PI * i / perTurn;
    double z = pitch * t / (2 * M_PI);
    for (int k = 1; k <= 5; ++k) {  // a cos^2 dent one turn wide
      const double x = (i - k * n / 6.0) / (perTurn / 2);
      if (std::abs(x) < 1) z -= depth * std::pow(std::cos(0.5 * M_PI * x), 2);
    }
    c.points.emplace_back(std::cos(t), std::sin(t), z);
  }
  c.reach.assign(c.points.size(), 0.05);
  return c;
}

void BM_ClearanceGrid(benchmark::State& state) {
  const std::vector<skin::ClearanceCurve> curves{dentedHelix(static_cast<int>(state.range(0)))};
  skin::ClearanceStats stats;
  std::size_t contacts = 0;
  for (auto _ : state) {
    const std::vector<skin::Contact> c = skin::findContacts(curves, &stats);
    contacts = c.size();
    benchmark::DoNotOptimize(c.data());
  }
  state.counters["segmentPairsTested"] = static_cast<double>(stats.segmentPairsTested);
  state.counters["contacts"] = static_cast<double>(contacts);
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

// Closest points of two segments p + t dp, q + s dq (t, s in [0, 1]): Ericson's clamped
// solution (Real-Time Collision Detection, 5.1.9). Returns the squared distance.
double segmentDistance2(const Vec3& p, const Vec3& dp, const Vec3& q, const Vec3& dq, double& t,
                        double& s) {
  const Vec3 r = p - q;
  const double a = dp.squaredNorm(), e = dq.squaredNorm(), f = dq.dot(r), c = dp.dot(r);
  const double b = dp.dot(dq), denom = a * e - b * b;
  t = denom > 1e-12 * a * e ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
  s = e > 0 ? (b * t + f) / e : 0;
  if (s < 0) {
    s = 0, t = std::clamp(-c / a, 0.0, 1.0);
  } else if (s > 1) {
    s = 1, t = std::clamp((b - c) / a, 0.0, 1.0);
  }
  return (r + t * dp - s * dq).squaredNorm();
}

// Every segment pair i < j: closest points, reach and arc length there, the neighbour rule;
// contacting pairs merged when |i - i'| <= 1 and |j - j'| <= 1.
std::size_t allPairs(const skin::ClearanceCurve& c, std::uint64_t& tested) {
  const int n = static_cast<int>(c.points.size()) - 1;
  std::vector<double> s(n + 1, 0);
  for (int i = 0; i < n; ++i)
    s[i + 1] = s[i] + (c.points[i + 1] - c.points[i]).norm();
  std::vector<std::pair<int, int>> hits;
  tested = 0;
  for (int i = 0; i < n; ++i) {
    const Vec3 p = c.points[i], dp = c.points[i + 1] - p;
    for (int j = i + 1; j < n; ++j) {
      const Vec3 q = c.points[j], dq = c.points[j + 1] - q;
      double t, u;
      const double d2 = segmentDistance2(p, dp, q, dq, t, u);
      ++tested;
      const double R = c.reach[i] + t * (c.reach[i + 1] - c.reach[i]) + c.reach[j] +
                       u * (c.reach[j + 1] - c.reach[j]);
      if (d2 >= R * R) continue;
      const double sep = (s[j] + u * (s[j + 1] - s[j])) - (s[i] + t * (s[i + 1] - s[i]));
      if (sep > 0.5 * M_PI * R) hits.emplace_back(i, j);
    }
  }
  std::vector<int> comp(hits.size(), -1);
  std::size_t count = 0;
  for (std::size_t k = 0; k < hits.size(); ++k) {
    if (comp[k] >= 0) continue;
    std::vector<std::size_t> stack{k};
    comp[k] = static_cast<int>(count);
    while (!stack.empty()) {
      const auto [i, j] = hits[stack.back()];
      stack.pop_back();
      for (std::size_t m = 0; m < hits.size(); ++m)
        if (comp[m] < 0 && std::abs(hits[m].first - i) <= 1 && std::abs(hits[m].second - j) <= 1)
          comp[m] = static_cast<int>(count), stack.push_back(m);
    }
    ++count;
  }
  return count;
}

void BM_ClearanceAllPairs(benchmark::State& state) {
  const skin::ClearanceCurve curve = dentedHelix(static_cast<int>(state.range(0)));
  std::uint64_t tested = 0;
  std::size_t contacts = 0;
  for (auto _ : state) {
    contacts = allPairs(curve, tested);
    benchmark::DoNotOptimize(contacts);
  }
  state.counters["segmentPairsTested"] = static_cast<double>(tested);
  state.counters["contacts"] = static_cast<double>(contacts);
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

}  // namespace

BENCHMARK(BM_ClearanceGrid)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ClearanceAllPairs)->Arg(10000)->Unit(benchmark::kMillisecond);
