// The run as a library call (scene/run.h): a scene run into a folder writes every frame file
// with its record and the point caches, two chunks give the files of one run, a stop after a
// frame leaves complete files and no temporary and says which frames are complete, a resume
// with skipExisting rewrites only what is missing, a frame that fails after its first file
// keeps that file whole (on the frame's thread or the writer's), one compute thread with a core
// to spare hands frames to the writer thread for the same bytes, and a frame computed in memory
// holds what the files of that frame hold.
#include <gtest/gtest.h>

#include "fixtures.h"
#include "scene_texts.h"
#include "temp_files.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <tbb/info.h>

#include "skelmorph/io/error.h"
#include "skelmorph/io/heap.h"
#include "skelmorph/morph/curve_io.h"
#include "skelmorph/morph/resample.h"
#include "skelmorph/preview/mesh_read.h"
#include "skelmorph/scene/budget.h"
#include "skelmorph/scene/caches.h"
#include "skelmorph/scene/outputs.h"
#include "skelmorph/scene/record.h"
#include "skelmorph/scene/run.h"
#include "skelmorph/scene/scene.h"
#include "skelmorph/skin/point_cache.h"

using namespace skelmorph;
using fixtures::slurp;
using fixtures::TempDir;

namespace fs = std::filesystem;

namespace {

// Every file under `dir` (records included) by its path relative to `dir`, with its bytes.
std::map<std::string, std::string> filesOf(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out[fs::relative(e.path(), dir).string()] = slurp(e.path());
  return out;
}

// Two skeletons over frames 1-5: "arm" bends from a segment into an arc and has a tube and a
// convolution skin; "leg" keeps its shape and writes no curve. Frame f writes arm.f.obj,
// arm_tube.f.obj, blob.f.vdb and blob.f.obj; a whole run adds arm_tube.pc2.
scene::Scene smallScene() {
  return scene::parse(fixtures::sceneText("", std::string(fixtures::kArmTube) + fixtures::kBlob),
                      "small.toml", ".");
}

constexpr std::size_t kFilesPerFrame = 4;

// A memory budget that holds one frame of `s` and not two (scene::frameBytes): one frame in
// flight, no room for the writer thread's.
double memoryForOneFrame(const scene::Scene& s) {
  return 1.5 * scene::frameBytes(s, scene::prepare(s).timelines);
}

scene::RunOptions into(const TempDir& dir) {
  scene::RunOptions o;
  o.out = dir.str();
  o.threads = 2;
  return o;
}

// Records what the run tells.
struct RecordingProgress : scene::Progress {
  std::vector<int> planned_, done;
  void planned(const std::vector<int>& frames) override { planned_ = frames; }
  void frameDone(int frame, std::size_t, std::size_t, double) override { done.push_back(frame); }
};

// Asks to stop once `after` frames are done (counted by the progress it is given), or at once.
struct StopAfter : io::Interrupter, scene::Progress {
  explicit StopAfter(int after) : after(after) {}
  int after;
  std::atomic<int> done{0};
  bool stopRequested() const override { return done >= after; }
  int signal() const override { return 15; }
  void frameDone(int, std::size_t, std::size_t, double) override { ++done; }
};

// The names of the temporaries anywhere under `dir`.
std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find("skelmorph-tmp") != std::string::npos)
      out.push_back(e.path().string());
  return out;
}

}  // namespace

