// Writing one frame: every file of its list (scene/frame_files.h), each followed by its
// record (scene/record.h).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "skelmorph/io/commit_queue.h"
#include "skelmorph/io/interrupter.h"
#include "skelmorph/preview/render.h"
#include "skelmorph/scene/deform.h"
#include "skelmorph/scene/evaluate.h"
#include "skelmorph/scene/frame_files.h"
#include "skelmorph/scene/scene.h"

namespace skelmorph::scene {

struct FrameStats {
  std::size_t written = 0, kept = 0, bytes = 0;
  std::size_t stale = 0;        ///< with skipExisting: files there but made otherwise (rewritten)
  std::vector<int> tightTubes;  ///< indices of tubes that fold in a tight bend on this frame
};

/// Computes and writes every output of frameOutputs() atomically, each followed by its
/// record (scene/record.h); with `skipExisting` the files whose record matches the scene are
/// kept (and nothing is computed when all are), the stale ones are rewritten. `camera` is needed
/// when the scene's preview is enabled. Thread-safe: frames run in parallel. `interrupter`
/// is polled between the steps and inside the long ones (io::Interrupted: no file of this
/// frame is left half written; the files already renamed into place are complete).
/// `deforms`: the scene's [[deform]] bindings (scene::prepare, scene::bindDeforms); nullptr:
/// bound for this frame alone.
FrameStats writeFrame(const Scene& s, const Timelines& timelines, int frame, const std::string& dir,
                      bool skipExisting, const preview::Camera* camera = nullptr,
                      io::Interrupter* interrupter = nullptr,
                      const DeformBindings* deforms = nullptr);
/// writeFrame in two steps, for a run's frames: the second may run on another thread while
/// the first's thread computes the next frame. computeFrame checks the records and computes
/// what the files are made of (the kernels: blend, sweep, field, meshing, the preview's
/// render), writing nothing; it returns nullptr when every file is kept (`stats` says so).
/// The frame holds `s`, which must outlive it.
struct ComputedFrame;
std::shared_ptr<ComputedFrame> computeFrame(const Scene& s, const Timelines& timelines, int frame,
                                            const std::string& dir, bool skipExisting,
                                            const preview::Camera* camera,
                                            io::Interrupter* interrupter, FrameStats& stats,
                                            const DeformBindings* deforms = nullptr);
/// Encodes and writes the files of `frame`, each followed by its record; with a `batch`, the
/// commits (sync, rename) and the records are handed to it (io/commit_queue.h) instead of
/// made before it returns: the thread waits for no disk, and `stats` is whole (its bytes too)
/// once the batch's end runs (the batch's jobs hold it till then); a failure of a commit or a
/// record reaches the batch's end.
void writeFiles(const ComputedFrame& frame, io::Interrupter* interrupter,
                io::CommitQueue::Batch* batch, const std::shared_ptr<FrameStats>& stats);

}  // namespace skelmorph::scene