// Convolution surfaces: BM_Convolve samples the field sparsely (leaf walk), rebuilds the
// level set, makes the fog volume and meshes it; BM_ConvolveDense evaluates the same field
// at every voxel of the bounding box and meshes that. A 200-vertex open trefoil, radius 3
// percent of its extent, voxel size 1/256 of its extent, all cores.
#include <benchmark/benchmark.h>

#include <cmath>

#include "skin/convolution.h"

namespace {

struct Setup {
  std::vector<skin::ConvolutionCurve> curves;
  skin::ConvolutionOptions options;
  double extent = 0;
};

Setup trefoil() {
  Setup s;
  std::vector<skin::Vec3> p;
  for (int k = 0; k < 200; ++k) {
    const double t = 1.8 * M_PI * k / 199;
    p.push_back(skin::Vec3(std::sin(t) + 2 * std::sin(2 * t), std::cos(t) - 2 * std::cos(2 * t),
                           -std::sin(3 * t)));
  }
  skin::Vec3 lo = p[0], hi = p[0];
  for (const auto& q : p) lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  s.extent = (hi - lo).maxCoeff();
  s.curves.push_back({p, morph::ScalarField::constant(0.03 * s.extent), 1.0});
  s.options.voxelSize = s.extent / 256;
  return s;
}

void BM_Convolve(benchmark::State& state) {
  const Setup s = trefoil();
  std::size_t triangles = 0, voxels = 0;
  for (auto _ : state) {
    const skin::ConvolutionGrids g = skin::convolve(s.curves, s.options);
    const skin::Mesh m = skin::meshLevelSet(*g.surface);
    triangles = m.triangleCount();
    voxels = g.surface->activeVoxelCount();
  }
  state.counters["triangles"] = double(triangles);
  state.counters["active_voxels"] = double(voxels);
}

void BM_ConvolveDense(benchmark::State& state) {
  const Setup s = trefoil();
  const double iso = skin::ConvolutionField(s.curves, s.options.lambda).isoValue();
  std::size_t triangles = 0, voxels = 0;
  for (auto _ : state) {
    const openvdb::FloatGrid::Ptr f = skin::convolveDense(s.curves, s.options);
    const skin::Mesh m = skin::meshLevelSet(*f, 0.0, iso);
    triangles = m.triangleCount();
    voxels = f->activeVoxelCount();
  }
  state.counters["triangles"] = double(triangles);
  state.counters["voxels"] = double(voxels);
}

}  // namespace

BENCHMARK(BM_Convolve)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ConvolveDense)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
