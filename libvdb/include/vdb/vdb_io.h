// .vdb files: grids encoded in memory and written through io::AtomicFile, with a UUID
// derived from the content so that identical grids give identical files.
#pragma once

#include <string>
#include <vector>

#include <openvdb/openvdb.h>

#include "io/interrupter.h"

namespace vdb {

/// Writes grids to a .vdb file (Blosc compression when OpenVDB has it), atomically. Throws
/// io::OutputError naming the path.
/// `interrupter` is polled every MiB written (io::Interrupted: nothing is left).
void writeVdb(const std::string& path, const openvdb::GridPtrVec& grids,
              const io::Interrupter* interrupter = nullptr);

/// The float level-set grids of a .vdb file (read whole; other grids are stepped over, see
/// vdb_io.cpp). Throws io::InputError naming the path when it cannot be read or holds none,
/// and for a point grid in a file that does not record where it ends.
std::vector<openvdb::FloatGrid::Ptr> readLevelSets(const std::string& path);

}  // namespace vdb
