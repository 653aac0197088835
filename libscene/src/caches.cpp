#include "scene/caches.h"

#include <filesystem>

#include "io/error.h"
#include "preview/mesh_read.h"
#include "scene/outputs.h"
#include "skin/point_cache.h"

namespace scene {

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

std::size_t writeCaches(const Scene& s, const std::string& dir, io::Interrupter* interrupter) {
  const std::vector<CacheOutput> caches = sequenceOutputs(s, dir);
  // Every frame file is there before anything is written.
  for (const CacheOutput& c : caches)
    for (int f = s.first; f <= s.last; ++f) {
      const std::string path = frameName(dir, s.tubes[c.tube].name, f, s.meshFormat);
      if (!fs::is_regular_file(path))
        throw io::InputError(path + ": missing; a point cache needs every frame " +
                             std::to_string(s.first) + "-" + std::to_string(s.last) +
                             " (run the missing frames, then skelmorph cache)");
    }
  std::size_t written = 0;
  for (const CacheOutput& c : caches) {
    const std::string& name = s.tubes[c.tube].name;
    const std::string base = frameName(dir, name, s.first, s.meshFormat);
    skin::PointCacheInfo info;
    info.points = int(preview::readMesh(base).vertices);
    info.frames = s.last - s.first + 1;
    info.first = s.first;
    info.fps = s.fps;
    skin::Mesh m;
    skin::writePointCache(
        c.path, info,
        [&](int k, std::vector<morph::Vec3>& points) {
          const std::string path = frameName(dir, name, s.first + k, s.meshFormat);
          preview::readMesh(path, &m);
          if (m.positions.size() != std::size_t(info.points))
            throw io::InputError(path + ": has " + std::to_string(m.positions.size()) +
                                 " vertices, " + base + " has " + std::to_string(info.points) +
                                 "; a point cache needs the same topology on every frame");
          points = m.positions;
        },
        interrupter);
    ++written;
  }
  return written;
}

}  // namespace scene
