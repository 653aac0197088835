#include "skelmorph/io/atomic_file.h"

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <future>
#include <random>
#include <thread>

#include "pending_file.h"
#include "skelmorph/io/commit_queue.h"
#include "skelmorph/io/error.h"
#include "sync_hooks.h"

namespace skelmorph::io {
namespace {

constexpr std::size_t kBufferBytes = std::size_t(1) << 20;
// How much is written before its writeback is started: large enough that a small file is
// only synced once, at its commit.
constexpr std::size_t kWritebackBytes = std::size_t(8) << 20;
// How much more is written before a background sync: the disk's own cache (a virtual disk's,
// the host's) is written out while the rest is encoded, not all of it in commit()'s fsync.
constexpr std::size_t kSyncBytes = std::size_t(32) << 20;
constexpr const char* kMarker = ".skelmorph-tmp.";

std::atomic<std::size_t> gBackgroundSyncs{0}, gBackgroundSyncsEnded{0};
std::atomic<detail::DataSync> gDataSync{::fdatasync};

bool hostChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' ||
         c == '.';
}

}  // namespace

const std::string& hostName() {
  static const std::string name = [] {
    char buf[256] = {};
    std::string h = ::gethostname(buf, sizeof buf - 1) == 0 ? buf : "";
    for (char& c : h)
      if (!hostChar(c)) c = '-';
    return h.empty() ? std::string("localhost") : h;
  }();
  return name;
}

std::string temporaryName(const std::string& path) {
  static std::atomic<std::uint64_t> counter{0};
  thread_local std::mt19937_64 random{std::random_device{}() ^ (std::uint64_t(::getpid()) << 32) ^
                                      counter++};
  char tail[64];
  std::snprintf(tail, sizeof tail, ".%ld.%016llx", long(::getpid()),
                static_cast<unsigned long long>(random()));
  return path + kMarker + hostName() + tail;
}

bool parseTemporaryName(const std::string& name, TemporaryInfo& info) {
  const std::size_t at = name.rfind(kMarker);
  if (at == std::string::npos || at == 0) return false;
  const std::string rest = name.substr(at + std::strlen(kMarker));  // HOST.PID.RANDOM
  const std::size_t r = rest.rfind('.');
  if (r == std::string::npos || r == 0 || rest.size() - r - 1 != 16) return false;
  for (std::size_t i = r + 1; i < rest.size(); ++i)
    if (!std::isxdigit(static_cast<unsigned char>(rest[i]))) return false;
  const std::size_t p = rest.rfind('.', r - 1);
  if (p == std::string::npos || p == 0 || p + 1 == r) return false;
  long pid = 0;
  for (std::size_t i = p + 1; i < r; ++i) {
    if (rest[i] < '0' || rest[i] > '9' || pid > 1'000'000'000) return false;
    pid = pid * 10 + (rest[i] - '0');
  }
  for (std::size_t i = 0; i < p; ++i)
    if (!hostChar(rest[i])) return false;
  if (pid <= 0) return false;
  info.target = name.substr(0, at);
  info.host = rest.substr(0, p);
  info.pid = pid;
  return true;
}

std::size_t removeDeadTemporaries(const std::string& dir) {
  namespace fs = std::filesystem;
  std::size_t removed = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    TemporaryInfo t;
    std::error_code fe;
    if (!e.is_regular_file(fe) || !parseTemporaryName(e.path().filename().string(), t)) continue;
    const auto written = e.last_write_time(fe);
    const bool abandoned =
        !fe && fs::file_time_type::clock::now() - written > kAbandonedTemporaryAge;
    if (!abandoned) {
      if (t.host != hostName()) continue;  // another machine's, recently written: may be live
      if (::kill(pid_t(t.pid), 0) == 0 || errno != ESRCH) continue;  // alive (or not ours)
    }
    if (fs::remove(e.path(), fe)) ++removed;
  }
  return removed;
}

