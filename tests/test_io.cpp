// The IO layer: the atomic writer and its temporaries, format detection, input checks and
// the interrupter, against the contracts of io/*.h.
#include <gtest/gtest.h>

#include "temp_files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <iterator>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "skelmorph/io/atomic_file.h"
#include "skelmorph/io/commit_queue.h"
#include "skelmorph/io/error.h"
#include "skelmorph/io/format.h"
#include "skelmorph/io/input.h"
#include "skelmorph/io/interrupter.h"
#include "skelmorph/io/text.h"
#include "sync_hooks.h"

using namespace skelmorph;
using fixtures::slurp;
using fixtures::spit;
using fixtures::TempDir;

namespace fs = std::filesystem;

namespace {

// The id of a process that has exited and been reaped: provably dead on this host.
long deadPid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return long(child);
}

// A temporary's file name with the given parts and a fixed random tail.
std::string tmpName(const std::string& target, const std::string& host, long pid) {
  return target + ".skelmorph-tmp." + host + "." + std::to_string(pid) + ".0123456789abcdef";
}

// The message of the io::Error that f() throws ("" when it throws nothing).
template <class E, class F>
std::string messageOf(F f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(AtomicFile, TemporaryNameIsPathHostPidRandom) {
  const std::string path = "/some/dir/arm.0001.obj";
  const std::string name = io::temporaryName(path);
  const std::string prefix =
      path + ".skelmorph-tmp." + io::hostName() + "." + std::to_string(::getpid()) + ".";
  ASSERT_EQ(name.compare(0, prefix.size(), prefix), 0) << name;
  const std::string random = name.substr(prefix.size());
  ASSERT_EQ(random.size(), 16u) << name;
  for (char c : random)
    EXPECT_TRUE(std::isxdigit(static_cast<unsigned char>(c))) << name;
  EXPECT_NE(io::temporaryName(path), name) << "the random part must differ between calls";
  for (char c : io::hostName())
    EXPECT_TRUE(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.') << c;
}

TEST(AtomicFile, ParseTemporaryNameRoundTrips) {
  for (const std::string target : {"arm.0001.obj", "a", "name.with.dots.vdb", "x.skelmorph-tmp"}) {
    const std::string name = fs::path(io::temporaryName("/d/" + target)).filename().string();
    io::TemporaryInfo info;
    ASSERT_TRUE(io::parseTemporaryName(name, info)) << name;
    EXPECT_EQ(info.target, target);
    EXPECT_EQ(info.host, io::hostName());
    EXPECT_EQ(info.pid, long(::getpid()));
  }
  io::TemporaryInfo info;
  ASSERT_TRUE(io::parseTemporaryName(tmpName("f.obj", "node-7.farm", 4242), info));
  EXPECT_EQ(info.target, "f.obj");
  EXPECT_EQ(info.host, "node-7.farm");
  EXPECT_EQ(info.pid, 4242);
}

TEST(AtomicFile, ParseTemporaryNameRefusesLookAlikes) {
  const std::string hex16 = "0123456789abcdef";
  for (const std::string& name : std::vector<std::string>{
           "notes.tmp-old.txt",
           "results.tmp-99999999.csv",
           "x.skelmorph-tmp.host.12.zz",                  // random part not 16 hex
           "x.skelmorph-tmp.host.12." + hex16.substr(1),  // 15 digits
           "x.skelmorph-tmp.host.12." + hex16 + "0",      // 17 digits
           "x.skelmorph-tmp.host.12.0123456789abcdeg",    // not hex
           "x.skelmorph-tmp.host.0." + hex16,             // pid 0
           "x.skelmorph-tmp.host.-5." + hex16,            // negative pid
           "x.skelmorph-tmp.host.1x." + hex16,            // pid not a number
           "x.skelmorph-tmp.host.." + hex16,              // no pid
           "x.skelmorph-tmp..12." + hex16,                // no host
           "x.skelmorph-tmp.ho_st.12." + hex16,           // '_' is not a host char
           "x.skelmorph-tmp.12." + hex16,                 // no host field
           ".skelmorph-tmp.host.12." + hex16,             // no target
           "x.skelmorph-tmp-host.12." + hex16,            // marker misspelt
           "x.obj",
       }) {
    io::TemporaryInfo info;
    EXPECT_FALSE(io::parseTemporaryName(name, info)) << name;
  }
}

TEST(AtomicFile, RemoveDeadTemporariesRemovesOnlyDeadOwnOnes) {
  TempDir dir{"io"};
  const long dead = deadPid();
  ASSERT_NE(::kill(pid_t(dead), 0), 0) << "pid " << dead << " was reused at once";
  const std::string deadOwn = tmpName("a.obj", io::hostName(), dead);
  const std::set<std::string> kept = {
      tmpName("b.obj", io::hostName(), long(::getpid())),      // this live process
      tmpName("c.obj", "other-host." + io::hostName(), dead),  // another machine's: cannot tell
      "notes.tmp-old.txt",
      "results.tmp-99999999.csv",
      "x.skelmorph-tmp.host.12.zz",
      "a.obj",
  };
  spit(dir / deadOwn, "half a frame");
  for (const std::string& n : kept)
    spit(dir / n, "keep");
  // A folder of the exact pattern of a dead writer is not a temporary file: left alone.
  const std::string deadFolder = tmpName("d.obj", io::hostName(), dead);
  fs::create_directory(dir / deadFolder);

  EXPECT_EQ(io::removeDeadTemporaries(dir.path.string()), 1u);
  std::set<std::string> expected = kept;
  expected.insert(deadFolder);
  EXPECT_EQ(dir.names(), expected);
  EXPECT_EQ(io::removeDeadTemporaries(dir.path.string()), 0u);
  EXPECT_EQ(io::removeDeadTemporaries(dir / "no-such-folder"), 0u);
}

// Older than io::kAbandonedTemporaryAge: abandoned whatever host or process wrote it (a node
// that died with the folder shared); younger ones of other hosts or live writers are kept.
TEST(AtomicFile, RemoveDeadTemporariesRemovesAbandonedOnesOfAnyHost) {
  TempDir dir{"io"};
  const std::string oldOther = tmpName("a.obj", "other-host", 12345);
  const std::string oldLive = tmpName("b.obj", io::hostName(), long(::getpid()));
  const std::string youngOther = tmpName("c.obj", "other-host", 12345);
  const std::string oldForeign = "notes.obj.tmp";  // not skelmorph's pattern: never touched
  for (const std::string& n : {oldOther, oldLive, youngOther, oldForeign})
    spit(dir / n, "data");
  const auto now = fs::file_time_type::clock::now();
  for (const std::string& n : {oldOther, oldLive, oldForeign})
    fs::last_write_time(dir / n, now - io::kAbandonedTemporaryAge - std::chrono::minutes(5));
  fs::last_write_time(dir / youngOther, now - io::kAbandonedTemporaryAge + std::chrono::minutes(5));
  EXPECT_EQ(io::removeDeadTemporaries(dir.path.string()), 2u);
  EXPECT_EQ(dir.names(), (std::set<std::string>{youngOther, oldForeign}));
}

TEST(AtomicFile, UncommittedLeavesNothing) {
  TempDir dir{"io"};
  {
    io::AtomicFile f(dir / "frame.obj");
    f.write(std::string(3 << 20, 'x'));  // past the buffer: bytes reached the temporary
    EXPECT_EQ(dir.names().size(), 1u) << "the data goes to one temporary sibling";
  }
  EXPECT_TRUE(dir.names().empty());
  // The same when the writer is left by an exception, over an existing file.
  spit(dir / "frame.obj", "old");
  try {
    io::AtomicFile f(dir / "frame.obj");
    f.write("new");
    throw std::runtime_error("cancelled");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(dir.names(), std::set<std::string>{"frame.obj"});
  EXPECT_EQ(slurp(dir / "frame.obj"), "old");
}

// A header field known only at the end (the VDB writer's UUID) is written over the bytes
// already sent, in the buffer or in the file: pieces smaller and larger than the buffer and
// the header rewritten last give the bytes of writing the final header first.
TEST(AtomicFile, OverwriteReplacesOnlyWrittenBytes) {
  TempDir dir{"io"};
  const std::string big(3 << 20, 'b');
  {
    io::AtomicFile f(dir / "a.vdb");
    f.write("head:xxxx:");
    f.write(big);     // bypasses the buffer
    f.write("tail");  // stays in the buffer until the overwrite or the commit
    f.overwrite(5, "UUID", 4);
    f.overwrite(10 + big.size(), "TAIL", 4);
    EXPECT_THROW(f.overwrite(12 + big.size(), "TAIL", 4), io::OutputError);  // past the end
    f.commit();
  }
  EXPECT_EQ(slurp(dir / "a.vdb"), "head:UUID:" + big + "TAIL");
  EXPECT_EQ(dir.names(), std::set<std::string>{"a.vdb"});
}

TEST(AtomicFile, MissingFolderThrowsOutputErrorNamingThePath) {
  TempDir dir{"io"};
  const std::string path = dir / "missing/frame.0001.obj";
  const std::string what = messageOf<io::OutputError>([&] { io::AtomicFile f(path); });
  EXPECT_NE(what.find(path), std::string::npos) << what;
  const std::string what2 = messageOf<io::OutputError>([&] { io::writeFileAtomic(path, "text"); });
  EXPECT_NE(what2.find(path), std::string::npos) << what2;
  EXPECT_TRUE(dir.names().empty());
}

TEST(AtomicFile, CommitReplacesAtomically) {
  TempDir dir{"io"};
  const std::string path = dir / "frame.vdb";
  spit(path, "old contents");
  const int oldFd = ::open(path.c_str(), O_RDONLY);
  ASSERT_GE(oldFd, 0);

  std::string data;
  for (int i = 0; data.size() < (std::size_t(5) << 20) + 17; ++i)
    data += std::to_string(i) + ",";
  io::AtomicFile f(path);
  f.write(data.data(), data.size() / 2);
  f.write(std::string_view(data).substr(data.size() / 2));
  // Until commit the target holds the old contents, the new ones wait in a temporary of
  // the pattern, named after the target.
  EXPECT_EQ(slurp(path), "old contents");
  const std::set<std::string> before = dir.names();
  ASSERT_EQ(before.size(), 2u);
  std::size_t temporaries = 0;
  for (const std::string& n : before) {
    io::TemporaryInfo info;
    if (io::parseTemporaryName(n, info)) {
      ++temporaries;
      EXPECT_EQ(info.target, "frame.vdb");
      EXPECT_EQ(info.pid, long(::getpid()));
    }
  }
  EXPECT_EQ(temporaries, 1u);
  f.commit();

  EXPECT_EQ(slurp(path), data);
  EXPECT_EQ(dir.names(), std::set<std::string>{"frame.vdb"});
  // Replaced by a rename, not rewritten in place: a reader that opened the old file still
  // reads the old contents whole.
  char buf[64] = {};
  const ssize_t n = ::pread(oldFd, buf, sizeof buf, 0);
  ::close(oldFd);
  EXPECT_EQ(std::string(buf, n > 0 ? std::size_t(n) : 0), "old contents");
  // Committed once: no more writes.
  EXPECT_THROW(f.write("more"), io::OutputError);
  EXPECT_THROW(f.commit(), io::OutputError);
  EXPECT_EQ(slurp(path), data);
}

// A large file is synced while it is written (at most every 32 MiB, on a thread of its own, so
// that the commit's fsync waits for the tail only), comes out byte for byte as written, and
// is put in place only once every sync of it has ended.
TEST(AtomicFile, LargeFilesAreSyncedWhileWritten) {
  TempDir dir{"io"};
  const std::string path = dir / "tube.ply";
  std::string piece(std::size_t(1) << 20, ' ');
  const std::size_t pieces = 100;
  const std::size_t before = io::detail::backgroundSyncs();
  const std::size_t endedBefore = io::detail::backgroundSyncsEnded();
  {
    io::AtomicFile f(path);
    for (std::size_t k = 0; k < pieces; ++k) {
      for (std::size_t i = 0; i < piece.size(); i += 4096)
        piece[i] = char('a' + (k + i / 4096) % 26);  // every page differs from its piece's next
      f.write(piece.data(), k % 2 ? piece.size() : piece.size() - 1);  // odd offsets too
    }
    f.write("end");
    f.commit();
  }
  const std::size_t syncs = io::detail::backgroundSyncs() - before;
  EXPECT_GE(syncs, 1u) << "no sync while 100 MiB were written";
  EXPECT_LE(syncs, 3u) << "one at most every 32 MiB";
  EXPECT_EQ(io::detail::backgroundSyncsEnded() - endedBefore, syncs)
      << "the file was put in place before its syncs ended";
  const std::string back = slurp(path);
  ASSERT_EQ(back.size(), pieces * piece.size() - pieces / 2 + 3);
  std::size_t at = 0;
  for (std::size_t k = 0; k < pieces; ++k) {
    for (std::size_t i = 0; i < piece.size(); i += 4096)
      piece[i] = char('a' + (k + i / 4096) % 26);
    const std::size_t n = k % 2 ? piece.size() : piece.size() - 1;
    ASSERT_EQ(back.compare(at, n, piece, 0, n), 0) << "piece " << k;
    at += n;
  }
  EXPECT_EQ(back.substr(at), "end");
  EXPECT_EQ(dir.names(), std::set<std::string>{"tube.ply"});
}

namespace {

// Background syncs that a test puts in place of fdatasync (io::detail::replaceDataSync),
// restored when it ends.
struct FakeSyncs {
  static inline std::atomic<int> calls{0};
  static inline std::atomic<int> failFirst{0};  // so many calls fail (EIO), the later succeed
  static inline std::atomic<int> sleepMs{0};    // each call takes so long
  static inline std::atomic<int> openAfterSleep{0}, closedAfterSleep{0};  // its descriptor
  io::detail::DataSync old;
  FakeSyncs(int fail, int ms) {
    calls = 0;
    failFirst = fail;
    sleepMs = ms;
    openAfterSleep = closedAfterSleep = 0;
    old = io::detail::replaceDataSync([](int fd) {
      const int call = calls++;
      std::this_thread::sleep_for(std::chrono::milliseconds(sleepMs.load()));
      struct stat st {};
      ++(::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) ? openAfterSleep : closedAfterSleep);
      if (call < failFirst) {
        errno = EIO;
        return -1;
      }
      return 0;
    });
  }
  ~FakeSyncs() { io::detail::replaceDataSync(old); }
};

void waitForSyncsEnded(std::size_t n) {
  for (int k = 0; k < 5000 && io::detail::backgroundSyncsEnded() < n; ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

}  // namespace

// What a background sync reports is the file's: the kernel reports a failed writeback to one
// sync of a file only, so a later one (the next background sync, the commit's fsync) succeeds.
// A file whose sync failed is never put in place: the failure is seen by the next write that
// would start another sync, or else by the commit.
TEST(AtomicFile, AFailedBackgroundSyncKeepsTheFileOut) {
  const std::string piece(std::size_t(1) << 20, 'x');
  for (const bool atCommit : {true, false}) {
    const FakeSyncs fake(1, 0);  // the first sync fails, every later one succeeds
    TempDir dir{"io"};
    const std::string path = dir / "frame.ply";
    spit(path, "old");
    bool committed = false;
    const std::string what = messageOf<io::OutputError>([&] {
      io::AtomicFile f(path);
      const std::size_t ended = io::detail::backgroundSyncsEnded();
      for (std::size_t k = 0; k < 40; ++k)  // the first sync starts at 32 MiB
        f.write(piece);
      waitForSyncsEnded(ended + 1);
      if (!atCommit)
        for (std::size_t k = 0; k < 60; ++k)  // the next one would start at 72 MiB
          f.write(piece);
      committed = true;
      f.commit();
    });
    EXPECT_NE(what.find(path + ": fsync failed: " + std::strerror(EIO)), std::string::npos) << what;
    EXPECT_EQ(committed, atCommit) << "seen by " << (atCommit ? "the commit" : "a write");
    EXPECT_EQ(fake.calls.load(), 1) << "no second sync once the first failed";
    EXPECT_EQ(slurp(path), "old");
    EXPECT_EQ(dir.names(), std::set<std::string>{"frame.ply"});
  }
}

// A background sync holds neither the writer nor a stop: a deferred commit (a run's frame)
// hands the file over without waiting for it, the queue's thread waits and renames; a stop or
// an exception removes the temporary at once while the sync goes on with a descriptor of its
// own (never one closed under it, or reused).
TEST(AtomicFile, ABackgroundSyncHoldsNeitherTheWriterNorAStop) {
  const std::string piece(std::size_t(1) << 20, 'y');
  using Clock = std::chrono::steady_clock;
  auto ms = [](Clock::duration d) {
    return std::chrono::duration_cast<std::chrono::milliseconds>(d).count();
  };
  {
    const FakeSyncs fake(0, 400);
    TempDir dir{"io"};
    io::CommitQueue queue;
    io::CommitQueue::Batch batch = queue.batch();
    Clock::duration commitTook{};
    {
      io::DeferCommits defer(batch);
      io::AtomicFile f(dir / "big.ply");
      for (int k = 0; k < 40; ++k)
        f.write(piece);
      const auto start = Clock::now();
      f.commit();
      commitTook = Clock::now() - start;
    }
    EXPECT_LT(ms(commitTook), 200) << "a deferred commit waited for the background sync";
    std::exception_ptr error = std::make_exception_ptr(std::runtime_error("not run"));
    batch.end([&](std::exception_ptr e) { error = e; });
    queue.drain();
    EXPECT_EQ(error, nullptr);
    EXPECT_EQ(slurp(dir / "big.ply").size(), std::size_t(40) << 20);
    EXPECT_EQ(fake.openAfterSleep.load(), 1);
  }
  struct Stop : io::Interrupter {
    std::atomic<bool> stop{false};
    bool stopRequested() const override { return stop; }
  };
  for (const bool byStop : {true, false}) {
    const FakeSyncs fake(0, 400);
    TempDir dir{"io"};
    Stop stop;
    const std::size_t ended = io::detail::backgroundSyncsEnded();
    Clock::duration leaving{};
    try {
      io::AtomicFile f(dir / "big.ply", &stop);
      for (int k = 0; k < 40; ++k)
        f.write(piece);
      const auto start = Clock::now();
      try {
        if (byStop) {
          stop.stop = true;
          f.write(piece);
        } else {
          throw std::runtime_error("cancelled");
        }
      } catch (...) {
        leaving = Clock::now() - start;
        throw;
      }
    } catch (const io::Interrupted&) {
      EXPECT_TRUE(byStop);
    } catch (const std::runtime_error&) {
      EXPECT_FALSE(byStop);
    }
    EXPECT_LT(ms(leaving), 200) << (byStop ? "a stop" : "an exception") << " waited for the sync";
    EXPECT_TRUE(dir.names().empty()) << "the temporary is removed at once";
    waitForSyncsEnded(ended + 1);
    EXPECT_EQ(fake.openAfterSleep.load(), 1) << "the sync's descriptor was closed under it";
    EXPECT_EQ(fake.closedAfterSleep.load(), 0);
  }
}

TEST(Format, ExtensionsIgnoreCase) {
  using io::Format;
  EXPECT_EQ(io::formatOf("arm.OBJ"), Format::Obj);
  EXPECT_EQ(io::formatOf("dir.xyz/arm.Ply"), Format::Ply);
  EXPECT_EQ(io::formatOf("scene.TomL"), Format::Toml);
  EXPECT_EQ(io::formatOf("arm.obj.gz"), Format::Unknown);
  EXPECT_EQ(io::formatOf("obj"), Format::Unknown);
  EXPECT_EQ(io::formatOf("arm."), Format::Unknown);
  EXPECT_EQ(io::formatOf("dir.obj/arm"), Format::Unknown);
  EXPECT_STREQ(io::extension(Format::Unknown), "");
  // Every format round trips through its extension, in lower and upper case.
  for (Format f : {Format::Xyz, Format::Obj, Format::Ply, Format::Off, Format::Stl, Format::Vdb,
                   Format::Exr, Format::Png, Format::Toml, Format::Pc2, Format::Mdd}) {
    std::string ext = io::extension(f);
    ASSERT_FALSE(ext.empty());
    EXPECT_EQ(io::formatOf("a/b." + ext), f) << ext;
    for (char& c : ext)
      c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    EXPECT_EQ(io::formatOf("a/b." + ext), f) << ext;
  }
}

TEST(Format, RequireFormatListsTheExpectedOnes) {
  using io::Format;
  const auto mesh = {Format::Obj, Format::Ply, Format::Off, Format::Stl};
  EXPECT_EQ(io::requireFormat("a.STL", mesh, "mesh"), Format::Stl);
  EXPECT_EQ(messageOf<io::InputError>([&] { io::requireFormat("out/a.jpg", mesh, "mesh"); }),
            "out/a.jpg: unknown mesh format '.jpg' (expected .obj, .ply, .off or .stl)");
  EXPECT_EQ(messageOf<io::InputError>([&] {
              io::requireFormat("c.vdb", {Format::Xyz, Format::Obj}, "curve");
            }),
            "c.vdb: unknown curve format '.vdb' (expected .xyz or .obj)");
  EXPECT_EQ(messageOf<io::InputError>([&] { io::requireFormat("noext", {Format::Vdb}, "grid"); }),
            "noext: unknown grid format '' (expected .vdb)");
}

TEST(Input, ReadFileWithinTheLimit) {
  TempDir dir{"io"};
  std::string data(200'000, '\0');
  for (std::size_t i = 0; i < data.size(); ++i)
    data[i] = char(i * 7 + i / 251);
  spit(dir / "k.xyz", data);
  EXPECT_EQ(io::readFile(dir / "k.xyz", data.size(), "curve"), data);
  const std::string what =
      messageOf<io::InputError>([&] { io::readFile(dir / "k.xyz", data.size() - 1, "curve"); });
  EXPECT_NE(what.find(dir / "k.xyz"), std::string::npos) << what;
  EXPECT_EQ(io::readFile(dir / "k.xyz", std::uintmax_t(-1), "curve"), data);
  spit(dir / "empty.xyz", "");
  EXPECT_EQ(io::readFile(dir / "empty.xyz", 0, "curve"), "");
}

TEST(Input, LimitIsCheckedWhileReading) {
  // A regular file whose size says 0 but that holds more: only a limit checked on the bytes
  // read refuses it (as it refuses a file that grows while it is read).
  const std::string maps = "/proc/self/maps";
  std::error_code ec;
  if (!fs::is_regular_file(maps, ec) || fs::file_size(maps, ec) != 0 || ec)
    GTEST_SKIP() << maps << " is not a regular file of size 0 here";
  const std::string what = messageOf<io::InputError>([&] { io::readFile(maps, 64, "scene"); });
  EXPECT_NE(what.find(maps), std::string::npos) << what;
  EXPECT_GT(io::readFile(maps, std::uintmax_t(1) << 30, "scene").size(), 64u);
}

TEST(Input, FifoIsRefusedWithoutBlocking) {
  TempDir dir{"io"};
  const std::string fifo = dir / "scene.toml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  auto result = std::async(std::launch::async, [&] {
    return messageOf<io::InputError>([&] { io::readFile(fifo, 1 << 20, "scene"); });
  });
  if (result.wait_for(std::chrono::seconds(10)) != std::future_status::ready) {
    // Opened for reading, it waits for a writer: give it one so the test can end.
    const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
    if (fd >= 0) ::close(fd);
    result.wait();
    FAIL() << "readFile blocked on a FIFO";
  }
  const std::string what = result.get();
  EXPECT_NE(what.find(fifo + ": is not a regular file"), std::string::npos) << what;
  EXPECT_THROW(io::requireRegularFile(fifo, "scene"), io::InputError);
}

TEST(Input, DirectoryAndMissingFileAreRefused) {
  TempDir dir{"io"};
  const std::string d = dir.path.string();
  EXPECT_NE(messageOf<io::InputError>([&] {
              io::readFile(d, 1 << 20, "curve");
            }).find(d + ": is a directory, not a curve"),
            std::string::npos);
  EXPECT_EQ(messageOf<io::InputError>([&] { io::readFile(dir / "none.xyz", 1 << 20, "curve"); }),
            dir / "none.xyz" + ": no such file");
  // Through a symlink, the target decides.
  spit(dir / "real.xyz", "0 0 0\n");
  fs::create_symlink(dir / "real.xyz", dir / "link.xyz");
  EXPECT_EQ(io::readFile(dir / "link.xyz", 100, "curve"), "0 0 0\n");
  fs::create_directory_symlink(d, dir / "folder.xyz");
  EXPECT_THROW(io::readFile(dir / "folder.xyz", 100, "curve"), io::InputError);
}

TEST(Interrupter, StopsOnlyWhenAsked) {
  struct Stop : io::Interrupter {
    bool stop = false;
    double last = -1;
    void progress(double f) override { last = f; }
    bool stopRequested() const override { return stop; }
    int signal() const override { return 15; }
  } in;
  EXPECT_NO_THROW(io::checkInterrupt(nullptr));
  io::reportProgress(nullptr, 0.5);
  EXPECT_NO_THROW(io::checkInterrupt(&in));
  io::reportProgress(&in, 0.25);
  EXPECT_EQ(in.last, 0.25);
  in.stop = true;
  try {
    io::checkInterrupt(&in);
    FAIL() << "no Interrupted thrown";
  } catch (const io::Interrupted& e) {
    EXPECT_EQ(e.signal(), 15);
    const io::Error& base = e;  // every failure of the libraries is an io::Error
    EXPECT_STREQ(base.what(), "interrupted");
  }
}

// A file its owner made read-only is not replaced by a rename, even by
// root (whom access() never refuses); the check for several outputs says the same.
TEST(AtomicFile, ReadOnlyFilesAreNotReplaced) {
  char tmpl[] = "/tmp/skelmorph-ro-XXXXXX";
  const std::filesystem::path dir = ::mkdtemp(tmpl);
  const std::string path = (dir / "kept.obj").string();
  io::writeFileAtomic(path, "mine\n");
  ::chmod(path.c_str(), 0444);
  try {
    io::writeFileAtomic(path, "theirs\n");
    ADD_FAILURE();
  } catch (const io::OutputError& e) {
    EXPECT_EQ(std::string(e.what()),
              path + ": is read-only; not replaced (make it writable or remove it)");
  }
  EXPECT_THROW(io::requireWritableOutput(path), io::OutputError);
  std::ifstream in(path);
  std::string text;
  std::getline(in, text);
  EXPECT_EQ(text, "mine");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir),
                          std::filesystem::directory_iterator()),
            1);  // no temporary left
  ::chmod(path.c_str(), 0644);
  EXPECT_NO_THROW(io::writeFileAtomic(path, "theirs\n"));
  std::filesystem::remove_all(dir);
}

