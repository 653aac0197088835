// Tube meshes: BM_Tube/N/M builds a tube of N rings by M sides (2 N M triangles) around a
// helix on one thread; BM_TubeToFile writes it as binary PLY.
#include <benchmark/benchmark.h>

#include <tbb/global_control.h>

#include "skelmorph/morph/frames.h"
#include "skelmorph/morph/shapes.h"
#include "skelmorph/skin/mesh_io.h"
#include "skelmorph/skin/tube.h"
#include "skelmorph/skin/tube_builder.h"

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

// A live tube's frame (the Blender add-on's TubeBuilder, docs/performance.md "Live in
// Blender"): the builder built again from a curve of range(0) points with range(1) sides,
// every core, its faces kept; BM_TubeBuilderPositions writes the positions alone
// (skin::TubeParts::Positions: the add-on's UV map "none" with Blender's normals).
void tubeBuilderFrame(benchmark::State& state, skin::TubeParts parts) {
  const morph::Curve c = helix(static_cast<int>(state.range(0)));
  skin::TubeBuilder builder(tubeOptions(state), parts);
  builder.build(c);  // the first frame: the faces
  for (auto _ : state) {
    builder.build(c);
    benchmark::DoNotOptimize(builder.mesh().positions.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0) * state.range(1));  // vertices
}

void BM_TubeBuilder(benchmark::State& state) {
  tubeBuilderFrame(state, skin::TubeParts::All);
}

void BM_TubeBuilderPositions(benchmark::State& state) {
  tubeBuilderFrame(state, skin::TubeParts::Positions);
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
BENCHMARK(BM_TubeBuilder)->Args({10000, 16})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_TubeBuilderPositions)->Args({10000, 16})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_TubeToFile)->Args({10000, 32})->Unit(benchmark::kMillisecond);
