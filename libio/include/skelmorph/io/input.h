// Input files: only regular files are read (a FIFO or a device would block or never end),
// with a size limit enforced while reading.
#pragma once

#include <cstdint>
#include <istream>
#include <memory>
#include <string>

namespace skelmorph::io {

/// Throws InputError "WHAT: embedded null byte (byte N of 'PATH...')" when `path` holds a NUL
/// byte: the system would read it only up to that byte, another file than the one named
/// (Python's open() refuses such paths alike). For paths that come from strings that can hold
/// one (Python's str, TOML's "\u0000"); argv cannot.
void requireNoNulByte(const std::string& path, const std::string& what);

/// Throws InputError unless `path` names a regular file (after symlinks): "PATH: no such
/// file", "PATH: is a directory, not a WHAT", "PATH: is not a regular file", and a path with a
/// NUL byte (requireNoNulByte).
void requireRegularFile(const std::string& path, const std::string& what);

/// True when `path` names a regular file (after symlinks); never opens it.
bool isRegularFile(const std::string& path);

/// A regular file open for reading. Refused before it is opened unless stat says it is a
/// regular file (requireRegularFile), then opened with O_NONBLOCK, so that a FIFO put in its
/// place meanwhile cannot block the open, and refused again unless fstat says the file
/// opened is regular. An open cut short by a signal (EINTR: the handlers do not restart
/// calls) is retried. Throws InputError naming the path.
class InputFile {
 public:
  InputFile(const std::string& path, const std::string& what);
  ~InputFile();
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;
  std::istream& stream() { return *in_; }
  /// The size fstat gave when it was opened.
  std::uintmax_t size() const { return size_; }

 private:
  int fd_ = -1;
  std::uintmax_t size_ = 0;
  std::unique_ptr<std::streambuf> buf_;
  std::unique_ptr<std::istream> in_;
};

/// Reads a whole regular file of at most `maxBytes` (the limit is checked as it is read, so
/// a file that grows is refused too). Throws InputError naming the path.
std::string readFile(const std::string& path, std::uintmax_t maxBytes, const std::string& what);

}  // namespace skelmorph::io