// Shared pieces of the skelmorph command line program: the commands, signals, arguments.
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "io/interrupter.h"
#include "morph/curve.h"
#include "scene/scene.h"

namespace app {

/// SIGINT and SIGTERM ask the work to stop: every library call polls the interrupter below
/// and throws io::Interrupted (exit 128 + signal). A second signal ends the process at once.
void installSignalHandlers();
/// The process's interrupter: stopRequested() once a signal came, signal() its number.
io::Interrupter* signalInterrupter();
bool interrupted();

/// Reads and validates a curve file (io::InputError or morph::Error naming the file).
std::vector<morph::Vec3> readCurveArg(const std::string& path);

/// The scene file at `path`, or the embedded demo when `path` is empty.
scene::Scene loadSceneArg(const std::string& path);

/// "1.5 GiB" or "12.0 MiB".
std::string gib(double bytes);

/// Frames of "A-B", "A-B:STEP" or "A" (inclusive, STEP >= 1); throws io::InputError.
std::vector<int> parseFrameRange(const std::string& text);

void addBlendCommand(CLI::App& root);
void addRunCommand(CLI::App& root);
void addCheckCommand(CLI::App& root);
void addTubeCommand(CLI::App& root);
void addConvolveCommand(CLI::App& root);
void addRenderCommand(CLI::App& root);

/// A growing axis-aligned box.
struct Vec3Bounds {
  morph::Vec3 lo = morph::Vec3::Constant(1e300), hi = morph::Vec3::Constant(-1e300);
  void add(const morph::Vec3& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
};

}  // namespace app
