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
#include <mutex>

#include <tbb/global_control.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include "app.h"
#include "io/atomic_file.h"
#include "io/error.h"
#include "scene/budget.h"
#include "scene/evaluate.h"
#include "scene/outputs.h"
#include "scene/preview.h"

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
  std::string text = std::to_string(done.size()) + " of " + std::to_string(total) +
                     " frames complete";
  if (done.empty()) return text;
  text += " (";
  for (std::size_t i = 0; i < done.size();) {
    std::size_t j = i;
    while (j + 1 < done.size() && done[j + 1] == done[j] + 1)
      ++j;
    text += (i ? ", " : "") + std::to_string(done[i]) +
            (j > i ? "-" + std::to_string(done[j]) : "");
    i = j + 1;
  }
  return text + ")";
}

// Bytes the frames in flight may take: a fraction of the memory available now, and no more
// than the cgroup's limit (a container or a SLURM job's --mem).
double memoryBudget() {
  double available = 0;
  std::ifstream meminfo("/proc/meminfo");
  for (std::string key; meminfo >> key;) {
    double kb = 0;
    meminfo >> kb;
    if (key == "MemAvailable:") available = kb * 1024;
    meminfo.ignore(64, '\n');
  }
  std::ifstream cgroup("/sys/fs/cgroup/memory.max");
  double limit = 0;
  if (cgroup >> limit && limit > 0) available = std::min(available > 0 ? available : limit, limit);
  if (!(available > 0)) available = 4.0 * (1 << 30);  // unknown: assume a small machine
  return 0.8 * available;
}

}  // namespace

void addRunCommand(CLI::App& root) {
  struct Args {
    std::string scene, frames, out;
    int threads = 0;
    double memory = 0;
    bool skipExisting = false, quiet = false, preview = false, noPreview = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = root.add_subcommand(
      "run", "Write every frame of a scene; with no SCENE, the embedded demo (paper figure 5)");
  cmd->add_option("SCENE", args->scene, "scene file (.toml, see docs/scene-format.md)");
  cmd->add_option("--frames", args->frames, "frames to write: FIRST-LAST, FIRST-LAST:STEP or FRAME")
      ->default_str("the scene's frames");
  cmd->add_option("--out", args->out, "output folder, created if missing")
      ->default_str("the scene's [output] folder");
  cmd->add_option("--threads", args->threads, "worker threads (0: all cores)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  cmd->add_option("--memory", args->memory,
                  "GiB the frames in flight may take (default: 80 % of the available memory, "
                  "within the cgroup's limit); fewer frames run at once when they need more")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--skip-existing", args->skipExisting, "keep frame files that already exist");
  cmd->add_flag("--quiet", args->quiet, "print nothing but errors");
  cmd->add_flag("--preview", args->preview, "render every frame as EXR and PNG (scene [preview])");
  cmd->add_flag("--no-preview", args->noPreview, "do not render, whatever the scene says")
      ->excludes(cmd->get_option("--preview"));
  cmd->footer("Example:\n  skelmorph run scenes/fig5.toml --out out --frames 1-48:4\n");
  cmd->callback([args]() {
    scene::Scene s = loadSceneArg(args->scene);
    if (args->preview) s.preview.enabled = true;
    if (args->noPreview) s.preview.enabled = false;
    const std::vector<int> frames =
        args->frames.empty()
            ? parseFrameRange(std::to_string(s.first) + "-" + std::to_string(s.last))
            : parseFrameRange(args->frames);
    const std::string dir = args->out.empty() ? s.folder : args->out;
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir))
      throw io::OutputError(dir + ": cannot create the output folder" +
                           (ec ? ": " + ec.message() : ""));
    const std::vector<morph::Timeline> timelines = scene::buildTimelines(s);
    const std::size_t stale = io::removeDeadTemporaries(dir);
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
    std::atomic<std::size_t> written{0}, kept{0}, bytes{0};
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
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!args->quiet) {
      for (std::size_t t = 0; t < s.tubes.size(); ++t)
        if (tightFrames[t] > 0)
          std::cerr << "skelmorph: warning: tube '" << s.tubes[t].name
                    << "' folds in tight bends on " << tightFrames[t]
                    << " frame(s); set limit_radius = true or a smaller radius\n";
      std::cerr << "skelmorph: " << frames.size() << " frames, " << written << " files written ("
                << bytes << " bytes), " << kept << " kept, " << seconds << " s; files in "
                << fs::absolute(dir).string() << "\n";
    }
  });
}

}  // namespace app