// ---- The commit queue (io/commit_queue.h): a run's files synced and renamed on a thread
// of their own ----

namespace {

// Holds the queue's thread in a job until opened: what is queued after it waits.
struct Gate {
  std::promise<void> open, entered;
  std::shared_future<void> opened = open.get_future().share();
  std::function<void()> job() {
    return [this, f = opened] {
      entered.set_value();
      f.wait();
    };
  }
};

std::size_t temporaries(const TempDir& dir) {
  std::size_t n = 0;
  for (const std::string& name : dir.names())
    n += name.find(".skelmorph-tmp.") != std::string::npos;
  return n;
}

}  // namespace

TEST(CommitQueue, FilesAppearWholeInTheOrderCommitted) {
  TempDir dir{"io"};
  Gate gate;
  io::CommitQueue queue;
  io::CommitQueue::Batch batch = queue.batch();
  batch.then(gate.job());
  std::vector<std::set<std::string>> seen;  // by the jobs, on the queue's thread
  {
    io::DeferCommits defer(batch);
    io::writeFileAtomic(dir / "a.obj", "a");
    batch.then([&] {
      std::set<std::string> inPlace;
      for (const std::string& name : dir.names())
        if (name.find(".skelmorph-tmp.") == std::string::npos) inPlace.insert(name);
      seen.push_back(inPlace);
    });
    io::writeFileAtomic(dir / "b.obj", std::string(3 << 20, 'b'));  // past the buffer
    io::writeFileAtomic(dir / "c.obj", "c");
  }
  io::writeFileAtomic(dir / "now.obj", "now");  // no scope: in place at once
  EXPECT_TRUE(fs::exists(dir / "now.obj"));
  EXPECT_FALSE(fs::exists(dir / "a.obj")) << "a deferred file waits for its commit";
  EXPECT_EQ(temporaries(dir), 3u);
  std::exception_ptr error = std::make_exception_ptr(std::runtime_error("not run"));
  batch.end([&](std::exception_ptr e) { error = e; });
  gate.open.set_value();
  queue.drain();
  EXPECT_EQ(error, nullptr);
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(seen[0], (std::set<std::string>{"a.obj", "now.obj"}))
      << "a job runs after the files queued before it, before those after";
  EXPECT_EQ(slurp(dir / "b.obj"), std::string(3 << 20, 'b'));
  EXPECT_EQ(slurp(dir / "c.obj"), "c");
  EXPECT_EQ(temporaries(dir), 0u);
}

