// The per-sequence files of a scene: a point cache for every tube and every [[deform]]
// (NAME.pc2, and NAME.mdd when [output] mdd is set; a deform's as its `formats` lists), by
// `run` once every frame is written or, after a farm's chunked runs, by `skelmorph cache`:
// tubes' from their frame files, deforms' from their frames computed again in memory.
#pragma once

#include <string>
#include <vector>

#include "skelmorph/io/format.h"
#include "skelmorph/io/interrupter.h"
#include "skelmorph/scene/frame_files.h"
#include "skelmorph/scene/scene.h"

namespace skelmorph::scene {

/// One point cache of a sequence.
struct CacheOutput {
  int tube = 0;       ///< index into the scene's tubes (or deforms, for a DeformMesh `kind`)
  io::Format format;  ///< Pc2 or Mdd
  std::string path;   ///< dir/NAME.pc2 or dir/NAME.mdd
  /// The frame files it is made of: TubeMesh or DeformMesh.
  Output::Kind kind = Output::Kind::TubeMesh;
};

/// The point caches a scene has: every tube's (its topology is the same on all frames),
/// none when the meshes are STL (a triangle soup has no shared vertices to cache); then
/// every [[deform]]'s (the input's topology on every frame).
std::vector<CacheOutput> sequenceOutputs(const Scene& s, const std::string& dir);

struct CacheStats {
  std::size_t written = 0, kept = 0;
  std::size_t stale = 0;  ///< with skipExisting: caches there but made otherwise (rewritten)
};

struct PreparedScene;  // scene/run.h

/// Writes every sequenceOutputs() file and its record (scene/record.h,
/// RecordHasher::cacheHash: made of the frames' records, the frame range, the format, the fps
/// for MDD). A tube's from its frame files s.first..s.last in `dir`, each read back (the
/// points in file order, so the base mesh is any frame file): every one must be current, as
/// `--skip-existing` decides for frame files (its record matches the scene now, its size
/// too); otherwise io::InputError names the first that is missing, not a regular file, or
/// stale, and nothing is written. A [[deform]]'s from its frames computed in memory (the
/// skeleton's curve on each frame, the binding deformed, in the files' axes): the values its
/// frame files hold, in the input's vertex order, whether it has frame files or not
/// (`formats = ["pc2"]`); `prepared` is the scene prepared (scene::prepare; nullptr: prepared
/// here when a deform's cache is written). With `skipExisting` a cache whose record matches
/// is kept. io::OutputError on a failed write.
CacheStats writeCaches(const Scene& s, const std::string& dir, bool skipExisting,
                       io::Interrupter* interrupter, const PreparedScene* prepared = nullptr);
/// The same, every cache written; returns how many.
std::size_t writeCaches(const Scene& s, const std::string& dir,
                        io::Interrupter* interrupter = nullptr);

}  // namespace skelmorph::scene