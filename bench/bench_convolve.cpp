// Convolution surfaces. BM_Convolve samples the field sparsely, builds the level set and the fog
// volume and meshes the level set, on a 200-vertex open trefoil (radius 3 percent of its extent,
// voxel 1/256 and 1/512 of it); BM_ConvolveDense evaluates the same field at every voxel of the
// bounding box and meshes that (naive, and with segment lists). BM_ConvolveHelix and its peer
// BM_ParticleUnion (OpenVDB's tools::ParticlesToLevelSet: a sphere of radius r every voxel along
// the curve) make the surface of the same helix at the same voxel size and mesh it the same way
// (vdb::meshLevelSet). All cores unless --benchmark_filter picks a /threads variant.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>

#include <openvdb/io/Stream.h>
#include <openvdb/tools/LevelSetUtil.h>
#include <openvdb/tools/ParticlesToLevelSet.h>
#include <tbb/global_control.h>

#include "convolve_dense.h"
#include "skelmorph/vdb/convolution.h"

using namespace skelmorph;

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

// The helix of docs/convolution.md "Accuracy": (0.4 cos 6s, 0.4 sin 6s, s), s in [0, 1], 200
// segments, r = 0.05.
constexpr double kHelixRadius = 0.05;
vdb::Vec3 helixPoint(double s) {
  return vdb::Vec3(0.4 * std::cos(6 * s), 0.4 * std::sin(6 * s), s);
}
std::vector<vdb::Vec3> helixPolyline() {
  std::vector<vdb::Vec3> p;
  for (int k = 0; k <= 200; ++k)
    p.push_back(helixPoint(k / 200.0));
  return p;
}

// Voxel size from the benchmark argument, in 1/10000 world units (80 -> 0.008).
double voxelOf(const benchmark::State& state) {
  return state.range(0) * 1e-4;
}

// Runs on state.range(1) threads (0: all).
std::unique_ptr<tbb::global_control> threadsOf(const benchmark::State& state) {
  if (state.range(1) <= 0) return nullptr;
  return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                               std::size_t(state.range(1)));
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

void BM_ConvolveHelix(benchmark::State& state) {
  const auto threads = threadsOf(state);
  const std::vector<vdb::ConvolutionCurve> curves{
      {helixPolyline(), morph::ScalarField::constant(kHelixRadius), 1.0}};
  vdb::ConvolutionOptions o;
  o.voxelSize = voxelOf(state);
  std::size_t triangles = 0, voxels = 0, evaluations = 0;
  for (auto _ : state) {
    const vdb::ConvolutionGrids g = vdb::convolve(curves, o);
    const vdb::Mesh m = vdb::meshLevelSet(*g.surface);
    triangles = m.triangleCount();
    voxels = g.surface->activeVoxelCount();
    evaluations = g.fieldEvaluations;
  }
  state.counters["triangles"] = double(triangles);
  state.counters["active_voxels"] = double(voxels);
  state.counters["field_evaluations"] = double(evaluations);
}

// The peer: spheres of radius r, one every voxel along the helix (by its parameter, whose speed
// is constant), rasterised by OpenVDB into a level set of the same half width, then meshed.
struct Spheres {
  using PosType = openvdb::Vec3R;
  std::vector<openvdb::Vec3R> centers;
  std::size_t size() const { return centers.size(); }
  void getPos(std::size_t n, openvdb::Vec3R& p) const { p = centers[n]; }
  void getPosRad(std::size_t n, openvdb::Vec3R& p, openvdb::Real& r) const {
    p = centers[n];
    r = kHelixRadius;
  }
};

