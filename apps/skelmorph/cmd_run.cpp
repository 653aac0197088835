// skelmorph run [SCENE]: the frame sequence generator. The run is scene::run (scene/run.h);
// this maps the options onto it, prints its progress and maps its report to messages.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "app.h"
#include "scene_arg.h"
#include "skelmorph/io/error.h"
#include "skelmorph/scene/run.h"
#include "skelmorph/scene/scene.h"

namespace skelmorph::app {
namespace {

struct RunArgs {
  std::string scene, frames, out, chunk;
  int threads = 0;
  double memory = 0;
  bool skipExisting = false, quiet = false, preview = false, noPreview = false;
  std::string up;
  bool chunked = false;  // --chunk was given
};

// What `run` prints while it works, on stderr: the chunk's frames, the notes and warnings, a
// line per frame done (a progress bar on a terminal); nothing but errors with --quiet.
class RunProgress final : public scene::Progress {
 public:
  explicit RunProgress(const RunArgs& args) : args_(args), tty_(::isatty(STDERR_FILENO) != 0) {}

  void planned(const std::vector<int>& frames) override {
    if (args_.chunked && !args_.quiet)
      std::cerr << "skelmorph: chunk " << args_.chunk << ": frames " << frames.front() << "-"
                << frames.back() << " (" << frames.size() << ")\n";
  }
  void note(const std::string& line) override {
    if (!args_.quiet) std::cerr << "skelmorph: " << line << "\n";
  }
  void warning(const std::string& line) override {
    if (!args_.quiet) std::cerr << "skelmorph: warning: " << line << "\n";
  }
  void frameDone(int frame, std::size_t done, std::size_t total, double seconds) override {
    if (args_.quiet) return;
    if (!tty_) {
      std::cerr << "frame " << frame << " done (" << done << "/" << total << ")\n";
      return;
    }
    const double rate = done / std::max(seconds, 1e-9);
    const int width = 30, filled = static_cast<int>(width * done / total);
    std::fprintf(stderr, "\r[%s%s] %zu/%zu frames, %.1f/s, ETA %.0f s ",
                 std::string(filled, '#').c_str(), std::string(width - filled, ' ').c_str(), done,
                 total, rate, (total - done) / std::max(rate, 1e-9));
    bar_ = true;
  }
  /// Ends the progress bar's line, before whatever is printed next.
  void endBar() {
    if (bar_) std::cerr << "\n";
    bar_ = false;
  }

