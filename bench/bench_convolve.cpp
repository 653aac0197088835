// Convolution surfaces: BM_Convolve samples the field sparsely (leaf walk), rebuilds the
// level set, makes the fog volume and meshes it; BM_ConvolveDense evaluates the same field
// at every voxel of the bounding box and meshes that (naive, and with segment lists). A 200-vertex
// open trefoil, radius 3 percent of its extent, voxel size 1/256 of its extent, all cores.
#include <benchmark/benchmark.h>

#include <cmath>

#include "convolve_dense.h"
#include "vdb/convolution.h"

namespace {

struct Setup {
  std::vector<vdb::ConvolutionCurve> curves;
  vdb::ConvolutionOptions options;
  double extent = 0;
};

Setup trefoil(int resolution) {
  Setup s;
  std::vector<vdb::Vec3> p;
  for (int k = 0; k < 200; ++k) {
    const double t = 1.8 * M_PI * k / 199;
    p.push_back(vdb::Vec3(std::sin(t) + 2 * std::sin(2 * t), std::cos(t) - 2 * std::cos(2 * t),
                           -std::sin(3 * t)));
  }
  vdb::Vec3 lo = p[0], hi = p[0];
  for (const auto& q : p)
    lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  s.extent = (hi - lo).maxCoeff();
  s.curves.push_back({p, morph::ScalarField::constant(0.03 * s.extent), 1.0});
  s.options.voxelSize = s.extent / resolution;
  return s;
}

void BM_Convolve(benchmark::State& state) {
  const Setup s = trefoil(static_cast<int>(state.range(0)));
  std::size_t triangles = 0, voxels = 0;
  for (auto _ : state) {
    const vdb::ConvolutionGrids g = vdb::convolve(s.curves, s.options);
    const vdb::Mesh m = vdb::meshLevelSet(*g.surface);
    triangles = m.triangleCount();
    voxels = g.surface->activeVoxelCount();
  }
  state.counters["triangles"] = double(triangles);
  state.counters["active_voxels"] = double(voxels);
}

void BM_ConvolveDense(benchmark::State& state) {
  const bool indexed = state.range(0) != 0;
  const Setup s = trefoil(static_cast<int>(state.range(1)));
  const double iso = vdb::ConvolutionField(s.curves, s.options.lambda).isoValue();
  std::size_t triangles = 0, voxels = 0;
  for (auto _ : state) {
    const openvdb::FloatGrid::Ptr f = bench::convolveDense(s.curves, s.options, indexed);
    const vdb::Mesh m = vdb::meshLevelSet(*f, 0.0, iso);
    triangles = m.triangleCount();
    voxels = f->activeVoxelCount();
  }
  state.counters["triangles"] = double(triangles);
  state.counters["voxels"] = double(voxels);
}

}  // namespace

// Arg: the extent over the voxel size.
BENCHMARK(BM_Convolve)->Arg(256)->Arg(512)->Unit(benchmark::kMillisecond)->UseRealTime();
// Args: 0 every voxel evaluates the whole field (naive), 1 with the sparse path's per-block
// segment lists; the extent over the voxel size.
BENCHMARK(BM_ConvolveDense)
    ->Args({0, 256})
    ->Args({1, 256})
    ->Args({1, 512})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);
