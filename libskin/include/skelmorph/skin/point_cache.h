// Point caches: the positions of a mesh's vertices on every frame of a sequence whose
// topology does not change (a tube), one file that Blender's stock Mesh Cache modifier,
// Houdini, Maya and 3ds Max read as one animated object on a base mesh.
//   PC2: "POINTCACHE2\0", int32 version 1, int32 points, float32 start frame, float32
//        sample rate (frames per sample), int32 samples, then float32 x y z, little endian.
//   MDD: int32 frames, int32 points, float32 time of each frame (seconds), then float32
//        x y z per frame, all big endian.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "skelmorph/io/format.h"
#include "skelmorph/io/interrupter.h"
#include "skelmorph/morph/curve.h"

namespace skelmorph::skin {

struct PointCacheInfo {
  int points = 0;   ///< vertices of the base mesh
  int frames = 0;   ///< samples, one a frame
  int first = 1;    ///< the first frame's number (PC2 start frame; MDD time first / fps)
  double fps = 24;  ///< frames per second: MDD times are frame / fps seconds
};

/// Writes a .pc2 or .mdd file (by extension, any case) atomically, frame after frame:
/// `frame(k, points)` fills frame k's (0-based) `info.points` positions, world units.
/// Throws io::InputError (a wrong extension, a frame of another size) or io::OutputError.
void writePointCache(const std::string& path, const PointCacheInfo& info,
                     const std::function<void(int, std::vector<morph::Vec3>&)>& frame,
                     const io::Interrupter* interrupter = nullptr);

/// A point cache read whole (tests, tools): info and frames * points positions.
struct PointCache {
  PointCacheInfo info;
  std::vector<float> xyz;  ///< frame-major, 3 floats a point
};
/// Reads a .pc2 or .mdd file; throws io::InputError naming the path when it is malformed.
PointCache readPointCache(const std::string& path);

}  // namespace skelmorph::skin