 private:
  const RunArgs& args_;
  const bool tty_;
  bool bar_ = false;
};

// --chunk I/N. Text that does not parse gives {-1, 0}, which scene::runFrames refuses after
// it checks the frames: the messages come in the order they always came.
scene::Chunk parseChunk(const std::string& text) {
  const std::size_t slash = text.find('/');
  long long i = -1, n = 0;
  auto number = [](const std::string& t, long long& v) {
    // any digits (past 18, more than any frame count): a count past the frames gets "use at
    // most N chunks", not the usage
    if (t.empty() || t.find_first_not_of("0123456789") != std::string::npos) return false;
    v = t.size() > 18 ? std::numeric_limits<long long>::max() : std::stoll(t);
    return true;
  };
  if (slash == std::string::npos || !number(text.substr(0, slash), i) ||
      !number(text.substr(slash + 1), n))
    return {-1, 0};
  return {i, n};
}

// The options of the command line as the library's (the scene's preview and up axis are set
// on the scene).
scene::RunOptions runOptions(const RunArgs& args) {
  scene::RunOptions o;
  o.out = args.out;
  if (!args.frames.empty()) {
    const FrameSpec spec = parseFrameSpec(args.frames);
    o.frames = scene::FrameRange{spec.first, spec.last, spec.step};
  }
  if (args.chunked) o.chunk = parseChunk(args.chunk);
  o.skipExisting = args.skipExisting;
  o.threads = args.threads;
  if (args.memory != 0) o.memory = scene::memoryBytes(args.memory, "--memory");
  return o;
}

// The end of a run: a failed frame rethrown after what is complete, a stop as io::Interrupted
// (exit 128 + signal), else the warnings and the summary.
void reportRun(const scene::Scene& s, const scene::RunReport& r, bool quiet) {
  if (r.error) {
    std::cerr << "skelmorph: " << scene::describeComplete(r) << "\n";
    std::rethrow_exception(r.error);
  }
  if (r.interrupted)
    throw io::Interrupted(r.signal, "interrupted: " + scene::describeComplete(r) +
                                        "; rerun with --skip-existing to complete");
  if (quiet) return;
  for (std::size_t t = 0; t < s.tubes.size(); ++t)
    if (r.tightFrames[t] > 0)
      std::cerr << "skelmorph: warning: tube '" << s.tubes[t].name << "' folds in tight bends on "
                << r.tightFrames[t] << " frame(s); set limit_radius = true or a smaller radius\n";
  if (r.stale > 0)
    std::cerr << "skelmorph: " << r.stale << " existing file(s) were stale (made from "
              << "another scene, version or size; docs/farm.md) and were written again\n";
  std::cerr << "skelmorph: " << r.frames.size() << " frames, " << r.written << " files written ("
            << r.bytes << " bytes), " << r.kept << " kept, " << r.stale << " stale rewritten, "
            << r.seconds << " s; files in " << std::filesystem::absolute(r.folder).string() << "\n";
}

void runScene(const RunArgs& args) {
  scene::Scene s = loadSceneArg(args.scene);
  if (args.preview) s.preview.enabled = true;
  if (args.noPreview) s.preview.enabled = false;
  if (!args.up.empty()) s.up = *io::valueOf(morph::kUpAxisNames, args.up);
  const scene::RunOptions options = runOptions(args);
  RunProgress progress(args);
  scene::RunReport report;
  try {
    report = scene::run(s, options, &progress, signalInterrupter());
  } catch (...) {
    progress.endBar();
    throw;
  }
  progress.endBar();
  reportRun(s, report, args.quiet);
}

void addRunOptions(CLI::App* cmd, RunArgs& args) {
  cmd->add_option("SCENE", args.scene, "scene file (.toml, see docs/scene-format.md)");
  cmd->add_option("--frames", args.frames, "frames to write: FIRST-LAST, FIRST-LAST:STEP or FRAME")
      ->default_str("the scene's frames");
  cmd->add_option("--chunk", args.chunk,
                  "I/N: write only the I-th (0-based) of N contiguous chunks of the frames, "
                  "as task I of a farm's N (docs/farm.md); the N chunks are every frame once");
  cmd->add_option("--out", args.out, "output folder, created if missing")
      ->default_str("the scene's [output] folder");
  cmd->add_option("--threads", args.threads,
                  "compute threads (0: all cores; with fewer, one more thread writes files)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  cmd->add_option("--memory", args.memory,
                  "GiB the frames in flight may take (default: 80 % of the available memory, "
                  "within the cgroup's limit); fewer frames run at once when they need more")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--skip-existing", args.skipExisting,
                "keep the frame files that exist and were made from this scene as it is now "
                "(their records match); write the missing and the stale ones");
  cmd->add_flag("--quiet", args.quiet, "print nothing but errors");
  cmd->add_flag("--preview", args.preview, "render every frame as EXR and PNG (scene [preview])");
  cmd->add_option("--up", args.up,
                  "up axis of every written file: z (as computed) or y "
                  "(Houdini, Maya); overrides [output] up_axis")
      ->check(CLI::IsMember({"z", "y"}))
      ->default_str("the scene's up_axis");
  cmd->add_flag("--no-preview", args.noPreview, "do not render, whatever the scene says")
      ->excludes(cmd->get_option("--preview"));
}

}  // namespace

scene::Scene loadSceneArg(const std::string& path) {
  if (path.empty()) return scene::parse(scene::demoScene(), "<embedded demo>", ".");
  return scene::load(path);
}

void addRunCommand(CLI::App& root) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = root.add_subcommand(
      "run", "Write every frame of a scene; with no SCENE, the embedded demo (paper figure 5)");
  addRunOptions(cmd, *args);
  cmd->footer("Example:\n  skelmorph run scenes/fig5.toml --out out --frames 1-48:4\n");
  cmd->callback([args, cmd]() {
    args->chunked = cmd->count("--chunk") > 0;
    runScene(*args);
  });
}

}  // namespace skelmorph::app