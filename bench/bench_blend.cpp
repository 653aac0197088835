// Blend evaluation against the memory-bound floor: a plain per-vertex lerp of two point
// arrays; and the serial chain alone, the floor of any evaluation that multiplies the
// frames in the paper's order (how far below the blend the chain lets it go).
// Run: build/bench/skelmorph_bench --benchmark_filter='Blend|Lerp|Chain|Propagate'
#include <benchmark/benchmark.h>

#include <cmath>

#include "kernels.h"  // libmorph/src: the chain's own arithmetic
#include "skelmorph/morph/blend.h"
#include "skelmorph/morph/resample.h"
#include "skelmorph/morph/shapes.h"
#include "skelmorph/morph/timeline.h"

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

// The in-between of BM_BlendQ at t = 0.5 and its joints' rotations q_i = R_{i-1}^-1 R_i
// (q_0 unused): what the progressions hand the chain.
struct Joints {
  morph::Curve curve;
  std::vector<morph::Quat> q;
};
Joints jointsOf(int n) {
  Joints j{morph::Blender(helixKey(n), spiralKey(n), morph::BlendOptions{}).evaluate(0.5), {}};
  j.q.resize(n);
  for (int i = 1; i < n; ++i)
    j.q[i] = j.curve.frames[i - 1].conjugate() * j.curve.frames[i];
  return j;
}

// The propagation chain alone: R_i = R_{i-1} q_i with the kernels' own product and
// renormalisation every 16 steps, R_i stored, over the joints' rotations of a prepared
// in-between (no progressions, no points). Each product waits for the one before: its
// latency, not the memory, bounds this loop.
void BM_ChainFloor(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Joints j = jointsOf(n);
  const morph::Curve& c = j.curve;
  std::vector<morph::detail::Q4> q(n);
  for (int i = 1; i < n; ++i)
    q[i] = morph::detail::toQ4(j.q[i]);
  std::vector<morph::Quat> frames(n);
  for (auto _ : state) {
    morph::detail::Q4 R = morph::detail::toQ4(c.frames[0]);
    frames[0] = morph::detail::toQuat(R);
    for (int i = 1; i < n; ++i) {
      R = morph::detail::mul(R, q[i]);
      if ((i & 15) == 0) R = morph::detail::renormalize(R);
      frames[i] = morph::detail::toQuat(R);
    }
    benchmark::DoNotOptimize(frames.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * n);
}

// The chain with its tangents and points: detail::propagate as the blend runs it (method Q,
// no twist), over the same joints' rotations, edges of constant length. BM_BlendQ minus this
// is what the progressions cost.
void BM_PropagateFloor(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Joints j = jointsOf(n);
  const morph::Curve& c = j.curve;
  const std::vector<morph::Quat>& q = j.q;
  std::vector<morph::Quat> frames(n);
  std::vector<Vec3> points(n + 1);
  for (auto _ : state) {
    state.PauseTiming();
    frames = q;  // the progressions' output, which propagate reads and overwrites
    state.ResumeTiming();
    morph::detail::propagate<false, false>(
        static_cast<std::size_t>(n), morph::detail::toQ4(c.frames[0]), c.points[0], frames.data(),
        points.data(), [](std::size_t) { return 0.01; }, [](std::size_t) { return 0.0; });
    benchmark::DoNotOptimize(points.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * n);
}

}  // namespace

BENCHMARK(BM_ChainFloor)->RangeMultiplier(10)->Range(1000, 1000000)->Unit(benchmark::kMicrosecond);
// From 1e4: pausing the timer each iteration costs about what 1e3 vertices do.
BENCHMARK(BM_PropagateFloor)
    ->RangeMultiplier(10)
    ->Range(10000, 1000000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BlendQ)->RangeMultiplier(10)->Range(1000, 1000000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BlendA)->RangeMultiplier(10)->Range(1000, 1000000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_LerpBaseline)
    ->RangeMultiplier(10)
    ->Range(1000, 1000000)
    ->Unit(benchmark::kMicrosecond);

// Arc-length resampling of a key (what every edit of a key with `samples` pays), against the
// naive peer: equal steps along the polyline's own chords, no spline.
void BM_ResampleArcLength(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const std::vector<Vec3> key = helixKey(n).points;
  for (auto _ : state)
    benchmark::DoNotOptimize(morph::resampleArcLength(key, n).data());
  state.SetItemsProcessed(state.iterations() * n);
}

void BM_ResamplePolylineBaseline(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const std::vector<Vec3> key = helixKey(n).points;
  std::vector<Vec3> out(n);
  for (auto _ : state) {
    std::vector<double> s(key.size(), 0.0);
    for (std::size_t i = 1; i < key.size(); ++i)
      s[i] = s[i - 1] + (key[i] - key[i - 1]).norm();
    std::size_t e = 0;
    for (int k = 0; k < n; ++k) {
      const double target = s.back() * k / (n - 1);
      while (e + 2 < key.size() && s[e + 1] < target)
        ++e;
      const double f = (target - s[e]) / (s[e + 1] - s[e]);
      out[k] = (1 - f) * key[e] + f * key[e + 1];
    }
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * n);
}

// A two-key timeline built from its keys' points (a key edit's work in libmorph: both keys
// resampled and encoded, the segment prepared), the default options and samples = n.
void BM_TimelineBuild(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const std::vector<morph::Key> keys{{morph::lineCurve(Vec3(0, 0, 0), Vec3(4, 0, 0), n), {}},
                                     helixKey(n)};
  morph::TimelineOptions options;
  options.samples = n;
  for (auto _ : state) {
    const morph::Timeline timeline(keys, {1.0, 40.0}, options);
    benchmark::DoNotOptimize(&timeline);
  }
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_ResampleArcLength)
    ->Arg(1000)
    ->Arg(10000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_ResamplePolylineBaseline)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TimelineBuild)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond)->UseRealTime();
