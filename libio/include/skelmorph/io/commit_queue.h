// The commits of atomic files (sync, then rename) on a thread of their own, so that the
// thread that wrote a file goes on computing while the disk takes it: a run's frames wait for
// no fsync (docs/architecture.md). Files appear in the order they were committed, each only whole.
#pragma once

#include <cstddef>
#include <exception>
#include <functional>
#include <memory>

#include "skelmorph/io/interrupter.h"

namespace skelmorph::io {

class AtomicFile;

/// One thread that commits, in order, what batches hand it: the files AtomicFile::commit()
/// defers (DeferCommits), and jobs to run after them (a file's record). The first failure of a
/// batch (a failed sync or rename, a job that throws) skips what that batch queued after it
/// (its files removed, never renamed), and the batch's end hears of it; other batches go on.
/// With an interrupter, a stop is seen before each file: the queue then removes the
/// temporaries instead, and the batches hear Interrupted. Destroyed, it first finishes (drain).
class CommitQueue {
  struct Impl;
  friend struct PendingCommits;

 public:
  /// A batch of work (a frame's files), used by the thread that made it until end().
  class Batch {
   public:
    /// Runs `job` on the queue's thread once everything the batch queued before is done;
    /// skipped after a failure of the batch (an exception from it is one).
    void then(std::function<void()> job);
    /// Closes the batch: `done` runs on the queue's thread after all of it, with its first
    /// failure (nullptr: every file in place, every job run). Called once, last. An exception
    /// out of `done` comes out of the queue's next drain(). Neither a job nor `done` may queue
    /// more work (std::logic_error: the queue's thread would wait for itself).
    void end(std::function<void(std::exception_ptr)> done);

   private:
    friend class CommitQueue;
    friend struct PendingCommits;  // libio/src/pending_file.h: AtomicFile::commit() deferred
    struct State;
    Batch(Impl* queue, std::shared_ptr<State> state);
    Impl* queue_;
    std::shared_ptr<State> state_;
  };

  /// `maxQueued`: the files and jobs waiting at most; a batch that would add one more waits
  /// (each waiting file holds an open descriptor and its data in the page cache).
  explicit CommitQueue(const Interrupter* interrupter = nullptr, std::size_t maxQueued = 64);
  ~CommitQueue();
  CommitQueue(const CommitQueue&) = delete;
  CommitQueue& operator=(const CommitQueue&) = delete;

  Batch batch();
  /// Waits until everything queued so far is done; rethrows the first exception a batch's
  /// `done` let out since the last drain().
  void drain();

 private:
  std::unique_ptr<Impl> impl_;
};

/// While alive, AtomicFile::commit() on this thread hands the file, written whole, to `batch`
/// instead of syncing and renaming it itself (the file appears later, on the queue's thread;
/// its failures reach the batch's end). Nested scopes restore the one before.
class DeferCommits {
 public:
  explicit DeferCommits(CommitQueue::Batch& batch);
  ~DeferCommits();
  DeferCommits(const DeferCommits&) = delete;
  DeferCommits& operator=(const DeferCommits&) = delete;

  /// The batch of this thread's innermost scope, or nullptr.
  static CommitQueue::Batch* current();

 private:
  CommitQueue::Batch* previous_;
};

}  // namespace skelmorph::io
