// A count for the tests (libvdb/src: not installed, not the API).
#pragma once

#include <cstddef>

namespace skelmorph::vdb::detail {

/// How many grids writeVdb has encoded itself in this process (the others went to OpenVDB's
/// own writer, see vdb_io.cpp): the tests compare both with io::Stream's bytes.
std::size_t gridsEncodedHere();

}  // namespace skelmorph::vdb::detail