TEST(CommitQueue, AFailureSkipsTheRestOfItsBatchOnly) {
  TempDir dir{"io"};
  Gate gate;
  io::CommitQueue queue;
  io::CommitQueue::Batch first = queue.batch(), second = queue.batch();
  first.then(gate.job());
  bool ran = false;
  std::string firstError = "none", secondError = "none";
  {
    io::DeferCommits defer(first);
    io::writeFileAtomic(dir / "x.vdb", "x");
    fs::create_directories(fs::path(dir / "x.vdb") / "inside");  // its name taken: no rename
    io::writeFileAtomic(dir / "y.vdb", "y");
    first.then([&] { ran = true; });
    {
      io::DeferCommits nested(second);  // the innermost scope takes the commits
      io::writeFileAtomic(dir / "z.vdb", "z");
    }
    EXPECT_EQ(io::DeferCommits::current(), &first) << "the scope before is restored";
  }
  EXPECT_EQ(io::DeferCommits::current(), nullptr);
  auto message = [](std::string& out) {
    return [&out](std::exception_ptr e) {
      out = "";
      try {
        if (e) std::rethrow_exception(e);
      } catch (const io::OutputError& x) {
        out = x.what();
      }
    };
  };
  first.end(message(firstError));
  second.end(message(secondError));
  gate.open.set_value();
  queue.drain();
  EXPECT_NE(firstError.find("x.vdb: rename failed"), std::string::npos) << firstError;
  EXPECT_FALSE(ran) << "a job after the failure is skipped";
  EXPECT_FALSE(fs::exists(dir / "y.vdb")) << "a file after the failure is not put in place";
  EXPECT_EQ(secondError, "");
  EXPECT_EQ(slurp(dir / "z.vdb"), "z") << "another batch goes on";
  EXPECT_EQ(temporaries(dir), 0u);
}

