// Fuzz target: the bytes as a .vdb file (vdb::readLevelSets, through a scratch file), then
// what `skelmorph render` does with it: empty level sets skipped, the others framed by their
// active voxels and ray cast into an 8x8 image. Anything but an io::InputError is a bug, and
// so are a grid readLevelSets returns that is not a level set, and an image of the wrong size.
#include <cstddef>
#include <cstdint>
#include <string>

#include <openvdb/openvdb.h>

#include "fuzz_scratch.h"
#include "skelmorph/io/error.h"
#include "skelmorph/preview/render.h"
#include "skelmorph/vdb/vdb_io.h"

using namespace skelmorph;

// OpenVDB leaks the nodes it has built when a file turns out corrupt part-way through its
// tree (an exception out of readTopology): a leak inside libopenvdb, once per bad file, that
// LeakSanitizer would report on nearly every input. Leaks from any other code still count.
extern "C" const char* __lsan_default_suppressions() {
  return "leak:libopenvdb.so\n";
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool initialized = (openvdb::initialize(), true);
  (void)initialized;
  static const fuzz::Scratch scratch;
  const std::string path = scratch.write("grids.vdb", data, size);
  try {
    preview::Renderer r;
    skin::Vec3 lo = skin::Vec3::Constant(1.0), hi = skin::Vec3::Constant(-1.0);
    bool any = false;
    for (const openvdb::FloatGrid::Ptr& f : vdb::readLevelSets(path)) {
      if (!f || f->getGridClass() != openvdb::GRID_LEVEL_SET)
        fuzz::fail("readLevelSets returned a grid that is not a level set");
      if (f->tree().activeVoxelCount() == 0) continue;  // as cmd_render.cpp: shows nothing
      const openvdb::CoordBBox box = f->evalActiveVoxelBoundingBox();
      const openvdb::Vec3d a = f->indexToWorld(box.min()), b = f->indexToWorld(box.max());
      for (const openvdb::Vec3d& w : {a, b}) {
        const skin::Vec3 p(w.x(), w.y(), w.z());
        if (!p.allFinite()) return 0;  // as cmd_render.cpp: refused by name
        lo = any ? lo.cwiseMin(p) : p;
        hi = any ? hi.cwiseMax(p) : p;
        any = true;
      }
      r.addLevelSet(f);
    }
    if (!any) return 0;  // cmd_render.cpp: "its level sets are empty"
    preview::RenderOptions o;
    o.width = o.height = 8;
    const preview::Image img = r.render(preview::frameBounds(lo, hi, 35, 1.0), o);
    if (img.width != 8 || img.height != 8 || img.rgba.size() != 64 || img.z.size() != 64)
      fuzz::fail("the render is not 8 x 8 pixels");
  } catch (const io::InputError&) {  // bad input, said so: fine
  }
  return 0;
}