namespace {

// The registry of live temporaries that removeLiveTemporaries() unlinks from a signal
// handler: fixed slots, each a path buffer and a state. A writer, with SIGINT and SIGTERM
// blocked in its thread, claims a free slot, copies its temporary's name (opening), creates the
// file, and marks it open. The handler first sets gDying: a writer that claims a slot after
// that sees it and creates nothing; one that claimed before is seen by the handler's scan,
// which waits for it to finish creating. The handler reads only open slots' buffers, and a
// slot it took is never reused (the process is ending).
enum SlotState : int { kFree, kOpening, kOpen, kTaken };
constexpr int kSlots = 256;
constexpr std::size_t kSlotPath = 4096;
// Every member initialized, so the table is constant-initialized (zeros in .bss, touched
// only where used): with `path` left uninitialized the compiler made a dynamic initializer
// that wrote each slot's state at start-up, 256 pages faulted in by every process (1 MB;
// 255 of the 1,238 page faults of `skelmorph --help`).
struct Slot {
  std::atomic<int> state{kFree};
  char path[kSlotPath] = {};
};
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs lock-free atomics");
Slot gSlots[kSlots];
std::atomic<int> gDying{0};

int claimSlot(const std::string& tmp) {
  if (tmp.size() >= kSlotPath) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = kFree;
    if (gSlots[i].state.compare_exchange_strong(expected, kOpening)) {
      std::memcpy(gSlots[i].path, tmp.c_str(), tmp.size() + 1);
      return i;
    }
  }
  return -1;  // full: left to removeDeadTemporaries
}

void setSlot(int slot, int from, int to) {
  if (slot >= 0) gSlots[slot].state.compare_exchange_strong(from, to);  // kTaken stays
}

// Creates the temporary `tmp` registered in a slot (returned in `slot`); the open()'s result.
int createRegistered(const std::string& tmp, int& slot) {
  sigset_t stops, old;
  sigemptyset(&stops);
  sigaddset(&stops, SIGINT);
  sigaddset(&stops, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stops, &old);  // the handler never runs between claim and mark
  slot = claimSlot(tmp);
  if (gDying.load()) {  // a handler is removing the temporaries and ending the process
    setSlot(slot, kOpening, kFree);
    for (;;)
      ::pause();
  }
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  const int err = errno;
  setSlot(slot, kOpening, fd >= 0 ? kOpen : kFree);
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  errno = err;
  return fd;
}

// A file the user made read-only (no write permission for its owner) is kept, even where the
// folder would let a rename replace it (and for root, whom access() never refuses).
void refuseReadOnly(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && !(st.st_mode & S_IWUSR))
    throw OutputError(path + ": is read-only; not replaced (make it writable or remove it)");
}

}  // namespace

int removeLiveTemporaries() noexcept {
  gDying.store(1);
  int removed = 0;
  for (Slot& s : gSlots) {
    const timespec tick{0, 10'000};  // 10 us, for at most a second: a file being created
    for (int k = 0; k < 100'000 && s.state.load() == kOpening; ++k)
      ::nanosleep(&tick, nullptr);
    int expected = kOpen;
    if (s.state.compare_exchange_strong(expected, kTaken) && ::unlink(s.path) == 0) ++removed;
  }
  return removed;
}

void requireWritableOutput(const std::string& path) {
  std::string dir = std::filesystem::path(path).parent_path().string();
  if (dir.empty()) dir = ".";
  auto refuse = [&](int err) { throw OutputError(path + ": cannot write: " + std::strerror(err)); };
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0) refuse(errno);
  if (!S_ISDIR(st.st_mode)) refuse(ENOTDIR);
  if (::access(dir.c_str(), W_OK | X_OK) != 0) refuse(errno);
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) refuse(EISDIR);
  refuseReadOnly(path);
}

