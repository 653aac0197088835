#include "skelmorph/scene/caches.h"

#include <filesystem>

#include "skelmorph/io/error.h"
#include "skelmorph/io/input.h"
#include "skelmorph/preview/mesh_read.h"
#include "skelmorph/scene/frame_files.h"
#include "skelmorph/scene/record.h"
#include "skelmorph/skin/point_cache.h"

namespace skelmorph::scene {

namespace fs = std::filesystem;

std::vector<CacheOutput> sequenceOutputs(const Scene& s, const std::string& dir) {
  std::vector<CacheOutput> out;
  if (s.meshFormat == "stl") return out;
  for (std::size_t t = 0; t < s.tubes.size(); ++t) {
    out.push_back({int(t), io::Format::Pc2, (fs::path(dir) / (s.tubes[t].name + ".pc2")).string()});
    if (s.mdd)
      out.push_back(
          {int(t), io::Format::Mdd, (fs::path(dir) / (s.tubes[t].name + ".mdd")).string()});
  }
  return out;
}

namespace {

// Throws unless the frame file of tube `t` at frame f is there, a regular file, and current.
void requireCurrentFrame(const Scene& s, const RecordHasher& hasher, const std::string& dir, int t,
                         int f) {
  const std::string path = frameName(dir, s.tubes[t].name, f, s.meshFormat);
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
  const Output o{Output::Kind::TubeMesh, t, path, s.tubes[t].name, s.meshFormat};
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
  for (std::size_t t = 0; t < s.tubes.size(); ++t)
    for (int f = s.first; f <= s.last; ++f)
      requireCurrentFrame(s, hasher, dir, int(t), f);
  for (const CacheOutput& c : caches) {
    const std::string hash = hasher.cacheHash(c.tube, c.format);
    if (skipExisting) {
      const RecordState state = recordState(c.path, hash);
      if (state == RecordState::Current) {
        ++stats.kept;
        continue;
      }
      if (state == RecordState::Stale) ++stats.stale;
    }
    io::checkInterrupt(interrupter);
    const std::string& name = s.tubes[c.tube].name;
    const std::string base = frameName(dir, name, s.first, s.meshFormat);
    std::vector<morph::Vec3> first = preview::readMeshPositions(base), read;  // frame 0 below
    skin::PointCacheInfo info;
    info.points = int(first.size());
    info.frames = s.last - s.first + 1;
    info.first = s.first;
    info.fps = s.fps;
    skin::writePointCache(
        c.path, info,
        [&](int k, std::vector<morph::Vec3>& points) {
          const std::string path = frameName(dir, name, s.first + k, s.meshFormat);
          if (k > 0)
            read = preview::readMeshPositions(path);  // an OBJ vertex not finite: named by line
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