TEST(CommitQueue, AStopKeepsTheWaitingFilesOut) {
  struct Flag : io::Interrupter {
    std::atomic<bool> stop{false};
    bool stopRequested() const override { return stop; }
    int signal() const override { return 15; }
  } flag;
  TempDir dir{"io"};
  int signal = 0;
  {
    Gate gate;  // before the queue: its job may still be entering it when the scope ends
    io::CommitQueue queue(&flag);
    io::CommitQueue::Batch batch = queue.batch();
    batch.then(gate.job());
    {
      io::DeferCommits defer(batch);
      io::writeFileAtomic(dir / "f.exr", "f");
    }
    batch.end([&](std::exception_ptr e) {
      try {
        if (e) std::rethrow_exception(e);
      } catch (const io::Interrupted& x) {
        signal = x.signal();
      }
    });
    flag.stop = true;
    gate.open.set_value();
  }  // destroyed: drained first
  EXPECT_EQ(signal, 15);
  EXPECT_TRUE(dir.names().empty()) << "neither the file nor its temporary";
}

TEST(CommitQueue, ABatchWaitsForRoomAndTheQueueFinishesWhenDestroyed) {
  TempDir dir{"io"};
  std::future<void> third;
  {
    Gate gate;
    io::CommitQueue queue(nullptr, 2);
    io::CommitQueue::Batch batch = queue.batch();
    batch.then(gate.job());  // taken by the queue's thread, which then waits
    gate.entered.get_future().wait();
    queue.batch().then([] {});
    batch.then([] {});
    third = std::async(std::launch::async, [&] {
      io::DeferCommits defer(batch);
      io::writeFileAtomic(dir / "late.ply", "late");
    });
    EXPECT_EQ(third.wait_for(std::chrono::milliseconds(200)), std::future_status::timeout)
        << "a third waiting item must wait for room";
    gate.open.set_value();
    third.get();
  }
  EXPECT_EQ(slurp(dir / "late.ply"), "late");
  EXPECT_EQ(temporaries(dir), 0u);
}

