#include "skelmorph/io/commit_queue.h"

#include <condition_variable>
#include <deque>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>

#include "pending_file.h"
#include "skelmorph/io/error.h"

namespace skelmorph::io {

struct CommitQueue::Batch::State {
  std::exception_ptr error;  // the batch's first failure; read and written on the queue's thread
};

struct CommitQueue::Impl {
  // A file to put in place, a job, or a batch's end.
  struct Item {
    std::shared_ptr<Batch::State> batch;
    detail::PendingFile file;  // fd >= 0: a file
    std::function<void()> job;
    std::function<void(std::exception_ptr)> done;
  };

  const Interrupter* interrupter;
  std::size_t maxQueued;
  std::mutex lock;
  std::condition_variable changed;
  std::deque<Item> items;
  bool busy = false, closing = false;
  std::exception_ptr lost;  // the first exception a batch's end let out, for drain()
  std::thread thread;

  void push(Item&& item) {
    // The queue's own thread would wait for itself: a job or an end that queues more.
    if (std::this_thread::get_id() == thread.get_id())
      throw std::logic_error("io::CommitQueue: work queued from the queue's own thread");
    std::unique_lock<std::mutex> hold(lock);
    changed.wait(hold, [&] { return items.size() < maxQueued; });
    items.push_back(std::move(item));
    changed.notify_all();
  }

  void run(Item& item) {
    Batch::State& batch = *item.batch;
    if (item.file.fd >= 0) {
      if (batch.error) return detail::discardPending(item.file);
      try {
        detail::commitPending(item.file, interrupter);
      } catch (...) {
        batch.error = std::current_exception();
      }
    } else if (item.job) {
      if (batch.error) return;
      try {
        item.job();
      } catch (...) {
        batch.error = std::current_exception();
      }
    } else if (item.done) {
      try {
        item.done(batch.error);
      } catch (...) {  // nobody to tell on this thread: the next drain() throws it
        std::lock_guard<std::mutex> hold(lock);
        if (!lost) lost = std::current_exception();
      }
    }
  }

  void work() {
    std::unique_lock<std::mutex> hold(lock);
    for (;;) {
      changed.wait(hold, [&] { return !items.empty() || closing; });
      if (items.empty()) return;  // closing, and nothing left
      Item item = std::move(items.front());
      items.pop_front();
      busy = true;
      changed.notify_all();  // room for a waiting batch
      hold.unlock();
      run(item);
      hold.lock();
      busy = false;
      changed.notify_all();  // for drain()
    }
  }
};

CommitQueue::Batch::Batch(Impl* queue, std::shared_ptr<State> state)
    : queue_(queue), state_(std::move(state)) {}

void CommitQueue::Batch::then(std::function<void()> job) {
  Impl::Item item;
  item.batch = state_;
  item.job = std::move(job);
  queue_->push(std::move(item));
}

void CommitQueue::Batch::end(std::function<void(std::exception_ptr)> done) {
  Impl::Item item;
  item.batch = state_;
  item.done = done ? std::move(done) : [](std::exception_ptr) {};
  queue_->push(std::move(item));
}

void PendingCommits::commitLater(CommitQueue::Batch& batch, detail::PendingFile&& file) {
  CommitQueue::Impl::Item item;
  item.batch = batch.state_;
  item.file = std::move(file);
  file.fd = -1;
  file.slot = -1;
  batch.queue_->push(std::move(item));
}

CommitQueue::CommitQueue(const Interrupter* interrupter, std::size_t maxQueued)
    : impl_(std::make_unique<Impl>()) {
  impl_->interrupter = interrupter;
  impl_->maxQueued = maxQueued > 0 ? maxQueued : 1;
  impl_->thread = std::thread([this] { impl_->work(); });
}

CommitQueue::~CommitQueue() {
  {
    std::lock_guard<std::mutex> hold(impl_->lock);
    impl_->closing = true;
  }
  impl_->changed.notify_all();
  impl_->thread.join();  // every item is done first
}

CommitQueue::Batch CommitQueue::batch() {
  return Batch(impl_.get(), std::make_shared<Batch::State>());
}

void CommitQueue::drain() {
  std::unique_lock<std::mutex> hold(impl_->lock);
  impl_->changed.wait(hold, [&] { return impl_->items.empty() && !impl_->busy; });
  if (std::exception_ptr lost = std::exchange(impl_->lost, nullptr)) std::rethrow_exception(lost);
}

namespace {
thread_local CommitQueue::Batch* tDeferred = nullptr;
}

DeferCommits::DeferCommits(CommitQueue::Batch& batch) : previous_(tDeferred) {
  tDeferred = &batch;
}

DeferCommits::~DeferCommits() {
  tDeferred = previous_;
}

CommitQueue::Batch* DeferCommits::current() {
  return tDeferred;
}

}  // namespace skelmorph::io
