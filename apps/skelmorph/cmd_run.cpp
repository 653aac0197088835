// skelmorph run [SCENE]: the frame sequence generator.
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <mutex>

#include <tbb/global_control.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include "app.h"
#include "io/atomic_file.h"
#include "io/error.h"
#include "scene/budget.h"
#include "scene/caches.h"
#include "scene/clearance.h"
#include "scene/evaluate.h"
#include "scene/outputs.h"
#include "scene/preview.h"
#include "scene/record.h"

namespace app {
namespace {

namespace fs = std::filesystem;

// Stops the frames of a run: on SIGINT or SIGTERM, or once a frame has failed.
class RunInterrupter final : public io::Interrupter {
 public:
  bool stopRequested() const override { return failed_ || interrupted(); }
  int signal() const override { return signalInterrupter()->signal(); }
  void fail() { failed_ = true; }

 private:
  std::atomic<bool> failed_{false};
};

// "12 of 48 frames complete (1-10, 13, 20)".
std::string describeComplete(std::vector<int> done, std::size_t total) {
  std::sort(done.begin(), done.end());
  std::string text =
      std::to_string(done.size()) + " of " + std::to_string(total) + " frames complete";
  if (done.empty()) return text;
  text += " (";
  for (std::size_t i = 0; i < done.size();) {
    std::size_t j = i;
    while (j + 1 < done.size() && done[j + 1] == done[j] + 1)
      ++j;
    text +=
        (i ? ", " : "") + std::to_string(done[i]) + (j > i ? "-" + std::to_string(done[j]) : "");
    i = j + 1;
  }
  return text + ")";
}

// The tightest memory limit of this process's cgroups, v2 (memory.max) and v1
// (memory.limit_in_bytes), in bytes; 0 when there is none. A limit on any ancestor of the
// process's cgroup applies too: SLURM puts a job's --mem on the job's cgroup and runs the
// task in a child of it.
double cgroupMemoryLimit() {
  double limit = 0;
  auto consider = [&](const std::string& file) {
    std::ifstream in(file);
    std::string text;
    if (!(in >> text) || text == "max") return;  // v2 "max": no limit
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (*end != '\0' || !(v > 0) || v >= 0x1p60) return;  // v1 "unlimited" is about 2^63
    if (limit == 0 || v < limit) limit = v;
  };
  // The files at the root (a container sees its own cgroup there) ...
  consider("/sys/fs/cgroup/memory.max");
  consider("/sys/fs/cgroup/memory/memory.limit_in_bytes");
  // ... and the process's own cgroup and its ancestors: lines "0::PATH" (v2) and
  // "ID:CONTROLLERS:PATH" with `memory` among the controllers (v1).
  std::ifstream self("/proc/self/cgroup");
  for (std::string line; std::getline(self, line);) {
    const std::size_t a = line.find(':'), b = a == std::string::npos ? a : line.find(':', a + 1);
    if (b == std::string::npos) continue;
    const std::string id = line.substr(0, a), controllers = line.substr(a + 1, b - a - 1);
    std::string root, file;
    if (id == "0" && controllers.empty()) {
      root = "/sys/fs/cgroup";
      file = "memory.max";
    } else if (("," + controllers + ",").find(",memory,") != std::string::npos) {
      root = "/sys/fs/cgroup/memory";
      file = "memory.limit_in_bytes";
    } else {
      continue;
    }
    fs::path p = fs::path(line.substr(b + 1)).lexically_normal();
    for (int depth = 0; depth < 64 && !p.empty() && p != p.root_path();
         ++depth, p = p.parent_path())
      consider(root + p.string() + "/" + file);
  }
  return limit;
}

// Bytes the frames in flight may take: a fraction of the memory available now, and no more
// than the cgroup's limit (a container or a SLURM job's --mem), cgroup v1 or v2.
double memoryBudget() {
  double available = 0;
  std::ifstream meminfo("/proc/meminfo");
  for (std::string key; meminfo >> key;) {
    double kb = 0;
    meminfo >> kb;
    if (key == "MemAvailable:") available = kb * 1024;
    meminfo.ignore(64, '\n');
  }
  const double limit = cgroupMemoryLimit();
  if (limit > 0) available = std::min(available > 0 ? available : limit, limit);
  if (!(available > 0)) available = 4.0 * (1 << 30);  // unknown: assume a small machine
  return 0.8 * available;
}

// Warns of every contact on the run's frames (at most 20 lines, then a count); throws
// InputError naming the first contact whose skeleton says self_intersection = "error" on ANY
// frame of the scene ([timeline] frames), whatever --frames or --chunk pick: every chunk of a
// farm run refuses alike, as "avoid" decides over the whole animation.
void reportSelfIntersections(const scene::Scene& s, const std::vector<morph::Timeline>& timelines,
                             const std::vector<int>& frames, bool quiet) {
  std::size_t shown = 0, errors = 0;
  std::string firstError;
  const bool anyError =
      std::any_of(s.skeletons.begin(), s.skeletons.end(), [](const scene::Skeleton& sk) {
        return sk.selfIntersection == scene::SelfIntersection::Error;
      });
  for (int f = anyError ? s.first : 0; anyError ? f <= s.last : f < int(frames.size()); ++f) {
    const int frame = anyError ? f : frames[f];
    const bool run = !anyError || std::binary_search(frames.begin(), frames.end(), frame);
    for (const scene::SkinContact& c :
         scene::frameContacts(s, scene::evaluate(s, timelines, frame), frame)) {
      if (c.policy == scene::SelfIntersection::Error) {
        if (errors++ == 0) firstError = scene::describe(c);
        continue;
      }
      if (run && !quiet && shown++ < 20)
        std::cerr << "skelmorph: warning: self-intersection: " << scene::describe(c) << "\n";
    }
  }
  if (!quiet && shown > 20)
    std::cerr << "skelmorph: warning: " << shown - 20 << " more self-intersection(s)\n";
  if (errors > 0)
    throw io::InputError(s.path + ": self-intersection: " + firstError +
                         (errors > 1 ? " (and " + std::to_string(errors - 1) + " more)" : "") +
                         "; the skeleton's self_intersection is \"error\" (decided over every "
                         "frame of the scene, whatever --frames or --chunk pick): nothing is "
                         "written");
}

// The frames a run writes: --frames (within the scene's range, checked before the list is
// made) or the scene's range, then the I-th of N contiguous chunks of them with --chunk I/N.
std::vector<int> selectFrames(const scene::Scene& s, const std::string& framesText, bool chunkGiven,
                              const std::string& chunkText) {
  FrameSpec spec{s.first, s.last, 1};
  if (!framesText.empty()) {
    spec = parseFrameSpec(framesText);
    if (spec.first < s.first || spec.last > s.last)
      throw io::InputError("--frames '" + framesText + "': frames " + std::to_string(spec.first) +
                           "-" + std::to_string(spec.last) + " are outside the scene's frames " +
                           std::to_string(s.first) + "-" + std::to_string(s.last) +
                           " ([timeline] frames of " + s.path + ")");
  }
  std::vector<int> frames = spec.frames();  // at most the scene's range (scene-format.md)
  if (!chunkGiven) return frames;
  const std::string usage = "--chunk '" + chunkText + "': expected I/N, 0 <= I < N";
  const std::size_t slash = chunkText.find('/');
  long long i = -1, n = 0;
  auto number = [](const std::string& t, long long& v) {
    // any digits (past 18, more than any frame count): a count past the frames gets "use at
    // most N chunks", not the usage
    if (t.empty() || t.find_first_not_of("0123456789") != std::string::npos) return false;
    v = t.size() > 18 ? std::numeric_limits<long long>::max() : std::stoll(t);
    return true;
  };
  if (slash == std::string::npos || !number(chunkText.substr(0, slash), i) ||
      !number(chunkText.substr(slash + 1), n) || n < 1 || i >= n)
    throw io::InputError(usage);
  const long long total = static_cast<long long>(frames.size());
  if (n > total)
    throw io::InputError("--chunk '" + chunkText + "': " + std::to_string(total) +
                         " frame(s) to split (" + s.path + "); use at most " +
                         std::to_string(total) + " chunks");
  // Chunk i: frames [i*total/n, (i+1)*total/n): contiguous, sizes differ by at most one,
  // and the chunks 0..n-1 together are every frame exactly once.
  const auto begin = frames.begin() + static_cast<std::ptrdiff_t>(i * total / n);
  const auto end = frames.begin() + static_cast<std::ptrdiff_t>((i + 1) * total / n);
  return {begin, end};
}

}  // namespace

void addRunCommand(CLI::App& root) {
  struct Args {
    std::string scene, frames, out, chunk;
    int threads = 0;
    double memory = 0;
    bool skipExisting = false, quiet = false, preview = false, noPreview = false;
    std::string up;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = root.add_subcommand(
      "run", "Write every frame of a scene; with no SCENE, the embedded demo (paper figure 5)");
  cmd->add_option("SCENE", args->scene, "scene file (.toml, see docs/scene-format.md)");
  cmd->add_option("--frames", args->frames, "frames to write: FIRST-LAST, FIRST-LAST:STEP or FRAME")
      ->default_str("the scene's frames");
  cmd->add_option("--chunk", args->chunk,
                  "I/N: write only the I-th (0-based) of N contiguous chunks of the frames, "
                  "as task I of a farm's N (docs/farm.md); the N chunks are every frame once");
  cmd->add_option("--out", args->out, "output folder, created if missing")
      ->default_str("the scene's [output] folder");
  cmd->add_option("--threads", args->threads, "worker threads (0: all cores)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  cmd->add_option("--memory", args->memory,
                  "GiB the frames in flight may take (default: 80 % of the available memory, "
                  "within the cgroup's limit); fewer frames run at once when they need more")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--skip-existing", args->skipExisting,
                "keep the frame files that exist and were made from this scene as it is now "
                "(their records match); write the missing and the stale ones");
  cmd->add_flag("--quiet", args->quiet, "print nothing but errors");
  cmd->add_flag("--preview", args->preview, "render every frame as EXR and PNG (scene [preview])");
  cmd->add_option("--up", args->up,
                  "up axis of every written file: z (as computed) or y "
                  "(Houdini, Maya); overrides [output] up_axis")
      ->check(CLI::IsMember({"z", "y"}))
      ->default_str("the scene's up_axis");
  cmd->add_flag("--no-preview", args->noPreview, "do not render, whatever the scene says")
      ->excludes(cmd->get_option("--preview"));
  cmd->footer("Example:\n  skelmorph run scenes/fig5.toml --out out --frames 1-48:4\n");
  cmd->callback([args, cmd]() {
    scene::Scene s = loadSceneArg(args->scene);
    if (args->preview) s.preview.enabled = true;
    if (args->noPreview) s.preview.enabled = false;
    if (!args->up.empty()) s.up = *io::valueOf(morph::kUpAxisNames, args->up);
    const bool chunked = cmd->count("--chunk") > 0;
    const std::vector<int> frames = selectFrames(s, args->frames, chunked, args->chunk);
    if (chunked && !args->quiet)
      std::cerr << "skelmorph: chunk " << args->chunk << ": frames " << frames.front() << "-"
                << frames.back() << " (" << frames.size() << ")\n";
    // Blend choices of skeletons that avoid self-intersection (over the whole animation, so
    // every chunk of a farm run chooses alike), then the contacts of this run's frames: warned
    // of, or the scene refused before anything is written ("error").
    std::vector<morph::Timeline> timelines = scene::buildTimelines(s);
    for (const std::string& line : scene::avoidSelfIntersections(s, timelines))
      if (!args->quiet) std::cerr << "skelmorph: " << line << "\n";
    reportSelfIntersections(s, timelines, frames, args->quiet);
    const std::string dir = args->out.empty() ? s.folder : args->out;
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir))
      throw io::OutputError(dir + ": cannot create the output folder" +
                            (ec ? ": " + ec.message() : ""));
    const std::size_t stale =
        io::removeDeadTemporaries(dir) + io::removeDeadTemporaries(scene::recordFolder(dir));
    if (stale > 0 && !args->quiet)
      std::cerr << "skelmorph: removed " << stale << " unfinished file(s) of an earlier run\n";

    // The camera is fixed for the sequence; framing it evaluates every frame, so only for previews.
    const preview::Camera camera =
        s.preview.enabled ? scene::previewCamera(s, timelines) : preview::Camera{};
    std::unique_ptr<tbb::global_control> limit;
    if (args->threads > 0)
      limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                    args->threads);
    // Frames in flight: as many as there are threads, unless memory holds fewer.
    const double perFrame = scene::frameBytes(s, timelines);
    const double budget = args->memory > 0 ? args->memory * double(1 << 30) : memoryBudget();
    const int threads = args->threads > 0 ? args->threads : tbb::this_task_arena::max_concurrency();
    const std::size_t fit = perFrame > 0 ? static_cast<std::size_t>(budget / perFrame) : 1 << 20;
    const std::size_t inFlight =
        std::max<std::size_t>(1, std::min({fit, std::size_t(threads), frames.size()}));
    if (!args->quiet && fit < std::size_t(threads) && frames.size() > 1) {
      if (fit == 0)
        std::cerr << "skelmorph: warning: a frame takes about " << gib(perFrame) << ", more than "
                  << gib(budget) << " of memory; running one frame at a time\n";
      else
        std::cerr << "skelmorph: a frame takes about " << gib(perFrame) << ": " << inFlight
                  << " frame(s) in flight fit in " << gib(budget) << "\n";
    }
    const auto start = std::chrono::steady_clock::now();
    std::atomic<std::size_t> written{0}, kept{0}, bytes{0}, staleFiles{0};
    std::vector<std::atomic<int>> tightFrames(s.tubes.size());
    std::mutex log;
    const bool tty = ::isatty(STDERR_FILENO) != 0;
    std::vector<int> complete;  // frames whose every file is in place
    std::exception_ptr firstError;
    RunInterrupter stop;  // a signal, or a frame that failed: the others stop cleanly
    std::size_t next = 0;
    auto produce = [&](tbb::flow_control& fc) -> std::size_t {
      if (next == frames.size() || stop.stopRequested()) {
        fc.stop();
        return 0;
      }
      return next++;
    };
    auto work = [&](std::size_t k) {
      const int f = frames[k];
      scene::FrameStats st;
      try {
        // Each frame in a context of its own: when another frame fails, the pipeline is
        // cancelled, and that must not cut short the parallel loops inside this frame (a
        // cut-short loop leaves grids half computed); this frame stops at `stop` instead.
        tbb::task_group_context context(tbb::task_group_context::isolated);
        tbb::task_group group(context);
        group.run_and_wait([&] {
          st = scene::writeFrame(s, timelines, f, dir, args->skipExisting,
                                 s.preview.enabled ? &camera : nullptr, &stop);
        });
      } catch (const io::Interrupted&) {
        return;
      } catch (...) {
        std::lock_guard<std::mutex> lock(log);
        if (!firstError) firstError = std::current_exception();
        stop.fail();
        return;
      }
      written += st.written;
      kept += st.kept;
      staleFiles += st.stale;
      bytes += st.bytes;
      for (int t : st.tightTubes)
        ++tightFrames[t];
      std::lock_guard<std::mutex> lock(log);
      complete.push_back(f);
      if (args->quiet) return;
      const std::size_t done = complete.size();
      if (tty) {
        const double sec =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const double rate = done / std::max(sec, 1e-9);
        const int width = 30, filled = static_cast<int>(width * done / frames.size());
        std::fprintf(stderr, "\r[%s%s] %zu/%zu frames, %.1f/s, ETA %.0f s ",
                     std::string(filled, '#').c_str(), std::string(width - filled, ' ').c_str(),
                     done, frames.size(), rate, (frames.size() - done) / std::max(rate, 1e-9));
      } else {
        std::cerr << "frame " << f << " done (" << done << "/" << frames.size() << ")\n";
      }
    };
    // A pipeline, not a parallel loop: at most inFlight frames are built at once, while every
    // thread stays free for the work inside a frame (convolution leaves, tube rings, tiles).
    tbb::parallel_pipeline(
        inFlight, tbb::make_filter<void, std::size_t>(tbb::filter_mode::serial_in_order, produce) &
                      tbb::make_filter<std::size_t, void>(tbb::filter_mode::parallel, work));
    if (tty && !args->quiet && !complete.empty()) std::cerr << "\n";
    if (firstError) {
      std::cerr << "skelmorph: " << describeComplete(complete, frames.size()) << "\n";
      std::rethrow_exception(firstError);
    }
    if (interrupted())
      throw io::Interrupted(signalInterrupter()->signal(),
                            "interrupted: " + describeComplete(complete, frames.size()) +
                                "; rerun with --skip-existing to complete");
    if (s.preview.enabled) written += scene::writeSheets(s, timelines, dir, camera);
    // The point caches, once every frame of the scene is in place (a farm chunk leaves them
    // to `skelmorph cache`).
    bool everyFrame = true;
    for (int f = s.first; f <= s.last && everyFrame; ++f)
      everyFrame = std::find(frames.begin(), frames.end(), f) != frames.end();
    // Kept under --skip-existing only when their records say they were made from the frame
    // files there now (and at the frame range, format and fps of the scene now).
    if (everyFrame) {
      const scene::CacheStats c = scene::writeCaches(s, dir, args->skipExisting, &stop);
      written += c.written;
      kept += c.kept;
      staleFiles += c.stale;
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!args->quiet) {
      for (std::size_t t = 0; t < s.tubes.size(); ++t)
        if (tightFrames[t] > 0)
          std::cerr << "skelmorph: warning: tube '" << s.tubes[t].name
                    << "' folds in tight bends on " << tightFrames[t]
                    << " frame(s); set limit_radius = true or a smaller radius\n";
      if (staleFiles > 0)
        std::cerr << "skelmorph: " << staleFiles << " existing file(s) were stale (made from "
                  << "another scene, version or size; docs/farm.md) and were written again\n";
      std::cerr << "skelmorph: " << frames.size() << " frames, " << written << " files written ("
                << bytes << " bytes), " << kept << " kept, " << staleFiles << " stale rewritten, "
                << seconds << " s; files in " << fs::absolute(dir).string() << "\n";
    }
  });
}

}  // namespace app