void BM_ParticleUnion(benchmark::State& state) {
  const auto threads = threadsOf(state);
  const double h = voxelOf(state), length = std::sqrt(0.4 * 0.4 * 36 + 1);  // |P'| s in [0, 1]
  Spheres spheres;
  const int n = int(std::ceil(length / h));
  for (int k = 0; k <= n; ++k) {
    const vdb::Vec3 p = helixPoint(double(k) / n);
    spheres.centers.push_back(openvdb::Vec3R(p.x(), p.y(), p.z()));
  }
  openvdb::initialize();
  std::size_t triangles = 0, voxels = 0;
  for (auto _ : state) {
    openvdb::FloatGrid::Ptr grid = openvdb::createLevelSet<openvdb::FloatGrid>(h, 3.0);
    openvdb::tools::ParticlesToLevelSet<openvdb::FloatGrid> raster(*grid);
    raster.rasterizeSpheres(spheres, kHelixRadius);
    raster.finalize(true);
    const vdb::Mesh m = vdb::meshLevelSet(*grid);
    triangles = m.triangleCount();
    voxels = grid->activeVoxelCount();
  }
  state.counters["triangles"] = double(triangles);
  state.counters["active_voxels"] = double(voxels);
  state.counters["spheres"] = double(spheres.size());
}

// The .vdb encoding's compression (docs/performance.md): the helix's convolution grids (surface and
// density, as `skelmorph convolve` writes them) encoded in memory with io::Stream, as
// vdb::writeVdb does, and decoded again, per compression: 0 none, 1 the active mask only,
// 2 zip + active mask (OpenVDB's default for io::File), 3 Blosc + active mask (what Houdini
// writes, and skelmorph). Counters: MB written, encode_ms and decode_ms (medians are the
// benchmark's), so size against time reads from one run. Arg 0: voxel size in 1/10000.
void BM_VdbCompression(benchmark::State& state) {
  openvdb::initialize();
  const std::vector<vdb::ConvolutionCurve> curves{
      {helixPolyline(), morph::ScalarField::constant(kHelixRadius), 1.0}};
  vdb::ConvolutionOptions o;
  o.voxelSize = voxelOf(state);
  const vdb::ConvolutionGrids g = vdb::convolve(curves, o);
  const openvdb::GridPtrVec grids{g.surface, g.density};
  const uint32_t modes[] = {openvdb::io::COMPRESS_NONE, openvdb::io::COMPRESS_ACTIVE_MASK,
                            openvdb::io::COMPRESS_ZIP | openvdb::io::COMPRESS_ACTIVE_MASK,
                            openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK};
  const uint32_t mode = modes[state.range(1)];
  if ((mode & openvdb::io::COMPRESS_BLOSC) && !openvdb::io::Archive::hasBloscCompression()) {
    state.SkipWithError("this OpenVDB has no Blosc");
    return;
  }
  double encode = 0, decode = 0;
  std::size_t bytes = 0;
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    std::ostringstream os(std::ios::out | std::ios::binary);
    {
      openvdb::io::Stream stream(os);
      stream.setCompression(mode);
      stream.write(grids);
    }
    const std::string data = os.str();
    auto t1 = std::chrono::steady_clock::now();
    std::istringstream is(data, std::ios::in | std::ios::binary);
    openvdb::io::Stream in(is);
    const openvdb::GridPtrVecPtr back = in.getGrids();
    benchmark::DoNotOptimize(back->size());
    auto t2 = std::chrono::steady_clock::now();
    encode += std::chrono::duration<double>(t1 - t0).count();
    decode += std::chrono::duration<double>(t2 - t1).count();
    bytes = data.size();
  }
  const double n = double(state.iterations());
  state.counters["MB"] = bytes / 1e6;
  state.counters["encode_ms"] = 1e3 * encode / n;
  state.counters["decode_ms"] = 1e3 * decode / n;
  state.counters["active_voxels"] = double(g.surface->activeVoxelCount());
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
// Args: the voxel size in 1/10000 (80 = 0.008 ... 10 = 0.001); threads (0: all).
BENCHMARK(BM_ConvolveHelix)
    ->ArgsProduct({{80, 40, 20, 10}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_ParticleUnion)
    ->ArgsProduct({{80, 40, 20, 10}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
// Args: the voxel size in 1/10000; compression (0 none, 1 active mask, 2 zip, 3 Blosc).
BENCHMARK(BM_VdbCompression)
    ->ArgsProduct({{20, 10}, {0, 1, 2, 3}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
