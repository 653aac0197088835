// An AtomicFile written whole but not yet in place: what commit() does with it, now or on a
// CommitQueue's thread (internal to libio).
#pragma once

#include <string>

#include "skelmorph/io/interrupter.h"

namespace skelmorph::io::detail {

struct PendingFile {
  int fd = -1;       ///< the temporary, open, every byte written
  std::string tmp;   ///< its name
  std::string path;  ///< where it goes
  int slot = -1;     ///< its place in the registry of live temporaries
};

/// Syncs the file, then (unless `interrupter` asks to stop) closes and renames it into place;
/// every way frees its slot. Throws OutputError ("PATH: fsync failed: ...") or Interrupted
/// ("PATH: interrupted; not written") with the temporary removed.
void commitPending(PendingFile& file, const Interrupter* interrupter);
/// Closes and removes the temporary, frees its slot.
void discardPending(PendingFile& file) noexcept;

}  // namespace skelmorph::io::detail
