// Files that appear whole or not at all: written to a temporary sibling, every write checked,
// synced, then renamed into place. Every output file of skelmorph goes through this.
#pragma once

#include <chrono>
#include <cstddef>
#include <future>
#include <string>
#include <string_view>
#include <vector>

#include "skelmorph/io/interrupter.h"

namespace skelmorph::io {

/// A file written in pieces and put in place atomically. The data goes through a buffer to
/// the temporary `temporaryName(PATH)`; commit() flushes, syncs and renames it to PATH.
/// Destroyed without commit() (an exception, a cancelled frame) the temporary is removed.
/// Every failure (cannot create, disk full, size limit, rename) throws OutputError naming PATH.
/// With an interrupter, every flush (1 MiB) and the commit poll it: a stop removes the
/// temporary and throws Interrupted, so a long write stops at once and leaves nothing.
/// Every 8 MiB written the disk is asked to start writing them back (sync_file_range, not
/// waiting), and once 32 MiB more are written than when the last background sync started, a
/// new one syncs what is written so far (fdatasync on a thread and a descriptor of its own,
/// one at a time, skipped while one runs), so that the sync of commit() waits for the file's
/// tail, not for the whole of it (on a virtual disk the host's cache too). A stop or a failure
/// does not wait for it. What such a sync reports is the file's: the kernel reports a failed
/// writeback to one sync only, so a failed one fails the next write that would start another
/// or the commit ("PATH: fsync failed: ..."), whatever the commit's own fsync says.
class AtomicFile {
 public:
  explicit AtomicFile(const std::string& path, const Interrupter* interrupter = nullptr);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(const void* data, std::size_t bytes);
  void write(std::string_view text) { write(text.data(), text.size()); }
  /// Replaces `bytes` bytes already written, from byte `offset` of the file on (a header
  /// field known only at the end); throws OutputError past what was written.
  void overwrite(std::size_t offset, const void* data, std::size_t bytes);
  void commit();
  const std::string& path() const { return path_; }

 private:
  void flush();
  void writeAll(const char* data, std::size_t bytes);  // to the file, polling the interrupter
  [[noreturn]] void fail(const char* step);
  void checkStop();
  void startSync();  // the background sync of what is written so far, unless one is running
  void discard();    // closes and removes the temporary (a failure or a stop), not waiting

  std::string path_, tmp_;
  const Interrupter* interrupter_;
  int fd_ = -1;
  std::size_t written_ = 0;  // bytes sent to the file so far
  std::size_t queued_ = 0;   // of those, the bytes whose writeback to the disk has been started
  std::size_t synced_ = 0;   // the bytes written when the last background sync started
  std::future<int> sync_;    // that sync's errno (0: it succeeded), until it is read
  bool committing_ = false;  // commit()'s last flush starts no sync (it would only wait for it)
  int slot_ = -1;            // in the registry of live temporaries (removeLiveTemporaries)
  std::vector<char> buffer_;
};

/// Removes the temporary of every AtomicFile of this process that is open now, for a signal
/// handler that ends the process at once (`_exit`): async-signal-safe (lock-free atomics,
/// nanosleep and unlink() only). AtomicFiles register their temporary in a fixed table (256
/// paths of up to 4095 bytes; one that does not fit is left to the next run's
/// removeDeadTemporaries) while creating it with SIGINT and SIGTERM blocked; once this has
/// been called no AtomicFile creates its temporary (its thread waits for the process's end).
/// Returns how many temporaries it removed.
int removeLiveTemporaries() noexcept;

/// Writes `contents` to `path` atomically (an AtomicFile written at once).
void writeFileAtomic(const std::string& path, std::string_view contents,
                     const Interrupter* interrupter = nullptr);

/// Throws OutputError "PATH: cannot write: REASON" unless an AtomicFile could be made for
/// PATH: its folder exists, is a folder and is writable, and PATH is not a folder nor a
/// read-only file ("PATH: is read-only; not replaced"; AtomicFile refuses those too). For
/// commands with several outputs, to check every one before any work or any file is written.
void requireWritableOutput(const std::string& path);

/// The one pattern of skelmorph's temporaries: `PATH.skelmorph-tmp.HOST.PID.RANDOM`, with
/// this host's name, this process's id and 16 random hex digits (unique across the machines
/// that share a folder).
std::string temporaryName(const std::string& path);

/// What a file name says when it is one of skelmorph's temporaries.
struct TemporaryInfo {
  std::string target;  ///< the file name it would have been renamed to
  std::string host;
  long pid = 0;
};
/// Parses a file name (no folder) of the temporary pattern exactly; false for anything else.
bool parseTemporaryName(const std::string& fileName, TemporaryInfo& info);

/// A temporary not written for this long is abandoned, whatever host wrote it: a writer
/// opens its temporary only once the data is computed and writes it at least every 1 MiB,
/// so no live writer leaves one untouched for a day (docs/farm.md).
inline constexpr std::chrono::hours kAbandonedTemporaryAge{24};

/// Removes from `dir` the temporaries that belong to no running writer: skelmorph's exact
/// pattern, and either written on this host by a process that no longer exists, or last
/// modified more than kAbandonedTemporaryAge ago (any host: a node that died with a shared
/// folder). Others' files and recent temporaries of other hosts or of live writers are left
/// alone. Returns how many it removed.
std::size_t removeDeadTemporaries(const std::string& dir);

/// This machine's host name as used in temporaries (letters, digits, '-' and '.').
const std::string& hostName();

}  // namespace skelmorph::io