TEST(Run, WritesEveryFrameWithItsRecordAndThePointCache) {
  const scene::Scene s = smallScene();
  TempDir dir{"run"};
  RecordingProgress progress;
  const scene::RunReport r = scene::run(s, into(dir), &progress);
  ASSERT_TRUE(r.finished());
  EXPECT_EQ(r.frames, (std::vector<int>{1, 2, 3, 4, 5}));
  EXPECT_EQ(r.complete, r.frames);
  EXPECT_EQ(progress.planned_, r.frames);
  std::sort(progress.done.begin(), progress.done.end());
  EXPECT_EQ(progress.done, r.frames);
  EXPECT_EQ(r.written, 5 * kFilesPerFrame + 1);  // and the tube's point cache
  EXPECT_EQ(r.kept, 0u);
  EXPECT_EQ(r.folder, dir.str());
  std::size_t bytes = 0;
  for (int f = 1; f <= 5; ++f) {
    const std::vector<scene::Output> outputs = scene::frameOutputs(s, dir.str(), f);
    ASSERT_EQ(outputs.size(), kFilesPerFrame);
    for (const scene::Output& o : outputs) {
      ASSERT_TRUE(fs::is_regular_file(o.path)) << o.path;
      bytes += fs::file_size(o.path);
      EXPECT_EQ(scene::recordState(o.path, scene::outputHash(s, o, f)), scene::RecordState::Current)
          << o.path;
    }
  }
  EXPECT_EQ(r.bytes, bytes);
  EXPECT_TRUE(fs::is_regular_file(dir.file("arm_tube.pc2")));
  EXPECT_TRUE(fs::is_regular_file(scene::recordPath(dir.file("arm_tube.pc2"))));
  EXPECT_FALSE(fs::exists(scene::frameName(dir.str(), "leg", 1, "obj"))) << "write_curve = false";
  EXPECT_TRUE(temporaries(dir.path).empty());
}

TEST(Run, RefusesFramesAndChunksTheSceneCannotTake) {
  const scene::Scene s = smallScene();
  TempDir dir{"run"};
  scene::RunOptions o = into(dir);
  o.frames = scene::FrameRange{4, 6, 1};
  try {
    scene::run(s, o);
    FAIL() << "frames past the scene's were taken";
  } catch (const scene::FrameSelectionError& e) {
    EXPECT_EQ(e.option(), scene::FrameSelectionError::Option::Frames);
    EXPECT_EQ(e.reason(),
              "frames 4-6 are outside the scene's frames 1-5 ([timeline] frames of "
              "small.toml)");
  }
  o.frames = scene::FrameRange{1, 5, 2};  // 1, 3, 5
  o.chunk = scene::Chunk{0, 4};
  try {
    scene::run(s, o);
    FAIL() << "4 chunks of 3 frames were taken";
  } catch (const scene::FrameSelectionError& e) {
    EXPECT_EQ(e.option(), scene::FrameSelectionError::Option::Chunk);
    EXPECT_EQ(e.reason(), "3 frame(s) to split (small.toml); use at most 3 chunks");
  }
  EXPECT_TRUE(fs::is_empty(dir.path)) << "a refused run wrote something";
  o.chunk = scene::Chunk{2, 3};
  EXPECT_EQ(scene::runFrames(s, o), (std::vector<int>{5}));
}

TEST(Run, TwoChunksWriteTheFilesOfOneRun) {
  const scene::Scene s = smallScene();
  TempDir whole, chunks;
  ASSERT_TRUE(scene::run(s, into(whole)).finished());
  std::vector<int> frames;
  for (long long i = 0; i < 2; ++i) {
    scene::RunOptions o = into(chunks);
    o.chunk = scene::Chunk{i, 2};
    const scene::RunReport r = scene::run(s, o);
    ASSERT_TRUE(r.finished());
    EXPECT_EQ(r.written, r.frames.size() * kFilesPerFrame) << "a chunk writes no point cache";
    frames.insert(frames.end(), r.frames.begin(), r.frames.end());
  }
  EXPECT_EQ(frames, (std::vector<int>{1, 2, 3, 4, 5})) << "every frame once, in order";
  EXPECT_FALSE(fs::exists(chunks.file("arm_tube.pc2")));
  EXPECT_EQ(scene::writeCaches(s, chunks.str()), 1u);  // what `skelmorph cache` does after
  const std::map<std::string, std::string> a = filesOf(whole.path), b = filesOf(chunks.path);
  EXPECT_EQ(a.size(), 2 * (5 * kFilesPerFrame + 1)) << "each file and its record";
  EXPECT_TRUE(a == b) << "the chunks' files differ from one run's";
}