TEST(CommitQueue, AnEndThatThrowsReachesDrainAndTheQueueCannotWaitForItself) {
  io::CommitQueue queue;
  std::string inner = "not run";
  io::CommitQueue::Batch batch = queue.batch();
  batch.then([&] { queue.batch().then([] {}); });  // queues from the queue's thread
  batch.end([&](std::exception_ptr e) {
    try {
      if (e) std::rethrow_exception(e);
      inner = "no error";
    } catch (const std::logic_error& x) {
      inner = x.what();
    }
    throw std::runtime_error("the end's own failure");
  });
  try {
    queue.drain();
    ADD_FAILURE() << "drain() must rethrow what the end let out";
  } catch (const std::runtime_error& x) {
    EXPECT_STREQ(x.what(), "the end's own failure");
  }
  EXPECT_NE(inner.find("queued from the queue's own thread"), std::string::npos) << inner;
  queue.batch().end(nullptr);
  EXPECT_NO_THROW(queue.drain()) << "reported once";
}

// Numbers in messages in the fewest digits that read back exactly: never
// "1.000000" for 1.00000001, never 300 digits for 1e300.
TEST(Text, ExactIsTheShortestRoundTrip) {
  EXPECT_EQ(io::exact(1.00000001), "1.00000001");
  EXPECT_EQ(io::exact(0.1), "0.1");
  EXPECT_EQ(io::exact(1e300), "1e+300");
  EXPECT_EQ(io::exact(-3.4e38), "-3.4e+38");
  EXPECT_EQ(io::exact(0), "0");
  for (double x : {3.141592653589793, 1 / 3.0, 1e-310, 1.7976931348623157e308, 0.30000000000000004})
    EXPECT_EQ(std::strtod(io::exact(x).c_str(), nullptr), x) << io::exact(x);
  EXPECT_EQ(io::exact(1 / 3.0).size(), 18u);  // 0.3333333333333333: 16 digits suffice
}

