// The run of a scene as one call: what `skelmorph run` does, for any program that wants "write
// this scene into this folder" (a farm task, a DCC plug-in, a Python module) without copying
// the command line program. The frames are chosen (a range, a farm's chunk), the blend choices
// of skeletons that avoid self-intersection are made and the contacts refused or warned of,
// the frames are written by a TBB pipeline that keeps no more of them in flight than memory
// holds, then the contact sheet and the point caches once every frame is in place. And one
// frame computed in memory and written nowhere: what an interactive client needs.
#pragma once

#include <cstddef>
#include <exception>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "skelmorph/io/error.h"
#include "skelmorph/io/interrupter.h"
#include "skelmorph/morph/curve.h"
#include "skelmorph/scene/deform.h"
#include "skelmorph/scene/evaluate.h"
#include "skelmorph/scene/scene.h"
#include "skelmorph/skin/mesh.h"
#include "skelmorph/vdb/convolution.h"

namespace skelmorph::scene {

/// Frames first..last (inclusive), every step-th (step >= 1).
struct FrameRange {
  int first = 0, last = 0, step = 1;
};

/// The index-th (0-based) of `count` contiguous chunks of a run's frames: task `index` of a
/// farm's `count` (docs/farm.md). Chunk sizes differ by at most one frame, and the chunks
/// 0..count-1 together are every frame exactly once.
struct Chunk {
  long long index = 0, count = 1;
};

/// What a run writes and how. The scene itself says the rest: its preview (Preview::enabled)
/// and its up axis (Scene::up) are set on the Scene before the call.
struct RunOptions {
  std::string out;                   ///< output folder, created if missing; "": Scene::folder
  std::optional<FrameRange> frames;  ///< within the scene's [timeline] frames; none: all of them
  std::optional<Chunk> chunk;        ///< only this chunk of `frames`; none: every frame
  /// Keep the files whose records (scene/record.h) say they were made from the scene as it is
  /// now; write the missing and the stale ones.
  bool skipExisting = false;
  /// Compute threads (0: all cores). Fewer than the cores this process may use (its
  /// affinity mask), the run also writes frames' files on one thread more (see run()).
  int threads = 0;
  double memory = 0;  ///< bytes the frames in flight may take (0: scene::memoryBudget())
};

/// `gib` GiB (2^30 bytes) as RunOptions::memory, for the command line's `--memory` and the
/// module's `memory=`: InputError "WHAT must be a positive number of GiB" unless it is finite
/// and > 0.
double memoryBytes(double gib, const std::string& what);

/// Frames or a chunk that a run of the scene cannot take: a range outside the scene's frames
/// (or empty, or with a step < 1), a chunk of more chunks than frames (or not 0 <= index <
/// count; checked after the frames), or a frame in memory that requireFrame refuses (Option::
/// Frames, "frame ..."). what() names the option ("frames ...", "chunk I/N: ...");
/// reason() alone is for a program that names its own option in front of it.
class FrameSelectionError : public io::InputError {
 public:
  enum class Option { Frames, Chunk };
  FrameSelectionError(Option option, const std::string& what, const std::string& reason)
      : io::InputError(what), option_(option), reason_(reason) {}
  Option option() const { return option_; }
  const std::string& reason() const { return reason_; }

