// Shared pieces of the skelmorph command line program: the commands, signals, arguments.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "skelmorph/io/interrupter.h"
#include "skelmorph/io/names.h"
#include "skelmorph/morph/axes.h"
#include "skelmorph/morph/curve.h"

namespace skelmorph::app {

/// SIGINT and SIGTERM ask the work to stop: every library call polls the interrupter below
/// and throws io::Interrupted (exit 128 + signal). A second signal ends the process at once.
void installSignalHandlers();
/// The process's interrupter: stopRequested() once a signal came, signal() its number.
io::Interrupter* signalInterrupter();

/// Reads and validates a curve file (io::InputError or morph::Error naming the file);
/// `object` picks an object of an OBJ file ("" the unnamed one; none: the only one with a
/// curve).
std::vector<morph::Vec3> readCurveArg(const std::string& path,
                                      const std::optional<std::string>& object = std::nullopt);

/// The options a DCC user needs on blend, tube and convolve: --object NAME (once for every
/// OBJ input, or once per input in order; --object '' the unnamed object, the lines before
/// the first 'o') and --up z|y (the axes of the written files).
struct DccOptions {
  std::vector<std::string> objects;
  std::string up = "z";
  /// The object of input k of n (none when --object was not given); throws io::InputError
  /// when the count of --object is neither 1 nor n.
  std::optional<std::string> object(std::size_t k, std::size_t n) const;
  morph::UpAxis upAxis() const;
};
void addDccOptions(CLI::App* cmd, DccOptions& options);

/// "A-B", "A-B:STEP" or "A" (inclusive, STEP >= 1), parsed without making the list;
/// throws io::InputError.
struct FrameSpec {
  int first = 0, last = 0, step = 1;
};
FrameSpec parseFrameSpec(const std::string& text);

/// Keeps `memory` (a command's grids) until the process ends, which then does not free it:
/// the kernel takes a process's memory back at once, where freeing a grid's leaves one by
/// one took milliseconds. In a build with a sanitizer it is freed as usual.
void keepUntilExit(std::shared_ptr<const void> memory);
/// Ends the process with `code` once the standard streams are flushed, without the
/// destructors of static objects (nothing of skelmorph's is left to them: every file is
/// committed or removed and every thread joined before a command returns). A build with a
/// sanitizer exits as usual, so that its leak check runs.
[[noreturn]] void endProcess(int code);

void addBlendCommand(CLI::App& root);
void addRunCommand(CLI::App& root);
void addCheckCommand(CLI::App& root);
void addTubeCommand(CLI::App& root);
void addConvolveCommand(CLI::App& root);
void addRenderCommand(CLI::App& root);
void addCacheCommand(CLI::App& root);
void addDeformCommand(CLI::App& root);

/// An option that takes one of the names of an enum's table (shared with the scene parser);
/// its default, shown by --help, is the value `value` holds (from an Options struct).
template <class E, std::size_t N>
CLI::Option* addEnumOption(CLI::App* cmd, const std::string& name, E& value,
                           const io::NameTable<E, N>& table, const std::string& help) {
  return cmd->add_option(name, value, help)
      ->transform(CLI::CheckedTransformer(io::nameMap(table)))
      ->default_str(io::nameOf(table, value));
}

/// A growing axis-aligned box.
struct Vec3Bounds {
  morph::Vec3 lo = morph::Vec3::Constant(1e300), hi = morph::Vec3::Constant(-1e300);
  void add(const morph::Vec3& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  bool empty() const { return lo.x() > hi.x(); }
};

}  // namespace skelmorph::app