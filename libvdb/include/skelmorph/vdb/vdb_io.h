// .vdb files: grids encoded in memory and written through io::AtomicFile, with a UUID
// derived from the content so that identical grids give identical files.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <openvdb/openvdb.h>

#include "skelmorph/io/interrupter.h"
#include "skelmorph/morph/axes.h"
#include "skelmorph/vdb/convolution.h"
#include "skelmorph/vdb/velocity.h"

namespace skelmorph::vdb {

/// Writes grids to a .vdb file (Blosc compression when OpenVDB has it), atomically. Throws
/// io::OutputError naming the path.
/// `interrupter` is polled every MiB written and every 64 leaves encoded (io::Interrupted:
/// nothing is left). The grids' transforms map into the files' axes `up` (withUpAxis; the
/// trees are shared, not changed): vector values must already be in those axes
/// (writeConvolution's velocity is).
void writeVdb(const std::string& path, const openvdb::GridPtrVec& grids,
              const io::Interrupter* interrupter = nullptr, morph::UpAxis up = morph::UpAxis::Z);

/// A convolution surface's .vdb file, as `run` and `convolve` write it: the `surface` and
/// `density` grids of `grids`, then a velocity grid named `velocity.name` over density's band
/// (velocityGrid) from `motion`, the skeleton curves with their velocities; empty `motion`
/// (curves that do not move) gives a velocity of zero (an empty grid of background zero).
/// Everything in the files' axes `up` (velocity.up is set from it). Throws as velocityGrid and
/// writeVdb do.
void writeConvolution(const std::string& path, const ConvolutionGrids& grids,
                      const std::vector<MovingCurve>& motion, VelocityOptions velocity,
                      morph::UpAxis up = morph::UpAxis::Z,
                      const io::Interrupter* interrupter = nullptr);

/// The float level-set grids of a .vdb file (read whole; other grids are stepped over, see
/// vdb_io.cpp). Throws io::InputError naming the path when it cannot be read or holds none,
/// and for a point grid in a file that does not record where it ends.
std::vector<openvdb::FloatGrid::Ptr> readLevelSets(const std::string& path);

}  // namespace skelmorph::vdb
