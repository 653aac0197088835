// Whole processes against their peers' whole processes (docs/performance.md): what a user waits
// for, start-up, reading, writing and exit included. Every iteration runs skelmorph's command and
// then the peer's on the same input, each timed from spawn to exit; the counters are the
// medians over the iterations (skelmorph_s, peer_s), the median of the per-iteration ratios
// (ratio = skelmorph / peer: below 1 skelmorph is faster) and the largest resident set of
// each (peak_MB, peer_peak_MB, from wait4). `make bench-peers` prints them as one table.
//
// Peers: bench/peer_union.cpp (OpenVDB's ParticlesToLevelSet union of spheres, then
// volumeToMesh and a plain OBJ) for convolve; bench/peer_vtk_tube.py (VTK's vtkTubeFilter,
// vtkTriangleFilter and vtkPLYWriter / vtkOBJWriter, Debian's python3-vtk9) for tube, skipped
// when VTK is not installed.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <tbb/global_control.h>

#include "skelmorph/scene/evaluate.h"
#include "skelmorph/scene/run.h"
#include "skelmorph/scene/scene.h"

extern char** environ;

namespace {

namespace fs = std::filesystem;
namespace scene = skelmorph::scene;

struct Run {
  double seconds = 0;
  double cpuSeconds = 0;  // user + system, every thread
  double peakMB = 0;
};

// Runs argv to its exit, stdout and stderr to /dev/null; aborts the benchmark on failure.
Run runProcess(benchmark::State& state, const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const std::string& a : argv)
    args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  const auto start = std::chrono::steady_clock::now();
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  Run r;
  if (spawned != 0) {
    state.SkipWithError(("cannot start " + argv[0]).c_str());
    return r;
  }
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.peakMB = usage.ru_maxrss / 1024.0;
  r.cpuSeconds = usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
                 1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    state.SkipWithError((argv[0] + " " + argv[1] + " failed").c_str());
  return r;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? 0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

// A scratch folder for the inputs and outputs, removed at exit.
const fs::path& scratch() {
  static const struct Dir {
    fs::path path;
    Dir() {
      path = fs::temp_directory_path() / ("skelmorph_bench_process." + std::to_string(getpid()));
      fs::create_directories(path);
    }
    ~Dir() {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  } dir;
  return dir.path;
}

// The helix of docs/performance.md: (0.4 cos 6s, 0.4 sin 6s, s) with `segments` segments.
std::string helixFile(const std::string& name, int segments, double turnsScale = 1) {
  const fs::path p = scratch() / name;
  if (!fs::exists(p)) {
    std::ofstream out(p);
    out.precision(17);
    for (int k = 0; k <= segments; ++k) {
      const double s = double(k) / segments;
      out << 0.4 * std::cos(6 * turnsScale * s) << " " << 0.4 * std::sin(6 * turnsScale * s) << " "
          << s * turnsScale << "\n";
    }
  }
  return p.string();
}

// Both commands once an iteration, alternating; the medians and the ratio as counters.
void pair(benchmark::State& state, const std::vector<std::string>& ours,
          const std::vector<std::string>& peer) {
  std::vector<double> a, b, ratio;
  double peakA = 0, peakB = 0;
  for (auto _ : state) {
    // Each process starts on a clean disk, untimed: without it skelmorph's fsync (its atomic
    // write) also waits for the peer's file written just before and never synced (ext4
    // commits a journal with every file's pending data), a cost a user running one command
    // does not see.
    sync();
    const Run x = runProcess(state, ours);
    sync();
    const Run y = runProcess(state, peer);
    if (x.seconds == 0 || y.seconds == 0) break;
    a.push_back(x.seconds);
    b.push_back(y.seconds);
    ratio.push_back(x.seconds / y.seconds);
    peakA = std::max(peakA, x.peakMB);
    peakB = std::max(peakB, y.peakMB);
    state.SetIterationTime(x.seconds);
  }
  state.counters["skelmorph_s"] = median(a);
  state.counters["peer_s"] = median(b);
  state.counters["ratio"] = median(ratio);
  state.counters["peak_MB"] = peakA;
  state.counters["peer_peak_MB"] = peakB;
}

// Args: voxel size in 1/10000 (20 = 0.002); 1 to also write a mesh.
void BM_ProcessConvolve(benchmark::State& state) {
  const std::string curve = helixFile("helix200.xyz", 200);
  const std::string h = std::to_string(state.range(0) * 1e-4);
  const std::string vdb = (scratch() / "s.vdb").string(), pvdb = (scratch() / "p.vdb").string();
  std::vector<std::string> ours{SKELMORPH_BIN, "convolve", curve, "--radius", "0.05",
                                "--voxel",     h,          "-o",  vdb};
  std::vector<std::string> peer{PEER_UNION_BIN, curve, "0.05", h, pvdb};
  if (state.range(1)) {
    ours.insert(ours.end(), {"--mesh", (scratch() / "s.obj").string()});
    peer.push_back((scratch() / "p.obj").string());
  }
  pair(state, ours, peer);
}

// Arg: 0 binary PLY, 1 OBJ. A 1e5-point helix, 32 sides, flat caps.
void BM_ProcessTube(benchmark::State& state) {
  const std::string curve = helixFile("helix1e5.xyz", 99999, 10);
  const char* ext = state.range(0) ? ".obj" : ".ply";
  if (std::system("/usr/bin/python3 -c \"from vtkmodules.vtkFiltersCore import vtkTubeFilter\" "
                  ">/dev/null 2>&1") != 0) {
    state.SkipWithError("VTK's Python module is not installed (Debian: python3-vtk9)");
    for (auto _ : state)
      break;
    return;
  }
  pair(state,
       {SKELMORPH_BIN, "tube", curve, "--radius", "0.01", "--sides", "32", "--caps", "flat", "-o",
        (scratch() / (std::string("s") + ext)).string()},
       {"/usr/bin/python3", PEER_VTK_TUBE, curve, "0.01", "32",
        (scratch() / (std::string("p") + ext)).string()});
}

// `skelmorph run` of the demo (Arg 0) and of scenes/creature.toml (Arg 1) on one thread, as a
// process (peak memory from wait4), against the same frames computed in this process by
// scene::evaluateFrame on one thread: the kernels (blend, sweep, field, meshing) and what
// holds their results in memory, no file. kernels_s is their sum over the frames, run_s the
// process's median, outside_share = 1 - kernels_s / run_s: what a run spends outside the
// kernels (start-up, the velocity grids, encoding and writing the files, records, caches).
// On a machine of two cores or more the run writes a frame's files on a writer thread while
// its compute thread goes on (scene/run.cpp): cpu_s, the process's user and system time
// (median), and outside_cpu_share = 1 - kernels_s / cpu_s say what that overlap hides.
void BM_ProcessRun(benchmark::State& state) {
  const bool creature = state.range(0) != 0;
  const std::string path = std::string(SKELMORPH_SOURCE_DIR) + "/scenes/creature.toml";
  const scene::Scene s =
      creature ? scene::load(path) : scene::parse(scene::demoScene(), "demo", ".");
  std::vector<double> passes;  // the kernels' time over all frames: the median of 3 passes
  {
    const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    const scene::PreparedScene prepared = scene::prepare(s);
    for (int pass = 0; pass < 3; ++pass) {
      const auto start = std::chrono::steady_clock::now();
      for (int f = s.first; f <= s.last; ++f)
        benchmark::DoNotOptimize(scene::evaluateFrame(prepared, f).curves.size());
      passes.push_back(
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
  }
  const double kernels = median(passes);
  std::vector<std::string> argv{SKELMORPH_BIN, "run"};
  if (creature) argv.push_back(path);
  const std::string out = (scratch() / (creature ? "run_creature" : "run_demo")).string();
  argv.insert(argv.end(), {"--out", out, "--threads", "1", "--quiet"});
  std::vector<double> seconds, cpu;
  double peak = 0;
  for (auto _ : state) {
    std::error_code ec;
    fs::remove_all(out, ec);
    const Run r = runProcess(state, argv);
    if (r.seconds == 0) break;
    seconds.push_back(r.seconds);
    cpu.push_back(r.cpuSeconds);
    peak = std::max(peak, r.peakMB);
    state.SetIterationTime(r.seconds);
  }
  const double run = median(seconds);
  state.counters["run_s"] = run;
  state.counters["kernels_s"] = kernels;
  state.counters["outside_share"] = run > 0 ? 1 - kernels / run : 0;
  const double cpuRun = median(cpu);
  state.counters["cpu_s"] = cpuRun;
  state.counters["outside_cpu_share"] = cpuRun > 0 ? 1 - kernels / cpuRun : 0;
  state.counters["peak_MB"] = peak;
  state.counters["frames"] = double(s.last - s.first + 1);
}

// Start-up and exit alone: `skelmorph --help` against the union program's `--version` (a
// program that links OpenVDB and exits). Both load libopenvdb, whose 69k symbol relocations
// Debian's build binds at load (BIND_NOW): most of either figure.
void BM_ProcessStartup(benchmark::State& state) {
  pair(state, {SKELMORPH_BIN, "--help"}, {PEER_UNION_BIN, "--version"});
}

}  // namespace

BENCHMARK(BM_ProcessRun)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseManualTime()
    ->Iterations(3);
BENCHMARK(BM_ProcessStartup)->Unit(benchmark::kMillisecond)->UseManualTime()->Iterations(20);
BENCHMARK(BM_ProcessConvolve)
    ->ArgsProduct({{20, 10}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseManualTime()
    ->Iterations(5);
BENCHMARK(BM_ProcessTube)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseManualTime()
    ->Iterations(5);