 private:
  Option option_;
  std::string reason_;
};

/// The frames a run writes, in order: `options.frames` (checked against the scene's range
/// before the list is made) or the scene's frames, then the chunk of them. Throws
/// FrameSelectionError.
std::vector<int> runFrames(const Scene& s, const RunOptions& options);

/// What a run tells while it works. Every call but frameDone comes from the thread that called
/// run(); frameDone comes from worker threads, one call at a time. The default does nothing.
class Progress {
 public:
  virtual ~Progress() = default;
  /// The frames of the run, chosen (before anything is computed or written).
  virtual void planned(const std::vector<int>& /*frames*/) {}
  /// A line worth telling: a blend choice made to avoid self-intersection, the temporaries of
  /// an earlier run that were removed, how many frames fit in memory at once.
  virtual void note(const std::string& /*line*/) {}
  /// A line warning of something the user should fix or know: a self-intersection (at most 20,
  /// then a count), a frame larger than the memory budget.
  virtual void warning(const std::string& /*line*/) {}
  /// Frame `frame` has every file in place (written or kept); `done` of the run's `total`
  /// frames are, `seconds` after the first frame started.
  virtual void frameDone(int /*frame*/, std::size_t /*done*/, std::size_t /*total*/,
                         double /*seconds*/) {}
};

/// How a run ended. run() throws before any frame starts (bad options, a scene refused for
/// its self-intersections, an output folder that cannot be made) and when the sheets or
/// caches fail; once frames have started, it returns, and the report says whether they all
/// completed: a failed frame (`error`) or a stop (`interrupted`) ends the run without sheets
/// or caches, and leaves complete files and no temporary behind.
struct RunReport {
  std::vector<int> frames;  ///< the frames of the run, in order (runFrames)
  /// Sorted: the frames whose every file is in place (see run() for those it did not reach).
  std::vector<int> complete;
  std::string folder;       ///< the output folder, as given (RunOptions::out or Scene::folder)
  std::size_t written = 0;  ///< files written: frame files, sheets, caches
  std::size_t kept = 0;     ///< with skipExisting: files kept, their records current
  std::size_t stale = 0;    ///< with skipExisting: files there but made otherwise (rewritten)
  std::size_t bytes = 0;    ///< bytes of the frame files written
  /// Per tube of the scene: on how many of the frames written it folds in a tight bend.
  std::vector<std::size_t> tightFrames;
  /// Frames handed to the writer thread (their files written, or their failure met, there).
  std::size_t writerFrames = 0;
  double seconds = 0;  ///< from the first frame to the last file
  /// The first failure of a frame (the other frames then stopped): rethrow it to report it.
  std::exception_ptr error;
  bool interrupted = false;  ///< the interrupter asked to stop
  int signal = 0;            ///< its signal() then
  /// Every frame, the sheets and the caches are in place.
  bool finished() const { return !error && !interrupted; }
};

/// "12 of 48 frames complete (1-10, 13, 20)": report.complete of report.frames.
std::string describeComplete(const RunReport& report);

/// Writes the frames of runFrames(s, options) into the output folder as `skelmorph run` does
/// (docs/farm.md, docs/architecture.md): the self-intersection policy first (the contacts of
/// the run's frames warned of; a skeleton whose self_intersection is "error" refuses the scene
/// when ANY frame of the scene has a contact, whatever the frames or chunk pick, so that every
/// chunk of a farm run refuses alike), the dead temporaries of earlier runs removed, then each
/// frame as scene::writeFrame does, at most as many at once as there are threads and as
/// scene::frameBytes says `options.memory` holds. With fewer threads than cores and memory
/// for a frame more, one more thread writes frames' files while the frames' threads compute
/// the next ones (the same bytes; it holds one or two frames, and a frame's thread that finds
/// it full writes its own frame). Then the preview's contact sheet and figure
/// (when the preview is on) and, when the run holds every frame of the scene (not a farm's
/// chunk), the point caches. `interrupter` (nullptr: none) is polled between frames and inside
/// them; a stop, or a failed frame, stops the others cleanly. With skipExisting, the frames
/// that a stop or a failure left unreached but whose files are all current count as complete
/// too: a rerun keeps them (without this, a stop before the first frame said "0 of 8 frames
/// complete" with 6 of them on disk; Run.StoppedResumeCountsTheFramesItKeeps).
RunReport run(const Scene& s, const RunOptions& options, Progress* progress = nullptr,
              io::Interrupter* interrupter = nullptr);

/// A scene made ready to compute frames, as run() does first: its animation built once
/// (scene::Timelines: the timelines and the blend shapes' mixers, read by every frame), and
/// every skeleton whose self_intersection is "avoid" given the blend choice that keeps its
/// animation clear (scene::avoidSelfIntersections), and every [[deform]]'s mesh bound to its
/// rest curve (scene::bindDeforms), once: a frame only poses and deforms.
struct PreparedScene {
  Scene scene;          ///< with the choices made
  Timelines timelines;  ///< the animation: one timeline per skeleton, mixers for blend shapes
  std::vector<std::string> choices;  ///< one line per "avoid" skeleton: what was chosen
  DeformBindings deforms;            ///< one per [[deform]], shared by the frames
};
/// `interrupter` is polled between the frames and inside the contact search of the "avoid"
/// choices (io::Interrupted).
PreparedScene prepare(const Scene& s, const io::Interrupter* interrupter = nullptr);

/// Refuses a frame that a scene cannot be evaluated at: NaN, infinite, or outside the scene's
/// frames s.first..s.last (a fraction between them is a frame: a sub-frame). Throws
/// FrameSelectionError (Option::Frames), like "frame 60 is outside the scene's frames 1-48
/// ([timeline] frames of scene.toml)" or "frame nan is not a frame: expected a number within
/// the scene's frames 1-48 (...)".
void requireFrame(const Scene& s, double frame);

/// One frame of a scene in memory, what its files hold before they are written, keyed by the
/// names the files take. In the scene's axes (z up): the files turn it to Scene::up.
struct FrameResult {
  double frame = 0;  ///< the frame evaluated: whole, or a sub-frame like 12.5
  /// Every skeleton's curve (also those that write no curve file), by skeleton name.
  std::map<std::string, morph::Curve> curves;
  std::map<std::string, skin::Mesh> tubes;  ///< by tube name
  /// The level set of every convolution whose `mesh` is on, meshed as its mesh file is.
  std::map<std::string, skin::Mesh> convolutionMeshes;
  /// Every convolution's 'surface' and 'density' grids, as its .vdb holds them (but the
  /// velocity grid, which needs two more frames of the curves). Their "frame" metadata (an
  /// integer) is the whole frame at or before a sub-frame.
  std::map<std::string, vdb::ConvolutionGrids> grids;
  std::vector<std::string> tightTubes;  ///< tubes that fold in a tight bend on this frame
  /// Every [[deform]]'s mesh: its template and this frame's positions and normals.
  std::map<std::string, DeformedMesh> deforms;
};

/// Computes frame `frame` of a prepared scene and writes nothing. A whole frame gives what its
/// files hold; a fractional one (12.5: motion blur, sub-frame simulation) the scene at that
/// time, by the same rule: the frame is every skeleton's timeline time and every slider's
/// frame (scene::evaluate), so the skeletons and skins move continuously from frame 12 to 13.
/// Throws FrameSelectionError for a frame requireFrame refuses, before anything is computed.
/// Thread-safe: frames may be computed in parallel. `interrupter` is polled inside the long
/// steps (io::Interrupted).
FrameResult evaluateFrame(const PreparedScene& p, double frame,
                          io::Interrupter* interrupter = nullptr);
/// The same for a scene prepared for this call alone (prepare() once for many frames: the
/// "avoid" choices evaluate the whole animation).
FrameResult evaluateFrame(const Scene& s, double frame, io::Interrupter* interrupter = nullptr);

}  // namespace skelmorph::scene
