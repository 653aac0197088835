// What made each output file: a record beside the frames, so that `--skip-existing` keeps
// only files made from the scene as it is now (docs/farm.md, "Resume and re-render").
//
// Every frame file DIR/NAME.####.EXT gets DIR/.skelmorph/NAME.####.EXT.record, written
// atomically right after the file is renamed into place. The record holds a hash of
// everything in the resolved scene that the file's bytes depend on, the skelmorph version,
// and the file's size. A file is kept only when its record names the hash the scene gives
// now and the file still has that size; a file without a record, with a record of another
// scene or version, or of another size, is stale and written again.
//
// One record per file (not one manifest per folder): the frames of a farm's chunks are
// disjoint, so no two tasks ever write the same record, and nothing needs a lock on a shared
// file system. The folder is hidden so that DCC tools see only the frame sequences.
#pragma once

#include <string>
#include <vector>

#include "skelmorph/io/format.h"
#include "skelmorph/scene/frame_files.h"
#include "skelmorph/scene/scene.h"

namespace skelmorph::scene {

/// The skelmorph version that records name (the project's version).
const char* version();

/// The folder of the records of the outputs in `dir`: dir/.skelmorph.
std::string recordFolder(const std::string& dir);
/// The record of an output file: DIR/.skelmorph/FILE.record.
std::string recordPath(const std::string& outputPath);

/// The hashes of a scene's outputs. What goes in, for each kind of output:
/// - every output: the record format, the skelmorph version, the output's kind, the frame
///   number, the up axis (s.up);
/// - a skeleton (its curve, and through it every skin on it): its resolved keys (frame,
///   points after files and generators are read, twist field), its timeline options
///   (samples, interpolation, method, frame type, twist mode, roll, speed field), its
///   attachment point, and the same of its parent chain;
/// - a curve file: its skeleton, the curve format;
/// - a tube mesh: its skeleton, the profile's points, radius field, caps, cap rings, UV
///   units, limit_radius, the mesh format;
/// - a convolution VDB: its skeletons, radius field, voxel size, lambda, half width, the fps
///   and the velocity grid's name; its mesh: the same but fps and velocity, plus adaptivity
///   and the mesh format;
/// - a deformed mesh ([[deform]]): its skeleton, the mesh file's bytes (Deform::meshDigest),
///   the object, the rest (key index, or the rest file's points), zone, falloff, the format;
/// - a point cache: see cacheHash();
/// - a preview image: every skeleton, tube and convolution, the preview settings, the
///   camera (given, or framed on the scene's first..last frames).
/// Not in: the output folder, the scene file's path, names (they are in the file's name),
/// limits that refuse work but do not change bytes, thread counts.
/// Per-skeleton parts are hashed once at construction (O(key points)); hash() is cheap.
class RecordHasher {
 public:
  explicit RecordHasher(const Scene& s);
  /// 32 hex digits.
  std::string hash(const Output& o, int frame) const;
  /// The hash of tube `tube`'s point cache (scene/caches.h) in `format` (Pc2 or Mdd): what it
  /// is made of, the hash of each frame file s.first..s.last of the tube it reads back (so
  /// a kept cache was assembled from the frame files that are current now), the frame
  /// range, the format and, for MDD (times in seconds), the fps.
  std::string cacheHash(int tube, io::Format format) const;
  /// The same for the point cache of the frame files of `kind` (TubeMesh or DeformMesh)
  /// `index` (into the scene's tubes or deforms).
  std::string cacheHash(Output::Kind kind, int index, io::Format format) const;

 private:
  const Scene& s_;
  std::vector<std::string> skeleton_;  // digest of each skeleton with its parent chain
};

/// The hash of one output of a frame (a RecordHasher made for it alone).
std::string outputHash(const Scene& s, const Output& o, int frame);

/// 32 hex digits of the bytes of the file at `path` (the records' hash, streamed), and its
/// size in `bytes` when not nullptr. Throws io::InputError when it cannot be read.
std::string fileDigest(const std::string& path, std::uintmax_t* bytes = nullptr);

/// What a file on disk is for a hash.
enum class RecordState {
  Missing,  ///< no file
  Stale,    ///< a file, but no record, or one of another hash, version or size
  Current,  ///< the file and its record match
};
RecordState recordState(const std::string& outputPath, const std::string& hash);

/// Writes the record of `outputPath` (which must be in place) atomically, creating the
/// record folder when missing. Throws io::OutputError.
void writeRecord(const std::string& outputPath, const std::string& hash);

}  // namespace skelmorph::scene