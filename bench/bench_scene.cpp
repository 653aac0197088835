// The whole demo scene, frame by frame: BM_DemoFrame writes one frame of the paper's figure 5
// (curve, round-capped tube, convolution surface at a voxel of 1/256 of the extent with its
// .vdb and mesh) into a temporary folder, all cores.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "scene.h"

namespace {

void BM_DemoFrame(benchmark::State& state) {
  scene::Scene s = scene::parse(scene::demoScene(), "demo", ".");
  s.convolutions[0].options.voxelSize = 6.0 / 256;  // the demo's extent is 6
  const std::vector<morph::Timeline> timelines = scene::buildTimelines(s);
  const std::string dir =
      (std::filesystem::temp_directory_path() / "skelmorph_bench_demo").string();
  std::filesystem::create_directories(dir);
  int frame = s.first;
  std::size_t bytes = 0;
  for (auto _ : state) {
    bytes = scene::writeFrame(s, timelines, frame, dir, false).bytes;
    frame = frame == s.last ? s.first : frame + 1;
  }
  state.counters["bytes"] = double(bytes);
  std::filesystem::remove_all(dir);
}

}  // namespace

BENCHMARK(BM_DemoFrame)->Unit(benchmark::kMillisecond)->UseRealTime();