AtomicFile::AtomicFile(const std::string& path, const Interrupter* interrupter)
    : path_(path), tmp_(temporaryName(path)), interrupter_(interrupter) {
  refuseReadOnly(path);
  fd_ = createRegistered(tmp_, slot_);
  if (fd_ < 0) throw OutputError(path + ": cannot write: " + std::strerror(errno));
  buffer_.reserve(kBufferBytes);
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) discard();
  setSlot(slot_, kOpen, kFree);
}

void AtomicFile::discard() {
  if (fd_ >= 0) ::close(fd_);  // a background sync has a descriptor of its own
  fd_ = -1;
  ::unlink(tmp_.c_str());
  sync_ = {};  // not waited for: the thread ends by itself
}

void AtomicFile::fail(const char* step) {
  const int err = errno;
  discard();
  throw OutputError(path_ + ": " + step + " failed: " + std::strerror(err));
}

void AtomicFile::checkStop() {
  if (!interrupter_ || !interrupter_->stopRequested()) return;
  discard();
  throw Interrupted(interrupter_->signal(), path_ + ": interrupted; not written");
}

void AtomicFile::startSync() {
  if (sync_.valid()) {
    if (sync_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return;
    if (const int err = sync_.get()) {
      errno = err;
      fail("fsync");
    }
  }
  sync_ = detail::startBackgroundSync(fd_);
  if (sync_.valid()) synced_ = written_;
}

void AtomicFile::flush() {
  writeAll(buffer_.data(), buffer_.size());
  buffer_.clear();
}

void AtomicFile::writeAll(const char* data, std::size_t left) {
  checkStop();
  for (std::size_t since = 0; left > 0;) {
    if (since >= kBufferBytes) {  // a stop is seen every MiB, however large the piece
      checkStop();
      since = 0;
    }
    const ssize_t n = ::write(fd_, data, std::min(left, kBufferBytes - since));
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("write");
    }
    data += n;
    left -= static_cast<std::size_t>(n);
    since += static_cast<std::size_t>(n);
    written_ += static_cast<std::size_t>(n);
  }
  if (written_ - queued_ >= kWritebackBytes) {
    // Starts the writeback of what is written so far and returns without waiting for it: the
    // disk works while the rest is encoded. Advice only: an error (a file system without it)
    // is the commit's fsync's to report.
    ::sync_file_range(fd_, static_cast<off_t>(queued_), static_cast<off_t>(written_ - queued_),
                      SYNC_FILE_RANGE_WRITE);
    queued_ = written_;
    if (written_ - synced_ >= kSyncBytes && !committing_) startSync();
  }
}

void AtomicFile::overwrite(std::size_t offset, const void* data, std::size_t bytes) {
  if (fd_ < 0) throw OutputError(path_ + ": write after the file was committed or failed");
  flush();
  if (offset > written_ || bytes > written_ - offset)
    throw OutputError(path_ + ": overwrite of bytes " + std::to_string(offset) + " to " +
                      std::to_string(offset + bytes) + " of " + std::to_string(written_) +
                      " written");
  const char* p = static_cast<const char*>(data);
  while (bytes > 0) {
    const ssize_t n = ::pwrite(fd_, p, bytes, static_cast<off_t>(offset));
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("write");
    }
    p += n;
    offset += static_cast<std::size_t>(n);
    bytes -= static_cast<std::size_t>(n);
  }
}

void AtomicFile::write(const void* data, std::size_t bytes) {
  if (fd_ < 0) throw OutputError(path_ + ": write after the file was committed or failed");
  const char* p = static_cast<const char*>(data);
  if (bytes >= kBufferBytes) {  // a large piece goes to the file as it is, not through the buffer
    flush();
    writeAll(p, bytes);
    return;
  }
  while (bytes > 0) {
    const std::size_t room = kBufferBytes - buffer_.size();
    const std::size_t take = bytes < room ? bytes : room;
    buffer_.insert(buffer_.end(), p, p + take);
    p += take;
    bytes -= take;
    if (buffer_.size() == kBufferBytes) flush();
  }
}

