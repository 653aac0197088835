// Input files: only regular files are read (a FIFO or a device would block or never end),
// with a size limit enforced while reading.
#pragma once

#include <cstdint>
#include <string>

namespace io {

/// Throws InputError unless `path` names a regular file (after symlinks): "PATH: no such
/// file", "PATH: is a directory, not a WHAT", "PATH: is not a regular file".
void requireRegularFile(const std::string& path, const std::string& what);

/// Reads a whole regular file of at most `maxBytes` (the limit is checked as it is read, so
/// a file that grows is refused too). Throws InputError naming the path.
std::string readFile(const std::string& path, std::uintmax_t maxBytes, const std::string& what);

}  // namespace io
