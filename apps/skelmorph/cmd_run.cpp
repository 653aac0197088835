// skelmorph run: the frame sequence generator. Until scene files land (issue 5) it runs the
// embedded demo: the paper's figure 5, a segment becoming a spiral.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include "app.h"
#include "morph/blend.h"
#include "morph/curve_io.h"
#include "morph/error.h"
#include "morph/shapes.h"

namespace app {
namespace {

namespace fs = std::filesystem;

constexpr int kDemoFrames = 48;
constexpr int kDemoSamples = 40;

std::string frameName(const std::string& dir, const std::string& name, int frame,
                      const std::string& ext) {
  char buf[32];
  std::snprintf(buf, sizeof buf, ".%04d", frame);
  return (fs::path(dir) / (name + buf + ext)).string();
}

}  // namespace

void addRunCommand(CLI::App& root) {
  struct Args {
    std::string scene, frames, out = "out";
    int threads = 0;
    bool skipExisting = false, quiet = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = root.add_subcommand(
      "run", "Write every frame of a scene; with no SCENE, the embedded demo (paper figure 5)");
  cmd->add_option("SCENE", args->scene, "scene file (scene files arrive with issue 5)");
  cmd->add_option("--frames", args->frames, "frames to write: FIRST-LAST or FIRST-LAST:STEP")
      ->default_str("all frames of the scene (demo: 1-48)");
  cmd->add_option("--out", args->out, "output folder, created if missing")->capture_default_str();
  cmd->add_option("--threads", args->threads, "worker threads (0: all cores)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  cmd->add_flag("--skip-existing", args->skipExisting, "keep frame files that already exist");
  cmd->add_flag("--quiet", args->quiet, "print nothing but errors");
  cmd->footer("Example:\n  skelmorph run --out out --frames 1-48:4\n");
  cmd->callback([args]() {
    if (!args->scene.empty())
      throw BadInput(args->scene +
                     ": scene files are not supported by this build yet; run without SCENE for "
                     "the embedded demo");
    std::vector<int> frames;
    if (args->frames.empty()) {
      for (int f = 1; f <= kDemoFrames; ++f)
        frames.push_back(f);
    } else {
      frames = parseFrameRange(args->frames);
    }
    std::error_code ec;
    fs::create_directories(args->out, ec);
    if (ec || !fs::is_directory(args->out))
      throw morph::IoError(args->out + ": cannot create the output folder: " + ec.message());

    // Figure 5 of [Lazarus 1995]: a line segment transformed into a spiral, method Q.
    const morph::Key segment{morph::lineCurve({0, 0, 0}, {0, 0, 6}, kDemoSamples), {}};
    const morph::Key spiral{morph::spiralCurve(2.0, 0.4, 1.5, 2.5, kDemoSamples), {}};
    const morph::Blender blender(segment, spiral);

    std::unique_ptr<tbb::global_control> limit;
    if (args->threads > 0)
      limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                    args->threads);
    const auto start = std::chrono::steady_clock::now();
    std::atomic<std::size_t> written{0}, skipped{0}, bytes{0};
    std::mutex log;
    const bool tty = ::isatty(STDERR_FILENO) != 0;
    std::size_t done = 0;
    tbb::parallel_for(std::size_t(0), frames.size(), [&](std::size_t k) {
      const int f = frames[k];
      const std::string path = frameName(args->out, "fig5", f, ".obj");
      if (args->skipExisting && fs::exists(path)) {
        ++skipped;
      } else {
        const double t = std::clamp((f - 1.0) / (kDemoFrames - 1.0), 0.0, 1.0);
        morph::writePolyline(path, blender.evaluate(t).points);
        ++written;
        bytes += fs::file_size(path);
      }
      if (args->quiet) return;
      std::lock_guard<std::mutex> lock(log);
      ++done;
      if (tty) {
        const int width = 30, filled = static_cast<int>(width * done / frames.size());
        std::cerr << "\r[" << std::string(filled, '#') << std::string(width - filled, ' ') << "] "
                  << done << "/" << frames.size() << std::flush;
      } else {
        std::cerr << "frame " << f << " " << path << "\n";
      }
    });
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!args->quiet) {
      if (tty) std::cerr << "\n";
      std::cerr << "skelmorph: " << frames.size() << " frames, " << written << " files written ("
                << bytes << " bytes), " << skipped << " kept, " << seconds << " s; files in "
                << fs::absolute(args->out).string() << "/fig5.####.obj\n";
    }
  });
}

}  // namespace app
