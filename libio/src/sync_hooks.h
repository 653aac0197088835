// The background sync's seams for the tests (libio/src: not installed, not the API).
#pragma once

#include <cstddef>

namespace skelmorph::io::detail {

/// How many background syncs the AtomicFiles of this process have started, and how many of
/// them have ended.
std::size_t backgroundSyncs();
std::size_t backgroundSyncsEnded();
/// The call a background sync makes on its descriptor (a duplicate of the temporary's):
/// fdatasync, unless a test puts one in its place that fails or takes long (the error's way
/// to the commit, a stop meanwhile: no real disk shows them on demand). Returns the one it
/// replaces.
using DataSync = int (*)(int fd);
DataSync replaceDataSync(DataSync sync);

}  // namespace skelmorph::io::detail