TEST(Run, StoppedAfterTheFirstFrameLeavesCompleteFilesAndSaysSo) {
  const scene::Scene s = smallScene();
  TempDir dir, whole;
  ASSERT_TRUE(scene::run(s, into(whole)).finished());
  scene::RunOptions o = into(dir);
  o.threads = 1;  // one frame in flight and no writer thread: the stop comes before the second
  o.memory = memoryForOneFrame(s);
  StopAfter stop(1);
  const scene::RunReport r = scene::run(s, o, &stop, &stop);
  EXPECT_FALSE(r.finished());
  EXPECT_TRUE(r.interrupted);
  EXPECT_FALSE(r.error);
  EXPECT_EQ(r.signal, 15);
  EXPECT_EQ(r.complete, (std::vector<int>{1}));
  EXPECT_EQ(scene::describeComplete(r), "1 of 5 frames complete (1)");
  EXPECT_TRUE(temporaries(dir.path).empty());
  EXPECT_FALSE(fs::exists(dir.file("arm_tube.pc2"))) << "a stopped run wrote the point cache";
  // What is there is frame 1, each file as the whole run wrote it, and its record.
  const std::map<std::string, std::string> files = filesOf(dir.path), all = filesOf(whole.path);
  EXPECT_EQ(files.size(), 2 * kFilesPerFrame);
  for (const auto& [name, bytes] : files) {
    EXPECT_NE(name.find(".0001."), std::string::npos) << name;
    EXPECT_TRUE(all.count(name) && all.at(name) == bytes) << name << " is not the whole run's";
  }
}

// The same stop with the writer thread (one compute thread, a core to spare): two frames can
// be on their way when it comes, and either may be the one done first; what is complete is
// whole, what is on disk is the whole run's bytes, no temporary, no point cache.
TEST(Run, StoppedWithTheWriterLeavesCompleteFilesOnly) {
  if (tbb::info::default_concurrency() < 2) GTEST_SKIP() << "one core: no writer thread";
  const scene::Scene s = smallScene();
  TempDir dir, whole;
  ASSERT_TRUE(scene::run(s, into(whole)).finished());
  scene::RunOptions o = into(dir);
  o.threads = 1;
  StopAfter stop(1);
  const scene::RunReport r = scene::run(s, o, &stop, &stop);
  EXPECT_TRUE(r.interrupted);
  EXPECT_FALSE(r.error);
  EXPECT_GE(r.writerFrames, 1u);
  ASSERT_GE(r.complete.size(), 1u);
  EXPECT_LT(r.complete.size(), r.frames.size());
  EXPECT_TRUE(temporaries(dir.path).empty());
  EXPECT_FALSE(fs::exists(dir.file("arm_tube.pc2"))) << "a stopped run wrote the point cache";
  const std::map<std::string, std::string> files = filesOf(dir.path), all = filesOf(whole.path);
  for (const auto& [name, bytes] : files)
    EXPECT_TRUE(all.count(name) && all.at(name) == bytes) << name << " is not the whole run's";
  for (int f : r.complete)
    for (const scene::Output& out : scene::frameOutputs(s, dir.str(), f))
      EXPECT_EQ(scene::recordState(out.path, scene::outputHash(s, out, f)),
                scene::RecordState::Current)
          << out.path;
}

// Frame f's second file made read-only, then a run on one compute thread: the run fails with
// that file's message, frame f is not complete, its first file, handed to the commit thread
// before the failure, is whole (the whole run's bytes) with its record, no temporary is left.
// The report, for what the caller checks of where it failed.
scene::RunReport runFailingOnTheSecondFileOf(int f) {
  const scene::Scene s = smallScene();
  TempDir dir{"run"}, whole{"run"};
  EXPECT_TRUE(scene::run(s, into(whole)).finished());
  const std::vector<scene::Output> outputs = scene::frameOutputs(s, dir.str(), f);
  EXPECT_EQ(outputs.size(), kFilesPerFrame);
  { std::ofstream(outputs[1].path) << "kept"; }
  fs::permissions(outputs[1].path, fs::perms::owner_read | fs::perms::group_read);
  scene::RunOptions o = into(dir);
  o.threads = 1;
  const scene::RunReport r = scene::run(s, o);
  EXPECT_TRUE(r.error);
  try {
    if (r.error) std::rethrow_exception(r.error);
  } catch (const io::OutputError& e) {
    EXPECT_EQ(std::string(e.what()),
              outputs[1].path + ": is read-only; not replaced (make it writable or remove it)");
  }
  EXPECT_FALSE(r.finished());
  EXPECT_EQ(std::count(r.complete.begin(), r.complete.end(), f), 0);
  EXPECT_EQ(slurp(outputs[1].path), "kept");
  const scene::Output& first = outputs[0];
  EXPECT_EQ(slurp(first.path), slurp(fs::path(whole.str()) / fs::relative(first.path, dir.str())));
  EXPECT_EQ(scene::recordState(first.path, scene::outputHash(s, first, f)),
            scene::RecordState::Current);
  EXPECT_TRUE(temporaries(dir.path).empty());
  return r;
}

