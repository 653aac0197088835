// An AtomicFile written whole but not yet in place: what commit() does with it, now or on a
// CommitQueue's thread (internal to libio).
#pragma once

#include <future>
#include <string>
#include <utility>

#include "skelmorph/io/commit_queue.h"
#include "skelmorph/io/interrupter.h"

namespace skelmorph::io::detail {

/// Starts a sync of `fd`'s data (AtomicFile's background sync) on a detached thread and a
/// descriptor of its own (a duplicate), so that the file can be closed and removed while it
/// runs: its errno, 0 when it succeeded. Not valid when no descriptor or thread could be had
/// (the commit's fsync then does it all).
std::future<int> startBackgroundSync(int fd);

struct PendingFile;
/// Closes and removes the temporary, frees its slot.
void discardPending(PendingFile& file) noexcept;

/// Owns its temporary: destroyed still holding it (never committed, a queue that could not
/// take it), it removes it. Moved, the source holds nothing.
struct PendingFile {
  int fd = -1;            ///< the temporary, open, every byte written
  std::string tmp;        ///< its name
  std::string path;       ///< where it goes
  int slot = -1;          ///< its place in the registry of live temporaries
  std::future<int> sync;  ///< its background sync, whose result is unread

  PendingFile() = default;
  PendingFile(int fd_, std::string tmp_, std::string path_, int slot_, std::future<int> sync_ = {})
      : fd(fd_),
        tmp(std::move(tmp_)),
        path(std::move(path_)),
        slot(slot_),
        sync(std::move(sync_)) {}
  PendingFile(PendingFile&& o) noexcept
      : fd(std::exchange(o.fd, -1)),
        tmp(std::move(o.tmp)),
        path(std::move(o.path)),
        slot(std::exchange(o.slot, -1)),
        sync(std::move(o.sync)) {}
  PendingFile& operator=(PendingFile&& o) noexcept {
    if (this != &o) {
      if (fd >= 0) discardPending(*this);
      fd = std::exchange(o.fd, -1);
      tmp = std::move(o.tmp);
      path = std::move(o.path);
      slot = std::exchange(o.slot, -1);
      sync = std::move(o.sync);
    }
    return *this;
  }
  PendingFile(const PendingFile&) = delete;
  PendingFile& operator=(const PendingFile&) = delete;
  ~PendingFile() {
    if (fd >= 0) discardPending(*this);
  }
};

/// Waits for its background sync (its failure is the commit's), syncs the file, then (unless
/// `interrupter` asks to stop, before the sync or after it) closes and renames it into place; every
/// way frees its slot. Throws OutputError ("PATH: fsync failed: ...") or Interrupted ("PATH:
/// interrupted; not written") with the temporary removed.
void commitPending(PendingFile& file, const Interrupter* interrupter);

}  // namespace skelmorph::io::detail

namespace skelmorph::io {

/// AtomicFile::commit() under DeferCommits: the file, written whole, handed to its batch (the
/// batch's one door for files; kept out of the installed commit_queue.h).
struct PendingCommits {
  static void commitLater(CommitQueue::Batch& batch, detail::PendingFile&& file);
};

}  // namespace skelmorph::io
