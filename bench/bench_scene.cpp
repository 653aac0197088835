// Scenes frame by frame. BM_DemoFrame writes one frame of the paper's figure 5
// (curve, round-capped tube, convolution surface at a voxel of 1/256 of the extent with its
// .vdb and mesh) into a temporary folder, all cores.
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "skelmorph/scene/edit.h"
#include "skelmorph/scene/evaluate.h"
#include "skelmorph/scene/outputs.h"
#include "skelmorph/scene/preview.h"
#include "skelmorph/scene/run.h"
#include "skelmorph/skin/tube.h"
#include "skelmorph/vdb/convolution.h"

using namespace skelmorph;

namespace {

void BM_DemoFrame(benchmark::State& state) {
  scene::Scene s = scene::parse(scene::demoScene(), "demo", ".");
  s.convolutions[0].options.voxelSize = 6.0 / 256;  // the demo's extent is 6
  const scene::Timelines timelines = scene::buildTimelines(s);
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

namespace {

// A 640x360 preview of the demo's middle frame at one sample per pixel: the tube mesh and
// the convolution level set, ray cast (BVH and LevelSetRayIntersector), all cores.
void BM_Preview(benchmark::State& state) {
  scene::Scene s = scene::parse(scene::demoScene(), "demo", ".");
  s.preview.enabled = true;
  s.preview.render.samples = static_cast<int>(state.range(0));
  const scene::Timelines timelines = scene::buildTimelines(s);
  const preview::Camera camera = scene::previewCamera(s, timelines);
  preview::Renderer r;
  // Skins built once: the benchmark measures the rendering.
  const auto curves = scene::evaluate(s, timelines, 24);
  r.addMesh(skin::buildTube(curves[0], s.tubes[0].options));
  r.addLevelSet(
      vdb::convolve(scene::convolutionCurves(s.convolutions[0], curves), s.convolutions[0].options)
          .surface);
  for (auto _ : state) {
    const preview::Image img = r.render(camera, s.preview.render);
    benchmark::DoNotOptimize(img.rgba.data());
  }
}

}  // namespace

BENCHMARK(BM_Preview)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond)->UseRealTime();

namespace {

// scenes/blend_shapes.toml (a tentacle of 64 points, its key and three shapes mixed by
// animated sliders, a 24-sided tube): every skeleton's curve at a frame (scene::evaluate, as
// the budget, the self-intersection check and the velocity grids call it), and a frame in
// memory (scene::evaluateFrame: the curve and its tube), one thread, cycling the 48 frames.
// The shapes' mixer is built once, with the timelines (scene::Timelines), not per evaluation.
void BM_BlendShapesCurves(benchmark::State& state) {
  const scene::Scene s = scene::load(SKELMORPH_SOURCE_DIR "/scenes/blend_shapes.toml");
  const auto timelines = scene::buildTimelines(s);
  int frame = s.first;
  for (auto _ : state) {
    benchmark::DoNotOptimize(scene::evaluate(s, timelines, frame)[0].points.data());
    frame = frame == s.last ? s.first : frame + 1;
  }
}

void BM_BlendShapesFrame(benchmark::State& state) {
  const scene::PreparedScene p =
      scene::prepare(scene::load(SKELMORPH_SOURCE_DIR "/scenes/blend_shapes.toml"));
  int frame = p.scene.first;
  for (auto _ : state) {
    benchmark::DoNotOptimize(scene::evaluateFrame(p, frame).tubes.size());
    frame = frame == p.scene.last ? p.scene.first : frame + 1;
  }
}

}  // namespace

BENCHMARK(BM_BlendShapesCurves)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BlendShapesFrame)->Unit(benchmark::kMicrosecond);

namespace {

// A live key's edit (the add-on's live keys, docs/dcc.md): a scene of two keys of range(0)
// points each (a segment and a helix, samples = range(0), frames 1-20), prepared; each
// iteration moves key 0's middle point and makes the prepared scene of the edit
// (scene::withKeyPoints + scene::reprepare: that skeleton encoded again, only the edited key
// resampled). The baseline, BM_KeyEditPrepareAgain: the same edit prepared from nothing
// (scene::prepare), as without reprepare.
scene::Scene twoKeyScene(int n) {
  std::vector<morph::Vec3> a(n), b(n);
  for (int i = 0; i < n; ++i) {
    const double t = double(i) / (n - 1);
    a[i] = morph::Vec3(4 * t, 0, 0);
    b[i] = morph::Vec3(std::cos(12 * t), std::sin(12 * t), 4 * t);
  }
  scene::Scene s = scene::parse(
      "version = 1\n[timeline]\nframes = [1, 20]\n[[skeleton]]\nname = \"s\"\nsamples = " +
          std::to_string(n) +
          "\n  [[skeleton.key]]\n  frame = 1\n  line = { from = [0, 0, 0], to = [4, 0, 0] }\n"
          "  [[skeleton.key]]\n  frame = 20\n  line = { from = [0, 0, 0], to = [4, 0, 0] }\n",
      "<bench>", ".");
  s = scene::withKeyPoints(s, 0, 0, a);
  return scene::withKeyPoints(s, 0, 1, b);
}

template <bool kReprepare>
void keyEdit(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const scene::Scene s = twoKeyScene(n);
  const scene::PreparedScene p = scene::prepare(s);
  std::vector<morph::Vec3> moved = s.skeletons[0].keys[0].points;
  int i = 0;
  for (auto _ : state) {
    moved[n / 2].y() = 0.01 * (i++ % 7 + 1);
    const scene::Scene e = scene::withKeyPoints(s, 0, 0, moved);
    const scene::PreparedScene q = kReprepare ? scene::reprepare(p, e, 0) : scene::prepare(e);
    benchmark::DoNotOptimize(&q.timelines.timeline(0));
  }
}

void BM_KeyEdit(benchmark::State& state) {
  keyEdit<true>(state);
}

void BM_KeyEditPrepareAgain(benchmark::State& state) {
  keyEdit<false>(state);
}

}  // namespace

BENCHMARK(BM_KeyEdit)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_KeyEditPrepareAgain)
    ->Arg(1000)
    ->Arg(10000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
