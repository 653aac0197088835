// Blend shapes (morph::Mixer, docs/blend-shapes.md) against the two-key blend they generalise:
// K keys of N points mixed by weights, and in the same benchmark the paper's two-key blend
// (morph::Blender) of the first two keys at the same N, timed over as many evaluations.
// Counters: blend_ms (the two-key evaluation), ratio (mix over blend) and bound ((K + 1) / 2,
// the target of docs/blend-shapes.md "Speed": each extra key adds at most half a two-key blend's
// work). Run: build/bench/skelmorph_bench --benchmark_filter=Mix
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <vector>

#include "skelmorph/morph/blend.h"
#include "skelmorph/morph/mix.h"
#include "skelmorph/morph/shapes.h"

using namespace skelmorph;

namespace {

// K different keys of n points: helices and spirals of various turns.
std::vector<morph::Key> mixKeys(int K, int n) {
  std::vector<morph::Key> keys;
  for (int k = 0; k < K; ++k)
    keys.push_back({k % 2 ? morph::spiralCurve(3.0 + k, 0.5, 20.0, n / (80.0 + 10 * k), n)
                          : morph::helixCurve(1.0 + 0.2 * k, 0.5, n / (50.0 + 10 * k), n),
                    {}});
  return keys;
}

// Args: K, method (0 Q, 1 A), N, masked (0: constant weights; 1: the scene's relative form,
// key 0 the base and each target's weight a field along the curve, 0 at the root rising
// linearly to its weight at mid-length, so that the fields are sampled at every edge and joint).
void BM_Mix(benchmark::State& state) {
  const int K = int(state.range(0)), n = int(state.range(2));
  const bool masked = state.range(3) != 0;
  morph::BlendOptions options;
  options.method = state.range(1) ? morph::Method::A : morph::Method::Q;
  const std::vector<morph::Key> keys = mixKeys(K, n);
  const morph::Mixer mixer(keys, options);
  const morph::Blender blender(keys[0], keys[1], options);
  std::vector<double> w(K, 0.8 / (K - 1));
  w[0] = 0.2;
  std::vector<morph::ScalarField> targets;
  for (int k = 1; k < K; ++k)
    targets.push_back({{0.0, 0.5, 1.0}, {0.0, w[k], w[k]}, morph::ScalarField::Interp::Linear});
  auto evaluate = [&](morph::Curve& out) {
    if (masked)
      mixer.evaluateRelative(targets, out);
    else
      mixer.evaluate(w, out);
  };
  morph::Curve out;
  evaluate(out);
  double mixSeconds = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    evaluate(out);
    benchmark::DoNotOptimize(out.points.data());
    benchmark::ClobberMemory();
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    mixSeconds += s;
    state.SetIterationTime(s);
  }
  // The two-key blend, as many evaluations, after the mix (same memory, warm).
  double t = 0, blendSeconds = 0;
  for (benchmark::IterationCount i = 0; i < state.iterations(); ++i) {
    t = std::fmod(t + 0.618034, 1.0);
    const auto start = std::chrono::steady_clock::now();
    blender.evaluate(t, out);
    benchmark::DoNotOptimize(out.points.data());
    benchmark::ClobberMemory();
    blendSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  const double iterations = double(state.iterations());
  state.counters["blend_ms"] = 1e3 * blendSeconds / iterations;
  state.counters["ratio"] = mixSeconds / blendSeconds;
  state.counters["bound"] = 0.5 * (K + 1);
  state.SetItemsProcessed(state.iterations() * n);
}

}  // namespace

BENCHMARK(BM_Mix)
    ->ArgsProduct({{2, 3, 4, 6}, {0, 1}, {1000000}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseManualTime();