// A frame that fails after it wrote its first file (the second is a read-only file, refused
// on the thread that writes the frame) fails the run; its first file is still put in place
// with its record (under ASan: the record's job outlives the frame's thread, and must hold
// what it writes).
TEST(Run, AFrameThatFailsAfterItsFirstFileKeepsThatFileWhole) {
  runFailingOnTheSecondFileOf(3);
}

// One compute thread on a machine of two cores or more: the first frame is always handed to
// the idle writer thread (others when it is idle again), and the files are the bytes a run
// without the writer writes (as many threads as cores). Memory for one frame only: no writer.
TEST(Run, OneComputeThreadHandsFramesToTheWriterAndWritesTheSameFiles) {
  const int cores = tbb::info::default_concurrency();
  if (cores < 2) GTEST_SKIP() << "one core: the run has no writer thread";
  const scene::Scene s = smallScene();
  TempDir without{"run"}, with{"run"}, tight{"run"};
  scene::RunOptions all = into(without);
  all.threads = cores;
  const scene::RunReport reference = scene::run(s, all);
  ASSERT_TRUE(reference.finished());
  EXPECT_EQ(reference.writerFrames, 0u);
  scene::RunOptions one = into(with);
  one.threads = 1;
  const scene::RunReport r = scene::run(s, one);
  ASSERT_TRUE(r.finished());
  EXPECT_GE(r.writerFrames, 1u);
  EXPECT_LE(r.writerFrames, r.frames.size());
  EXPECT_EQ(r.complete, r.frames);
  EXPECT_EQ(r.written, reference.written);
  EXPECT_EQ(r.bytes, reference.bytes);
  EXPECT_EQ(filesOf(with.path), filesOf(without.path));
  scene::RunOptions small = into(tight);
  small.threads = 1;
  small.memory = memoryForOneFrame(s);
  const scene::RunReport alone = scene::run(s, small);
  ASSERT_TRUE(alone.finished());
  EXPECT_EQ(alone.writerFrames, 0u);
  EXPECT_EQ(filesOf(tight.path), filesOf(without.path));
}

// What the heap's arenas may keep beyond what they hold comes out of the memory budget, one
// pad an arena: with io::tuneHeap() (as skelmorph's main calls it) a budget of one and a half
// frames plus the pads of two threads' run (five) holds one frame in flight, where the pads
// alone would hold more.
TEST(Run, TheHeapsPadComesOutOfTheMemoryBudget) {
#ifdef SKELMORPH_SANITIZED
  GTEST_SKIP() << "a sanitizer's allocator: glibc's heap settings do not apply";
#endif
  io::tuneHeap();  // the process's heap settings only: nothing the tests compare changes
  ASSERT_GT(io::heapPadBytes(), 0u) << "glibc refused the heap's settings";
  const scene::Scene s = smallScene();
  const double frame = scene::frameBytes(s, scene::prepare(s).timelines);
  ASSERT_GT(5.0 * double(io::heapPadBytes()), 0.5 * frame) << "the pads must hold a frame more";
  struct Notes : scene::Progress {
    std::vector<std::string> lines;
    void note(const std::string& line) override { lines.push_back(line); }
  } notes;
  TempDir dir{"run"};
  scene::RunOptions o = into(dir);  // two threads: five pads
  o.memory = 1.5 * frame + 5.0 * double(io::heapPadBytes());
  const scene::RunReport r = scene::run(s, o, &notes);
  ASSERT_TRUE(r.finished());
  bool one = false;
  for (const std::string& line : notes.lines)
    one = one || line.find(": 1 frame(s) in flight fit in") != std::string::npos;
  EXPECT_TRUE(one) << "no note of one frame in flight";
}

// The same failure on the writer thread (the first frame always goes to the idle writer when
// there is one): reported as the frame's own thread would, the frame's first file kept whole.
TEST(Run, AFileThatFailsOnTheWriterThreadFailsItsFrameCleanly) {
  if (tbb::info::default_concurrency() < 2) GTEST_SKIP() << "one core: no writer thread";
  EXPECT_GE(runFailingOnTheSecondFileOf(1).writerFrames, 1u);
}

