#include "skelmorph/scene/caches.h"

#include <filesystem>

#include "skelmorph/io/error.h"
#include "skelmorph/io/input.h"
#include "skelmorph/preview/mesh_read.h"
#include "skelmorph/scene/frame_files.h"
#include "skelmorph/scene/record.h"
#include "skelmorph/skin/point_cache.h"
#include "skelmorph/skin/user_mesh.h"

namespace skelmorph::scene {

namespace fs = std::filesystem;

std::vector<CacheOutput> sequenceOutputs(const Scene& s, const std::string& dir) {
  std::vector<CacheOutput> out;
  auto add = [&](Output::Kind kind, std::size_t i, const std::string& name) {
    out.push_back({int(i), io::Format::Pc2, (fs::path(dir) / (name + ".pc2")).string(), kind});
    if (s.mdd)
      out.push_back({int(i), io::Format::Mdd, (fs::path(dir) / (name + ".mdd")).string(), kind});
  };
  if (s.meshFormat != "stl")
    for (std::size_t t = 0; t < s.tubes.size(); ++t)
      add(Output::Kind::TubeMesh, t, s.tubes[t].name);
  for (std::size_t d = 0; d < s.deforms.size(); ++d)
    add(Output::Kind::DeformMesh, d, s.deforms[d].name);
  return out;
}

namespace {

// The frame file a cache of `kind` `index` reads at frame f.
Output cacheFrame(const Scene& s, const std::string& dir, Output::Kind kind, int index, int f) {
  const bool tube = kind == Output::Kind::TubeMesh;
  const std::string& name = tube ? s.tubes[index].name : s.deforms[index].name;
  const std::string ext = tube ? s.meshFormat : io::extension(s.deforms[index].format);
  return {kind, index, frameName(dir, name, f, ext), name, ext};
}

// The positions of a frame file in file order.
std::vector<morph::Vec3> cachePositions(const Output& o) {
  if (o.kind == Output::Kind::TubeMesh) return preview::readMeshPositions(o.path);
  return skin::readUserMesh(o.path).positions;  // as written: the files' axes (read as z up)
}

// Throws unless the frame file of `kind` `t` at frame f is there, a regular file, and current.
void requireCurrentFrame(const Scene& s, const RecordHasher& hasher, const std::string& dir,
                         Output::Kind kind, int t, int f) {
  const Output o = cacheFrame(s, dir, kind, t, f);
  const std::string& path = o.path;
  const std::string range = std::to_string(s.first) + "-" + std::to_string(s.last);
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(path, ec);
  if (st.type() == fs::file_type::not_found)
    throw io::InputError(path + ": missing; a point cache needs every frame " + range +
                         " (run the missing frames, then skelmorph cache)");
  if (fs::is_directory(fs::status(path, ec)))  // there, but no frame file: not "missing"
    throw io::InputError(path +
                         ": is a directory, not a regular file; a point cache reads "
                         "every frame file " +
                         range + " back");
  io::requireRegularFile(path, "mesh");  // a FIFO, a device: "is not a regular file"
  if (recordState(path, hasher.hash(o, f)) != RecordState::Current)
    throw io::InputError(path + ": not made from this scene as it is now (its record in " +
                         recordFolder(dir) +
                         " is missing or names another scene, version or size: cut short "
                         "or edited?); write it again (skelmorph run --skip-existing), then "
                         "skelmorph cache");
}

}  // namespace

CacheStats writeCaches(const Scene& s, const std::string& dir, bool skipExisting,
                       io::Interrupter* interrupter) {
  const std::vector<CacheOutput> caches = sequenceOutputs(s, dir);
  CacheStats stats;
  if (caches.empty()) return stats;
  const RecordHasher hasher(s);
  // Every frame file is there, whole and current, before anything is written.
  for (const CacheOutput& c : caches)
    if (c.format == io::Format::Pc2)  // each source once (its MDD, when any, follows it)
      for (int f = s.first; f <= s.last; ++f)
        requireCurrentFrame(s, hasher, dir, c.kind, c.tube, f);
  for (const CacheOutput& c : caches) {
    const std::string hash = hasher.cacheHash(c.kind, c.tube, c.format);
    if (skipExisting) {
      const RecordState state = recordState(c.path, hash);
      if (state == RecordState::Current) {
        ++stats.kept;
        continue;
      }
      if (state == RecordState::Stale) ++stats.stale;
    }
    io::checkInterrupt(interrupter);
    const std::string base = cacheFrame(s, dir, c.kind, c.tube, s.first).path;
    std::vector<morph::Vec3> first = cachePositions(cacheFrame(s, dir, c.kind, c.tube, s.first)),
                             read;  // frame 0 below
    skin::PointCacheInfo info;
    info.points = int(first.size());
    info.frames = s.last - s.first + 1;
    info.first = s.first;
    info.fps = s.fps;
    skin::writePointCache(
        c.path, info,
        [&](int k, std::vector<morph::Vec3>& points) {
          const Output o = cacheFrame(s, dir, c.kind, c.tube, s.first + k);
          const std::string& path = o.path;
          if (k > 0) read = cachePositions(o);  // an OBJ vertex not finite: named by line
          const std::vector<morph::Vec3>& m = k > 0 ? read : first;
          for (std::size_t v = 0; v < m.size(); ++v)
            if (!m[v].allFinite())
              throw io::InputError(path + ": vertex " + std::to_string(v + 1) +
                                   " is not finite (NaN or infinite coordinates); a point "
                                   "cache needs finite positions");
          if (m.size() != std::size_t(info.points))
            throw io::InputError(path + ": has " + std::to_string(m.size()) + " vertices, " + base +
                                 " has " + std::to_string(info.points) +
                                 "; a point cache needs the same topology on every frame");
          points = m;
        },
        interrupter);
    writeRecord(c.path, hash);  // after the file: a crash between leaves it stale
    ++stats.written;
  }
  return stats;
}

std::size_t writeCaches(const Scene& s, const std::string& dir, io::Interrupter* interrupter) {
  return writeCaches(s, dir, false, interrupter).written;
}

}  // namespace skelmorph::scene