// Axial deformation (skin::AxialBinding, docs/deform.md): a 1e6-vertex bar (1000 rings of 1000
// vertices, radius 0.3, length 20) bound to a straight rest of 4096 points and deformed onto a
// helix-like curve of 4096 points with frames (as a blend hands them).
//  - BM_AxialDeform/normals: one frame (pose + deform, all threads), timed beside a memcpy of
//    the bytes the deform reads and writes, in the same iteration: the counter vsMemcpy is the
//    ratio of their times (the target: within 4);
//  - BM_ShuffledAxialDeform/normals: the same with the vertices in a random order, so that no
//    run of consecutive vertices lies on one edge (the kernel's slow path: docs/deform.md);
//  - BM_AxialBind: binding the mesh (the tree of the edges and a search a vertex).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

#include "skelmorph/morph/frames.h"
#include "skelmorph/skin/axial.h"

using namespace skelmorph;

namespace {

using morph::Vec3;

constexpr int kPoints = 4096, kRings = 1000, kSides = 1000;
constexpr double kLength = 20, kRadius = 0.3;

struct Scene {
  std::vector<Vec3> vertices, normals;
  morph::Curve rest, target;
};

const Scene& scene() {
  static const Scene s = [] {
    Scene c;
    for (int k = 0; k < kRings; ++k)
      for (int j = 0; j < kSides; ++j) {
        const double a = 2 * M_PI * j / kSides;
        c.vertices.emplace_back(kLength * k / (kRings - 1), kRadius * std::cos(a),
                                kRadius * std::sin(a));
        c.normals.emplace_back(0, std::cos(a), std::sin(a));
      }
    for (int i = 0; i < kPoints; ++i) {
      const double t = kLength * i / (kPoints - 1);
      c.rest.points.emplace_back(t, 0, 0);
      c.target.points.emplace_back(0.8 * t, 1.5 * std::sin(0.6 * t), 1.5 * (1 - std::cos(0.6 * t)));
    }
    c.target.frames = morph::computeFrames(c.target.points, morph::FrameType::Rpaf);
    return c;
  }();
  return s;
}

// The scene's vertices and normals in a fixed random order (xorshift, Fisher-Yates).
const Scene& shuffled() {
  static const Scene s = [] {
    Scene c = scene();
    std::uint64_t x = 88172645463325252u;
    for (std::size_t i = c.vertices.size() - 1; i > 0; --i) {
      x ^= x << 13, x ^= x >> 7, x ^= x << 17;
      const std::size_t j = x % (i + 1);
      std::swap(c.vertices[i], c.vertices[j]);
      std::swap(c.normals[i], c.normals[j]);
    }
    return c;
  }();
  return s;
}

void deformAgainstMemcpy(benchmark::State& state, const Scene& s) {
  const bool withNormals = state.range(0) != 0;
  const skin::AxialBinding b(s.vertices, s.rest, {}, withNormals ? &s.normals : nullptr);
  const std::size_t V = s.vertices.size();
  std::vector<Vec3> out(V), normals(withNormals ? V : 0);
  skin::AxialPose pose;
  // Bytes deform reads (the binding: 40 a vertex, 24 more with normals) and writes (24, 48).
  const std::size_t read = V * (sizeof(skin::AxialBinding::Bound) + (withNormals ? 24 : 0));
  const std::size_t written = V * (withNormals ? 48 : 24);
  std::vector<char> src((read + written) / 2, 1), dst(src.size());
  double deformSeconds = 0, copySeconds = 0;
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    b.pose(s.target, pose);
    b.deform(pose, out.data(), withNormals ? normals.data() : nullptr);
    auto t1 = std::chrono::steady_clock::now();
    std::memcpy(dst.data(), src.data(), src.size());  // reads and writes (read + written) bytes
    benchmark::DoNotOptimize(dst.data());
    auto t2 = std::chrono::steady_clock::now();
    deformSeconds += std::chrono::duration<double>(t1 - t0).count();
    copySeconds += std::chrono::duration<double>(t2 - t1).count();
    state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["vsMemcpy"] = deformSeconds / copySeconds;
  state.counters["memcpyMs"] = 1e3 * copySeconds / static_cast<double>(state.iterations());
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(V));
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(read + written));
}

void BM_AxialDeform(benchmark::State& state) {
  deformAgainstMemcpy(state, scene());
}

void BM_ShuffledAxialDeform(benchmark::State& state) {
  deformAgainstMemcpy(state, shuffled());
}

void BM_AxialBind(benchmark::State& state) {
  const Scene& s = scene();
  for (auto _ : state) {
    const skin::AxialBinding b(s.vertices, s.rest, {}, &s.normals);
    benchmark::DoNotOptimize(b.summary().vertices);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(s.vertices.size()));
}

}  // namespace

BENCHMARK(BM_AxialDeform)
    ->ArgName("normals")
    ->Arg(0)
    ->Arg(1)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ShuffledAxialDeform)
    ->ArgName("normals")
    ->Arg(0)
    ->Arg(1)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AxialBind)->Unit(benchmark::kMillisecond)->Iterations(3);
