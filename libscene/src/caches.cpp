#include "skelmorph/scene/caches.h"

#include <filesystem>
#include <optional>

#include "skelmorph/io/error.h"
#include "skelmorph/io/input.h"
#include "skelmorph/preview/mesh_read.h"
#include "skelmorph/scene/deform.h"
#include "skelmorph/scene/evaluate.h"
#include "skelmorph/scene/frame_files.h"
#include "skelmorph/scene/record.h"
#include "skelmorph/scene/run.h"
#include "skelmorph/skin/point_cache.h"

namespace skelmorph::scene {

namespace fs = std::filesystem;

std::vector<CacheOutput> sequenceOutputs(const Scene& s, const std::string& dir) {
  std::vector<CacheOutput> out;
  auto add = [&](Output::Kind kind, std::size_t i, const std::string& name, bool pc2, bool mdd) {
    if (pc2)
      out.push_back({int(i), io::Format::Pc2, (fs::path(dir) / (name + ".pc2")).string(), kind});
    if (mdd)
      out.push_back({int(i), io::Format::Mdd, (fs::path(dir) / (name + ".mdd")).string(), kind});
  };
  if (s.meshFormat != "stl")
    for (std::size_t t = 0; t < s.tubes.size(); ++t)
      add(Output::Kind::TubeMesh, t, s.tubes[t].name, true, s.mdd);
  for (std::size_t i = 0; i < s.deforms.size(); ++i) {
    const Deform& d = s.deforms[i];
    add(Output::Kind::DeformMesh, i, d.name, d.pc2, d.listed ? d.mdd : s.mdd);
  }
  return out;
}

namespace {

// The frame file a tube's cache reads at frame f.
Output cacheFrame(const Scene& s, const std::string& dir, Output::Kind kind, int index, int f) {
  const std::string& name = s.tubes[index].name;
  return {kind, index, frameName(dir, name, f, s.meshFormat), name, s.meshFormat};
}

// A tube cache's frame f: its frame file's positions, in file order and axes.
struct TubeFrames {
  const Scene& s;
  const std::string& dir;
  const CacheOutput& c;
  std::vector<morph::Vec3> first = preview::readMeshPositions(path(s.first));
  std::string path(int f) const { return cacheFrame(s, dir, c.kind, c.tube, f).path; }
  std::vector<morph::Vec3> positions(int f) const {
    return f == s.first ? first : preview::readMeshPositions(path(f));
  }
  std::string where(int f) const { return path(f); }
};

// A [[deform]] cache's frame f, computed as the run computes its frame files (the skeleton's
// curve on the frame, the binding deformed), in the files' axes: the values its frame files
// read back (text: shortest round-trip doubles or the input's own text; PLY floats: the same
// float in the cache), so the cache does not need them (`formats = ["pc2"]` writes none).
struct DeformFrames {
  const PreparedScene& p;
  const CacheOutput& c;
  const io::Interrupter* interrupter;
  std::vector<morph::Vec3> positions(int f) const {
    const Scene& s = p.scene;
    const Deform& d = s.deforms[std::size_t(c.tube)];
    const morph::Curve curve = std::move(evaluate(s, p.timelines, f)[std::size_t(d.skeleton)]);
    DeformedMesh m = deformMesh(s, d, *p.deforms[std::size_t(c.tube)], curve, interrupter);
    for (morph::Vec3& v : m.positions)
      v = morph::toUpAxis(v, s.up);
    return std::move(m.positions);
  }
  std::string where(int f) const {
    return c.path + ": deform '" + p.scene.deforms[std::size_t(c.tube)].name + "' at frame " +
           std::to_string(f);
  }
};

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

// One cache from `frames` (TubeFrames or DeformFrames): every frame's positions, the same
// count on every frame.
template <class Frames>
void writeCache(const Scene& s, const CacheOutput& c, const Frames& frames, const std::string& base,
                io::Interrupter* interrupter) {
  std::vector<morph::Vec3> first = frames.positions(s.first);
  skin::PointCacheInfo info;
  info.points = int(first.size());
  info.frames = s.last - s.first + 1;
  info.first = s.first;
  info.fps = s.fps;
  skin::writePointCache(
      c.path, info,
      [&](int k, std::vector<morph::Vec3>& points) {
        // a tube's OBJ vertex not finite: named by line by its reader
        points = k == 0 ? first : frames.positions(s.first + k);
        const std::string at = frames.where(s.first + k);
        for (std::size_t v = 0; v < points.size(); ++v)
          if (!points[v].allFinite())
            throw io::InputError(at + ": vertex " + std::to_string(v + 1) +
                                 " is not finite (NaN or infinite coordinates); a point "
                                 "cache needs finite positions");
        if (points.size() != std::size_t(info.points))
          throw io::InputError(at + ": has " + std::to_string(points.size()) + " vertices, " +
                               base + " has " + std::to_string(info.points) +
                               "; a point cache needs the same topology on every frame");
      },
      interrupter);
}

}  // namespace

CacheStats writeCaches(const Scene& s, const std::string& dir, bool skipExisting,
                       io::Interrupter* interrupter, const PreparedScene* prepared) {
  const std::vector<CacheOutput> caches = sequenceOutputs(s, dir);
  CacheStats stats;
  if (caches.empty()) return stats;
  const RecordHasher hasher(s);
  // Every tube frame file is there, whole and current, before anything is written.
  for (const CacheOutput& c : caches)
    if (c.format == io::Format::Pc2 && c.kind == Output::Kind::TubeMesh)  // each source once
      for (int f = s.first; f <= s.last; ++f)
        requireCurrentFrame(s, hasher, dir, c.kind, c.tube, f);
  std::optional<PreparedScene> own;  // for the deforms' caches, when the caller has none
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
    if (c.kind == Output::Kind::TubeMesh) {
      const TubeFrames frames{s, dir, c};
      writeCache(s, c, frames, frames.where(s.first), interrupter);
    } else {
      if (!prepared) prepared = &own.emplace(prepare(s, interrupter));
      const DeformFrames frames{*prepared, c, interrupter};
      writeCache(s, c, frames, frames.where(s.first), interrupter);
    }
    writeRecord(c.path, hash);  // after the file: a crash between leaves it stale
    ++stats.written;
  }
  return stats;
}

std::size_t writeCaches(const Scene& s, const std::string& dir, io::Interrupter* interrupter) {
  return writeCaches(s, dir, false, interrupter, nullptr).written;
}

}  // namespace skelmorph::scene