namespace detail {

std::size_t backgroundSyncs() {
  return gBackgroundSyncs.load();
}

std::size_t backgroundSyncsEnded() {
  return gBackgroundSyncsEnded.load();
}

DataSync replaceDataSync(DataSync sync) {
  return gDataSync.exchange(sync);
}

std::future<int> startBackgroundSync(int fd) {
  const int own = ::fcntl(fd, F_DUPFD_CLOEXEC, 0);
  if (own < 0) return {};
  std::promise<int> result;
  std::future<int> sync = result.get_future();
  const DataSync dataSync = gDataSync.load();
  // The thread takes no SIGINT or SIGTERM: the handler runs on the writers' threads, and a
  // sync is not cut short (EINTR) by a stop, which the writer sees by itself.
  sigset_t stops, old;
  sigemptyset(&stops);
  sigaddset(&stops, SIGINT);
  sigaddset(&stops, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stops, &old);
  try {
    std::thread([result = std::move(result), own, dataSync]() mutable {
      const int err = dataSync(own) == 0 ? 0 : (errno != 0 ? errno : EIO);
      ::close(own);
      ++gBackgroundSyncsEnded;
      result.set_value(err);
    }).detach();
  } catch (const std::exception&) {  // no thread to be had: the commit's fsync does it all
    pthread_sigmask(SIG_SETMASK, &old, nullptr);
    ::close(own);
    return {};
  }
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  ++gBackgroundSyncs;
  return sync;
}

void commitPending(PendingFile& file, const Interrupter* interrupter) {
  struct Release {  // the slot is freed whichever way the commit ends
    PendingFile& f;
    ~Release() { setSlot(f.slot, kOpen, kFree); }
  } release{file};
  auto fail = [&](const char* step, int err) {
    if (file.fd >= 0) ::close(file.fd);
    file.fd = -1;
    ::unlink(file.tmp.c_str());
    throw OutputError(file.path + ": " + step + " failed: " + std::strerror(err));
  };
  auto checkStop = [&] {
    if (!interrupter || !interrupter->stopRequested()) return;
    ::close(file.fd);
    file.fd = -1;
    ::unlink(file.tmp.c_str());
    throw Interrupted(interrupter->signal(), file.path + ": interrupted; not written");
  };
  checkStop();              // a file that waited in a queue is not synced for nothing
  if (file.sync.valid()) {  // the sync of the file's first part: its failure is the file's
    if (const int err = file.sync.get()) fail("fsync", err);
  }
  if (::fsync(file.fd) != 0) fail("fsync", errno);
  checkStop();  // the last moment a stop can keep it out
  const int fd = file.fd;
  file.fd = -1;
  if (::close(fd) != 0) fail("close", errno);
  if (::rename(file.tmp.c_str(), file.path.c_str()) != 0) fail("rename", errno);
}

void discardPending(PendingFile& file) noexcept {
  if (file.fd >= 0) {
    ::close(file.fd);
    ::unlink(file.tmp.c_str());
  }
  file.fd = -1;
  setSlot(file.slot, kOpen, kFree);
  file.slot = -1;
}

}  // namespace detail

void AtomicFile::commit() {
  if (fd_ < 0) throw OutputError(path_ + ": commit after the file was committed or failed");
  committing_ = true;
  flush();
  // Its background sync goes with it: the commit waits for it, on the queue's thread when
  // the commit is deferred (a frame's thread waits for no sync).
  detail::PendingFile file{fd_, tmp_, path_, slot_, std::move(sync_)};
  fd_ = -1;
  slot_ = -1;  // the pending file frees it
  if (CommitQueue::Batch* batch = DeferCommits::current())
    PendingCommits::commitLater(*batch, std::move(file));
  else
    detail::commitPending(file, interrupter_);
}

void writeFileAtomic(const std::string& path, std::string_view contents,
                     const Interrupter* interrupter) {
  AtomicFile file(path, interrupter);
  file.write(contents);
  file.commit();
}

}  // namespace skelmorph::io