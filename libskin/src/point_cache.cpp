#include "skelmorph/skin/point_cache.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>

#include "skelmorph/io/atomic_file.h"
#include "skelmorph/io/error.h"
#include "skelmorph/io/input.h"

namespace skelmorph::skin {
namespace {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "point caches assume a LE host");

template <class T>
void put(std::string& out, T v, bool bigEndian) {
  char b[sizeof v];
  std::memcpy(b, &v, sizeof v);
  if (bigEndian)
    for (std::size_t i = 0; i < sizeof v / 2; ++i)
      std::swap(b[i], b[sizeof v - 1 - i]);
  out.append(b, sizeof v);
}

template <class T>
T get(const std::string& in, std::size_t at, bool bigEndian) {
  char b[sizeof(T)];
  std::memcpy(b, in.data() + at, sizeof b);
  if (bigEndian)
    for (std::size_t i = 0; i < sizeof b / 2; ++i)
      std::swap(b[i], b[sizeof b - 1 - i]);
  T v;
  std::memcpy(&v, b, sizeof v);
  return v;
}

io::Format cacheFormat(const std::string& path) {
  return io::requireFormat(path, {io::Format::Pc2, io::Format::Mdd}, "point cache");
}

}  // namespace

void writePointCache(const std::string& path, const PointCacheInfo& info,
                     const std::function<void(int, std::vector<morph::Vec3>&)>& frame,
                     const io::Interrupter* interrupter) {
  const bool mdd = cacheFormat(path) == io::Format::Mdd;
  if (info.points <= 0 || info.frames <= 0)
    throw io::InputError(path + ": a point cache needs points and frames");
  io::AtomicFile file(path, interrupter);
  std::string block;
  if (mdd) {
    put(block, std::int32_t(info.frames), true);
    put(block, std::int32_t(info.points), true);
    for (int k = 0; k < info.frames; ++k)
      put(block, float((info.first + k) / info.fps), true);
  } else {
    block.append("POINTCACHE2\0", 12);
    put(block, std::int32_t(1), false);
    put(block, std::int32_t(info.points), false);
    put(block, float(info.first), false);
    put(block, 1.0f, false);
    put(block, std::int32_t(info.frames), false);
  }
  file.write(block);
  std::vector<morph::Vec3> points;
  for (int k = 0; k < info.frames; ++k) {
    io::checkInterrupt(interrupter);
    points.clear();
    frame(k, points);
    if (points.size() != std::size_t(info.points))
      throw io::InputError(path + ": frame " + std::to_string(info.first + k) + " has " +
                           std::to_string(points.size()) + " points, the cache " +
                           std::to_string(info.points));
    block.clear();
    for (const morph::Vec3& p : points)
      for (int c = 0; c < 3; ++c)
        put(block, float(p[c]), mdd);
    file.write(block);
  }
  file.commit();
}

PointCache readPointCache(const std::string& path) {
  const bool mdd = cacheFormat(path) == io::Format::Mdd;
  const std::string data = io::readFile(path, std::uintmax_t(1) << 40, "point cache");
  PointCache c;
  std::size_t at = 0;
  auto need = [&](std::size_t bytes) {
    if (data.size() < at + bytes) throw io::InputError(path + ": truncated point cache");
  };
  if (mdd) {
    need(8);
    c.info.frames = get<std::int32_t>(data, 0, true);
    c.info.points = get<std::int32_t>(data, 4, true);
    at = 8;
    if (c.info.frames <= 0 || c.info.points <= 0) throw io::InputError(path + ": bad MDD header");
    need(4 * std::size_t(c.info.frames));
    const float t0 = get<float>(data, at, true);
    if (c.info.frames > 1) {
      const float dt = get<float>(data, at + 4, true) - t0;
      c.info.fps = dt > 0 ? 1.0 / dt : 0;
      c.info.first = int(std::lround(t0 * c.info.fps));
    }
    at += 4 * std::size_t(c.info.frames);
  } else {
    need(32);
    if (std::memcmp(data.data(), "POINTCACHE2\0", 12) != 0)
      throw io::InputError(path + ": not a PC2 file (no POINTCACHE2 header)");
    c.info.points = get<std::int32_t>(data, 16, false);
    c.info.first = int(std::lround(get<float>(data, 20, false)));
    c.info.frames = get<std::int32_t>(data, 28, false);
    at = 32;
    if (c.info.frames <= 0 || c.info.points <= 0) throw io::InputError(path + ": bad PC2 header");
  }
  const std::size_t n = std::size_t(c.info.frames) * std::size_t(c.info.points) * 3;
  need(4 * n);
  if (data.size() != at + 4 * n) throw io::InputError(path + ": size does not match its header");
  c.xyz.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    c.xyz[i] = get<float>(data, at + 4 * i, mdd);
  return c;
}

}  // namespace skelmorph::skin