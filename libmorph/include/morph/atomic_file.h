// Files that appear whole or not at all: written to a temporary sibling, every write
// checked, synced, then renamed into place.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace morph {

/// A file written in pieces and put in place atomically. The data goes to
/// `PATH.tmp-PID-N` through a buffer; commit() flushes, syncs and renames it to PATH.
/// Destroyed without commit() (an exception, a cancelled frame) the temporary is removed.
/// A killed process leaves only its temporary, which `skelmorph run` removes next time.
/// Every failure (cannot create, disk full, size limit, rename) throws IoError naming PATH.
class AtomicFile {
 public:
  explicit AtomicFile(const std::string& path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(const void* data, std::size_t bytes);
  void write(std::string_view text) { write(text.data(), text.size()); }
  void commit();

 private:
  void flush();
  [[noreturn]] void fail(const char* step);

  std::string path_, tmp_;
  int fd_ = -1;
  std::vector<char> buffer_;
};

/// Writes `contents` to `path` atomically (an AtomicFile written at once).
void writeFileAtomic(const std::string& path, const std::string& contents);

}  // namespace morph
