#include "skelmorph/scene/budget.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "skelmorph/scene/evaluate.h"
#include "skelmorph/skin/tube.h"
#include "skelmorph/vdb/convolution.h"

namespace skelmorph::scene {

double frameBytes(const Scene& s, const Timelines& timelines) {
  // Measured peaks (docs/reliability.md): an evaluated curve point with its frame and
  // scratch, a tube triangle built and written, a pixel of the preview, and what a small
  // frame takes besides (grids' trees, encoders: the creature scene's frame, 15 MB).
  constexpr double kCurvePoint = 100, kTubeTriangle = 41, kPixel = 64;
  constexpr double kFrame = 16 << 20;
  std::vector<double> frames{double(s.first), double(s.last)};
  for (const Skeleton& sk : s.skeletons)
    for (const Key& k : sk.keys)
      if (k.frame > s.first && k.frame < s.last) frames.push_back(k.frame);
  std::sort(frames.begin(), frames.end());
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  // A deformed mesh, the same on every frame: its positions and turned normals (and the
  // carriers' copies), and its file encoded from the template (the input's bytes, twice for
  // numbers written longer than the input's).
  constexpr double kDeformVertex = 96;
  double deformed = 0;
  for (const Deform& d : s.deforms)
    deformed += kDeformVertex * double(d.mesh->positions.size() + d.mesh->normals.size()) +
                2 * double(d.meshBytes);
  double most = 0;
  for (double f : frames) {
    const std::vector<morph::Curve> curves = evaluate(s, timelines, f);
    double bytes = kFrame + deformed;
    for (const morph::Curve& c : curves)
      bytes += kCurvePoint * double(c.points.size());
    for (const Tube& t : s.tubes)
      bytes += kTubeTriangle *
               double(skin::tubeSize(curves[t.skeleton].points.size(), t.options).triangles);
    for (const Convolution& c : s.convolutions)
      bytes += vdb::kBytesPerEstimatedVoxel *
               vdb::estimateActiveVoxels(convolutionCurves(c, curves), c.options);
    if (s.preview.enabled)
      bytes += kPixel * double(s.preview.render.width) * double(s.preview.render.height);
    most = std::max(most, bytes);
  }
  return most;
}

double cgroupMemoryLimit() {
  double limit = 0;
  auto consider = [&](const std::string& file) {
    std::ifstream in(file);
    std::string text;
    if (!(in >> text) || text == "max") return;  // v2 "max": no limit
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (*end != '\0' || !(v > 0) || v >= 0x1p60) return;  // v1 "unlimited" is about 2^63
    if (limit == 0 || v < limit) limit = v;
  };
  // The files at the root (a container sees its own cgroup there) ...
  consider("/sys/fs/cgroup/memory.max");
  consider("/sys/fs/cgroup/memory/memory.limit_in_bytes");
  // ... and the process's own cgroup and its ancestors: lines "0::PATH" (v2) and
  // "ID:CONTROLLERS:PATH" with `memory` among the controllers (v1).
  std::ifstream self("/proc/self/cgroup");
  for (std::string line; std::getline(self, line);) {
    const std::size_t a = line.find(':'), b = a == std::string::npos ? a : line.find(':', a + 1);
    if (b == std::string::npos) continue;
    const std::string id = line.substr(0, a), controllers = line.substr(a + 1, b - a - 1);
    std::string root, file;
    if (id == "0" && controllers.empty()) {
      root = "/sys/fs/cgroup";
      file = "memory.max";
    } else if (("," + controllers + ",").find(",memory,") != std::string::npos) {
      root = "/sys/fs/cgroup/memory";
      file = "memory.limit_in_bytes";
    } else {
      continue;
    }
    std::filesystem::path p = std::filesystem::path(line.substr(b + 1)).lexically_normal();
    for (int depth = 0; depth < 64 && !p.empty() && p != p.root_path();
         ++depth, p = p.parent_path())
      consider(root + p.string() + "/" + file);
  }
  return limit;
}

double memoryBudget() {
  double available = 0;
  std::ifstream meminfo("/proc/meminfo");
  for (std::string key; meminfo >> key;) {
    double kb = 0;
    meminfo >> kb;
    if (key == "MemAvailable:") available = kb * 1024;
    meminfo.ignore(64, '\n');
  }
  const double limit = cgroupMemoryLimit();
  if (limit > 0) available = std::min(available > 0 ? available : limit, limit);
  if (!(available > 0)) available = 4.0 * kGiB;  // unknown: assume a small machine
  return 0.8 * available;
}

std::string describeBytes(double bytes) {
  char buf[32];
  if (bytes >= kGiB)
    std::snprintf(buf, sizeof buf, "%.1f GiB", bytes / kGiB);
  else
    std::snprintf(buf, sizeof buf, "%.1f MiB", bytes / double(1 << 20));
  return buf;
}

}  // namespace skelmorph::scene