TEST(Run, SkipExistingRewritesOnlyWhatIsMissing) {
  const scene::Scene s = smallScene();
  TempDir dir, whole;
  ASSERT_TRUE(scene::run(s, into(whole)).finished());
  ASSERT_TRUE(scene::run(s, into(dir)).finished());
  fs::remove(scene::frameName(dir.str(), "arm_tube", 3, "obj"));
  fs::remove(scene::frameName(dir.str(), "blob", 4, "vdb"));
  scene::RunOptions o = into(dir);
  o.skipExisting = true;
  const scene::RunReport r = scene::run(s, o);
  ASSERT_TRUE(r.finished());
  EXPECT_EQ(r.written, 2u);
  EXPECT_EQ(r.kept, 5 * kFilesPerFrame - 2 + 1);  // the point cache too: its frame files are
  EXPECT_EQ(r.stale, 0u);                         // current again
  EXPECT_TRUE(filesOf(dir.path) == filesOf(whole.path)) << "the resumed run differs";
}

// A run with skipExisting stopped before it reached the frames that are
// complete on disk (kept, as a rerun keeps them) counts them as complete.
TEST(Run, StoppedResumeCountsTheFramesItKeeps) {
  const scene::Scene s = smallScene();
  TempDir dir{"run"};
  ASSERT_TRUE(scene::run(s, into(dir)).finished());
  fs::remove(scene::frameName(dir.str(), "arm", 5, "obj"));
  scene::RunOptions o = into(dir);
  o.skipExisting = true;
  StopAfter stop(0);  // stops at once: no frame starts
  const scene::RunReport r = scene::run(s, o, &stop, &stop);
  EXPECT_TRUE(r.interrupted);
  EXPECT_EQ(stop.done.load(), 0);
  EXPECT_EQ(r.complete, (std::vector<int>{1, 2, 3, 4}));
  EXPECT_EQ(scene::describeComplete(r), "4 of 5 frames complete (1-4)");
  // A file changed since its record was written (stale: a rerun rewrites it) does not count.
  std::ofstream(scene::frameName(dir.str(), "arm_tube", 2, "obj"), std::ios::app) << "# edited\n";
  const scene::RunReport again = scene::run(s, o, &stop, &stop);
  EXPECT_EQ(again.complete, (std::vector<int>{1, 3, 4}));
}

// A scene's frame is its timeline's curve at that frame, and the key itself
// at a key frame (memory and files sharing a shift of the frame, f + 1, passed every test that
// compares them); the run's point cache starts at the run's first frame (here 2, not 1) and
// holds each frame's tube in order.
TEST(Run, FramesAreTheTimelineAtTheirNumberAndTheCacheStartsAtTheFirst) {
  std::string text = fixtures::sceneText("", fixtures::kArmTube);
  const std::size_t at = text.find("frames = [1, 5]");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 15, "frames = [2, 5]");
  const scene::Scene s = scene::parse(text, "late.toml", ".");
  const scene::PreparedScene p = scene::prepare(s);
  const std::size_t arm = 0;
  ASSERT_EQ(s.skeletons[arm].name, "arm");
  for (int f = 2; f <= 5; ++f) {
    const morph::Curve want = p.timelines.timeline(arm).evaluate(f);
    EXPECT_EQ(scene::evaluateFrame(p, f).curves.at("arm").points, want.points) << "frame " << f;
  }
  // Frame 5 is a key: its curve is the key's points resampled to the skeleton's samples.
  const scene::Skeleton& sk = s.skeletons[arm];
  ASSERT_EQ(sk.keys.back().frame, 5);
  const std::vector<morph::Vec3> key =
      morph::resampleArcLength(sk.keys.back().points, sk.options.samples);
  EXPECT_LT(fixtures::maxDistance(scene::evaluateFrame(p, 5).curves.at("arm").points, key), 1e-9);
  EXPECT_GT(fixtures::maxDistance(scene::evaluateFrame(p, 4).curves.at("arm").points, key), 1e-3)
      << "frames 4 and 5 are alike: the comparison proves nothing";

  TempDir dir;
  ASSERT_TRUE(scene::run(s, into(dir)).finished());
  const skin::PointCache pc = skin::readPointCache(dir.file("arm_tube.pc2"));
  EXPECT_EQ(pc.info.first, 2);
  ASSERT_EQ(pc.info.frames, 4);
  for (int f = 2; f <= 5; ++f) {
    const skin::Mesh m = scene::evaluateFrame(p, f).tubes.at("arm_tube");
    ASSERT_EQ(std::size_t(pc.info.points), m.vertexCount());
    double d = 0;
    for (std::size_t v = 0; v < m.vertexCount(); ++v)
      for (int c = 0; c < 3; ++c)
        d = std::max(d,
                     std::abs(double(pc.xyz[(std::size_t(f - 2) * m.vertexCount() + v) * 3 + c]) -
                              m.positions[v][c]));
    EXPECT_LT(d, 1e-5) << "cache sample " << f - 2 << " is not frame " << f;
  }
}

