// Tube meshes: BM_Tube/N/M builds a tube of N rings by M sides (2 N M triangles) around a
// helix on one thread; BM_TubeToFile writes it as binary PLY.
#include <benchmark/benchmark.h>

#include <tbb/global_control.h>

#include "skelmorph/morph/frames.h"
#include "skelmorph/morph/shapes.h"
#include "skelmorph/skin/mesh_io.h"
#include "skelmorph/skin/tube.h"

using namespace skelmorph;

namespace {

morph::Curve helix(int n) {
  std::vector<morph::Vec3> p = morph::helixCurve(1.0, 0.5, n / 50.0, n);
  return {p, morph::computeFrames(p, morph::FrameType::Rpaf)};
}

// A circle profile of range(1) sides, radius 0.05.
skin::TubeOptions tubeOptions(const benchmark::State& state) {
  skin::TubeOptions o;
  o.profile = skin::Profile::circle(static_cast<int>(state.range(1)));
  o.radius = morph::ScalarField::constant(0.05);
  return o;
}

void BM_Tube(benchmark::State& state) {
  const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const morph::Curve c = helix(static_cast<int>(state.range(0)));
  const skin::TubeOptions o = tubeOptions(state);
  skin::Mesh m = skin::buildTube(c, o);  // warm: the buffers exist, as after the first frame
  for (auto _ : state) {
    skin::buildTube(c, o, m);  // reused buffers, as frame after frame of an animation
    benchmark::DoNotOptimize(m.positions.data());
  }
  state.counters["triangles"] = static_cast<double>(2 * state.range(0) * state.range(1));
  state.SetItemsProcessed(state.iterations() * 2 * state.range(0) * state.range(1));
}

// The first frame: fresh buffers each time, page faults included.
void BM_TubeCold(benchmark::State& state) {
  const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const morph::Curve c = helix(static_cast<int>(state.range(0)));
  const skin::TubeOptions o = tubeOptions(state);
  for (auto _ : state) {
    skin::Mesh m = skin::buildTube(c, o);
    benchmark::DoNotOptimize(m.positions.data());
  }
  state.SetItemsProcessed(state.iterations() * 2 * state.range(0) * state.range(1));
}

void BM_TubeToFile(benchmark::State& state) {
  const morph::Curve c = helix(static_cast<int>(state.range(0)));
  const skin::TubeOptions o = tubeOptions(state);
  const skin::Mesh m = skin::buildTube(c, o);
  for (auto _ : state)
    skin::writeMesh("/tmp/skelmorph_bench_tube.ply", m);
  state.SetItemsProcessed(state.iterations() * 2 * state.range(0) * state.range(1));
}

}  // namespace

BENCHMARK(BM_Tube)
    ->Args({1000, 32})
    ->Args({10000, 32})
    ->Args({100000, 32})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TubeCold)->Args({100000, 32})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TubeToFile)->Args({10000, 32})->Unit(benchmark::kMillisecond);
