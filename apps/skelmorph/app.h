// Shared pieces of the skelmorph command line program.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "morph/curve.h"

namespace app {

/// Bad input named by the user (unreadable file, malformed value): exit code 2.
struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The run was stopped by SIGINT after the frames in flight: exit code 130.
struct Interrupted : std::runtime_error {
  using std::runtime_error::runtime_error;
};
/// SIGINT sets a flag that long loops poll (interrupted()); a second SIGINT kills at once.
void installInterruptHandler();
bool interrupted();

/// Reads a curve file; any failure becomes BadInput naming the file.
std::vector<morph::Vec3> readCurveArg(const std::string& path);

/// Frames of "A-B", "A-B:STEP" or "A" (inclusive, STEP >= 1); throws BadInput.
std::vector<int> parseFrameRange(const std::string& text);

void addBlendCommand(CLI::App& root);
void addRunCommand(CLI::App& root);
void addTubeCommand(CLI::App& root);
void addConvolveCommand(CLI::App& root);
void addCheckCommand(CLI::App& root);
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
