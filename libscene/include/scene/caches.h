// The per-sequence files of a scene: a point cache for every tube (NAME.pc2, and NAME.mdd
// when [output] mdd is set), assembled from the frame files once every frame is written, by
// `run` or, after a farm's chunked runs, by `skelmorph cache`.
#pragma once

#include <string>
#include <vector>

#include "io/format.h"
#include "io/interrupter.h"
#include "scene/scene.h"

namespace scene {

/// One point cache of a sequence.
struct CacheOutput {
  int tube = 0;       ///< index into the scene's tubes
  io::Format format;  ///< Pc2 or Mdd
  std::string path;   ///< dir/NAME.pc2 or dir/NAME.mdd
};

/// The point caches a scene has: every tube's (its topology is the same on all frames);
/// none when the meshes are STL (a triangle soup has no shared vertices to cache).
std::vector<CacheOutput> sequenceOutputs(const Scene& s, const std::string& dir);

/// Writes every sequenceOutputs() file from the tube frame files s.first..s.last in `dir`,
/// each read back (the points in file order, so the base mesh is any frame file). Throws
/// io::InputError naming a missing frame file or one whose vertex count differs from the
/// first frame's (nothing is written then); io::OutputError on a failed write.
std::size_t writeCaches(const Scene& s, const std::string& dir,
                        io::Interrupter* interrupter = nullptr);

}  // namespace scene