// JSON string literals (io::jsonString, what `check --json` writes names and paths with):
// RFC 8259 escapes, well-formed UTF-8 kept, any other byte as Python's surrogateescape.
TEST(Text, JsonStringsEscapeAndKeepEveryByte) {
  EXPECT_EQ(io::jsonString("scenes/fig5.toml"), "\"scenes/fig5.toml\"");
  EXPECT_EQ(io::jsonString("a\"b\\c"), "\"a\\\"b\\\\c\"");
  EXPECT_EQ(io::jsonString(std::string("t\tn\n\x01", 5)), "\"t\\u0009n\\u000a\\u0001\"");
  EXPECT_EQ(io::jsonString("caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x90\x8d"),
            "\"caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x90\x8d\"");
  // a stray byte, an overlong form, a surrogate, a cut sequence: each byte \udcXX
  EXPECT_EQ(io::jsonString("\xff"), "\"\\udcff\"");
  EXPECT_EQ(io::jsonString("\xc0\xaf"), "\"\\udcc0\\udcaf\"");
  EXPECT_EQ(io::jsonString("\xed\xa0\x80"), "\"\\udced\\udca0\\udc80\"");
  EXPECT_EQ(io::jsonString("x\xe2\x82"), "\"x\\udce2\\udc82\"");
  EXPECT_EQ(io::jsonString(""), "\"\"");
}