// A frame in memory holds what its files hold: the curves' points exactly (the OBJ writer's
// shortest round-trip digits), the meshes' positions to the files' single precision and their
// triangles exactly, the grids' active voxels; and with up_axis = "y" the files turn it.
TEST(Run, FrameInMemoryIsWhatItsFilesHold) {
  openvdb::initialize();
  scene::Scene s = smallScene();
  const scene::FrameResult m = scene::evaluateFrame(s, 3);
  EXPECT_EQ(m.frame, 3);
  ASSERT_EQ(m.curves.size(), 2u);  // "leg" too, though it writes no file
  ASSERT_EQ(m.tubes.count("arm_tube"), 1u);
  ASSERT_EQ(m.convolutionMeshes.count("blob"), 1u);
  ASSERT_EQ(m.grids.count("blob"), 1u);
  TempDir dir, ydir;
  scene::RunOptions o = into(dir);
  o.frames = scene::FrameRange{3, 3, 1};
  ASSERT_TRUE(scene::run(s, o).finished());

  EXPECT_EQ(morph::readPolyline(scene::frameName(dir.str(), "arm", 3, "obj")),
            m.curves.at("arm").points);
  const scene::FrameResult other = scene::evaluateFrame(s, 2);
  EXPECT_NE(morph::readPolyline(scene::frameName(dir.str(), "arm", 3, "obj")),
            other.curves.at("arm").points)
      << "frames 2 and 3 are alike: the comparison proves nothing";
  auto expectMeshFile = [&](const std::string& path, const skin::Mesh& mesh) {
    SCOPED_TRACE(path);
    skin::Mesh back;
    preview::readMesh(path, &back);
    ASSERT_EQ(back.vertexCount(), mesh.vertexCount());
    ASSERT_GT(mesh.vertexCount(), 0u);
    EXPECT_EQ(back.triangles, mesh.triangles);
    double d = 0;
    for (std::size_t i = 0; i < mesh.vertexCount(); ++i)
      d = std::max(d, (back.positions[i] - mesh.positions[i]).norm());
    EXPECT_LT(d, 1e-6);  // OpenMesh reads floats
  };
  expectMeshFile(scene::frameName(dir.str(), "arm_tube", 3, "obj"), m.tubes.at("arm_tube"));
  expectMeshFile(scene::frameName(dir.str(), "blob", 3, "obj"), m.convolutionMeshes.at("blob"));

  openvdb::io::File vdb(scene::frameName(dir.str(), "blob", 3, "vdb"));
  vdb.open(false);
  const vdb::ConvolutionGrids& g = m.grids.at("blob");
  EXPECT_EQ(vdb.readGrid("surface")->activeVoxelCount(), g.surface->activeVoxelCount());
  EXPECT_EQ(vdb.readGrid("density")->activeVoxelCount(), g.density->activeVoxelCount());
  EXPECT_GT(g.surface->activeVoxelCount(), 0u);

  s.up = morph::UpAxis::Y;
  o.out = ydir.str();
  ASSERT_TRUE(scene::run(s, o).finished());
  EXPECT_EQ(morph::readPolyline(scene::frameName(ydir.str(), "arm", 3, "obj")),
            morph::toUpAxis(scene::evaluateFrame(s, 3).curves.at("arm").points, s.up));
}
