// Blend evaluation against the memory-bound floor: a plain per-vertex lerp of two point
// arrays. Run: build/bench/skelmorph_bench --benchmark_filter='Blend|Lerp'
#include <benchmark/benchmark.h>

#include <cmath>

#include "skelmorph/morph/blend.h"
#include "skelmorph/morph/shapes.h"

using namespace skelmorph;

namespace {

using morph::Vec3;

morph::Key helixKey(int n) {
  return {morph::helixCurve(1.0, 0.5, n / 50.0, n), {}};
}
morph::Key spiralKey(int n) {
  return {morph::spiralCurve(3.0, 0.5, 20.0, n / 80.0, n), {}};
}

void blendBench(benchmark::State& state, morph::Method method) {
  const int n = static_cast<int>(state.range(0));
  morph::BlendOptions options;
  options.method = method;
  const morph::Blender blender(helixKey(n), spiralKey(n), options);
  morph::Curve out = blender.evaluate(0.0);
  double t = 0.0;
  for (auto _ : state) {
    t = std::fmod(t + 0.618034, 1.0);
    blender.evaluate(t, out);
    benchmark::DoNotOptimize(out.points.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * n);
}

void BM_BlendQ(benchmark::State& state) {
  blendBench(state, morph::Method::Q);
}
void BM_BlendA(benchmark::State& state) {
  blendBench(state, morph::Method::A);
}

// The naive floor: P_t,i = (1 - t) P_0,i + t P_1,i, no frames.
void BM_LerpBaseline(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const std::vector<Vec3> a = helixKey(n).points, b = spiralKey(n).points;
  std::vector<Vec3> out(n);
  double t = 0.0;
  for (auto _ : state) {
    t = std::fmod(t + 0.618034, 1.0);
    for (int i = 0; i < n; ++i)
      out[i] = (1 - t) * a[i] + t * b[i];
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * n);
}

}  // namespace

BENCHMARK(BM_BlendQ)->RangeMultiplier(10)->Range(1000, 1000000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BlendA)->RangeMultiplier(10)->Range(1000, 1000000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_LerpBaseline)
    ->RangeMultiplier(10)
    ->Range(1000, 1000000)
    ->Unit(benchmark::kMicrosecond);
