#include "skelmorph/scene/run.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include "skelmorph/io/atomic_file.h"
#include "skelmorph/io/commit_queue.h"
#include "skelmorph/io/heap.h"
#include "skelmorph/scene/budget.h"
#include "skelmorph/scene/caches.h"
#include "skelmorph/scene/clearance.h"
#include "skelmorph/scene/evaluate.h"
#include "skelmorph/scene/outputs.h"
#include "skelmorph/scene/preview.h"
#include "skelmorph/scene/record.h"

namespace skelmorph::scene {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Stops the frames of a run: when the caller's interrupter says so, or once a frame has failed.
class RunInterrupter final : public io::Interrupter {
 public:
  explicit RunInterrupter(io::Interrupter* outer) : outer_(outer) {}
  bool stopRequested() const override { return failed_ || (outer_ && outer_->stopRequested()); }
  int signal() const override { return outer_ ? outer_->signal() : 0; }
  void fail() { failed_ = true; }

 private:
  io::Interrupter* outer_;
  std::atomic<bool> failed_{false};
};

// Warns of every contact on the run's frames (at most 20 lines, then a count); throws
// InputError naming the first contact whose skeleton says self_intersection = "error" on ANY
// frame of the scene ([timeline] frames), whatever the frames or the chunk pick: every chunk of
// a farm run refuses alike, as "avoid" decides over the whole animation.
void reportSelfIntersections(const Scene& s, const Timelines& timelines,
                             const std::vector<int>& frames, Progress& progress,
                             const io::Interrupter* interrupter) {
  std::size_t shown = 0, errors = 0;
  std::string firstError;
  const bool anyError = std::any_of(s.skeletons.begin(), s.skeletons.end(), [](const Skeleton& sk) {
    return sk.selfIntersection == SelfIntersection::Error;
  });
  for (int f = anyError ? s.first : 0; anyError ? f <= s.last : f < int(frames.size()); ++f) {
    const int frame = anyError ? f : frames[f];
    const bool run = !anyError || std::binary_search(frames.begin(), frames.end(), frame);
    io::checkInterrupt(interrupter);
    for (const SkinContact& c :
         frameContacts(s, evaluate(s, timelines, frame), frame, interrupter)) {
      if (c.policy == SelfIntersection::Error) {
        if (errors++ == 0) firstError = describe(c);
        continue;
      }
      if (run && shown++ < 20) progress.warning("self-intersection: " + describe(c));
    }
  }
  if (shown > 20) progress.warning(std::to_string(shown - 20) + " more self-intersection(s)");
  if (errors > 0)
    throw io::InputError(s.path + ": self-intersection: " + firstError +
                         (errors > 1 ? " (and " + std::to_string(errors - 1) + " more)" : "") +
                         "; the skeleton's self_intersection is \"error\" (decided over every "
                         "frame of the scene, whatever --frames or --chunk pick): nothing is "
                         "written");
}

// Creates the output folder and removes the temporaries that dead writers left in it.
void prepareFolder(const std::string& dir, Progress& progress) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw io::OutputError(dir + ": cannot create the output folder" +
                          (ec ? ": " + ec.message() : ""));
  const std::size_t stale =
      io::removeDeadTemporaries(dir) + io::removeDeadTemporaries(recordFolder(dir));
  if (stale > 0)
    progress.note("removed " + std::to_string(stale) + " unfinished file(s) of an earlier run");
}

struct FramePlan {
  std::size_t inFlight = 1;  // frames computed at once
  std::size_t writer = 0;    // frames a writer thread (FrameWriter) beside them may hold
};

// Frames in flight: as many as there are threads, unless memory holds fewer; and a writer
// thread when there is a core the threads leave free (--threads under the cores this process
// may use: a farm's task pinned to its cores gets none), holding the frames memory holds
// beyond those in flight, two at most (the one it writes and one waiting).
FramePlan planFrames(const Scene& s, const Timelines& timelines, std::size_t frames,
                     const RunOptions& options, Progress& progress) {
  const double perFrame = frameBytes(s, timelines);
  const int threads =
      options.threads > 0 ? options.threads : tbb::this_task_arena::max_concurrency();
  // Less what the heap's arenas may keep beyond what they hold (io::tuneHeap's pad): about
  // one arena a thread, the compute threads' and the main, writer and commit threads'.
  const double budget = std::max(0.0, (options.memory > 0 ? options.memory : memoryBudget()) -
                                          double(threads + 3) * double(io::heapPadBytes()));
  // Clamped before the cast: a tiny frame in a large budget (or a budget of 1e300 from
  // --memory) would overflow the conversion.
  const double fits = perFrame > 0 ? std::min(budget / perFrame, double(1 << 20)) : 1 << 20;
  const std::size_t fit = static_cast<std::size_t>(fits);
  const std::size_t inFlight =
      std::max<std::size_t>(1, std::min({fit, std::size_t(threads), frames}));
  if (fit < std::size_t(threads) && frames > 1) {
    if (fit == 0)
      progress.warning("a frame takes about " + describeBytes(perFrame) + ", more than " +
                       describeBytes(budget) + " of memory; running one frame at a time");
    else
      progress.note("a frame takes about " + describeBytes(perFrame) + ": " +
                    std::to_string(inFlight) + " frame(s) in flight fit in " +
                    describeBytes(budget));
  }
  const bool spareCore = threads < tbb::info::default_concurrency();  // the affinity mask's
  const std::size_t writer = spareCore && frames > 1 && fit > inFlight ? fit - inFlight : 0;
  return {inFlight, std::min<std::size_t>(writer, 2)};
}

// One more thread that writes frames' files while the frames' threads compute the next ones.
// It holds up to `capacity` frames (the one it writes and those waiting, in order); a frame's
// thread that finds it full writes its frame itself, so no thread waits for another, and a
// waiting frame keeps the writer busy while that thread writes. Capacity 0: no thread, every
// frame is written where it was computed.
class FrameWriter {
 public:
  explicit FrameWriter(std::size_t capacity) : capacity_(capacity) {
    if (capacity_ > 0) thread_ = std::thread([this] { loop(); });
  }
  ~FrameWriter() {
    {
      std::lock_guard<std::mutex> lock(lock_);
      closing_ = true;
    }
    wake_.notify_all();
    if (thread_.joinable()) thread_.join();  // after the jobs it holds
  }
  FrameWriter(const FrameWriter&) = delete;
  FrameWriter& operator=(const FrameWriter&) = delete;

  // Takes `job` (which must not throw) to run it on the writer's thread after those it holds;
  // false, `job` untouched, when it holds `capacity` already or there is no writer.
  bool offer(std::function<void()>& job) {
    {
      std::lock_guard<std::mutex> lock(lock_);
      if (held_ >= capacity_) return false;
      waiting_.push_back(std::move(job));
      ++held_;
    }
    wake_.notify_all();
    return true;
  }

  // Waits until every job it took is done.
  void drain() {
    std::unique_lock<std::mutex> lock(lock_);
    idle_.wait(lock, [this] { return held_ == 0; });
  }

 private:
  void loop() {
    std::unique_lock<std::mutex> lock(lock_);
    for (;;) {
      wake_.wait(lock, [this] { return !waiting_.empty() || closing_; });
      if (waiting_.empty()) return;
      std::function<void()> job = std::move(waiting_.front());
      waiting_.pop_front();
      lock.unlock();
      job();
      job = nullptr;  // what it holds freed before the frame counts as gone
      lock.lock();
      --held_;
      idle_.notify_all();
    }
  }

  const std::size_t capacity_;
  std::mutex lock_;
  std::condition_variable wake_, idle_;
  std::deque<std::function<void()>> waiting_;  // taken, not yet started
  std::size_t held_ = 0;                       // waiting and running
  bool closing_ = false;
  std::thread thread_;  // last: started once the rest is made
};

// The frames of a run written by a TBB pipeline: what its frames share, and what they add up
// to in the report.
class FramePipeline {
 public:
  // `signals`: the caller's interrupter, whose stop keeps the files still waiting for their
  // commit out (a frame that fails does not: the frames done before it stay done).
  FramePipeline(const PreparedScene& p, const std::string& dir, bool skipExisting,
                const preview::Camera* camera, Progress& progress, RunInterrupter& stop,
                io::Interrupter* signals, std::size_t writer, RunReport& report)
      : p_(p),
        dir_(dir),
        skipExisting_(skipExisting),
        camera_(camera),
        progress_(progress),
        stop_(stop),
        report_(report),
        commits_(signals),
        writer_(writer) {}

  // A pipeline, not a parallel loop: at most inFlight frames are built at once, while every
  // thread stays free for the work inside a frame (convolution leaves, tube rings, tiles).
  void run(std::size_t inFlight, Clock::time_point start) {
    start_ = start;
    report_.tightFrames.assign(p_.scene.tubes.size(), 0);
    std::size_t next = 0;
    auto produce = [&](tbb::flow_control& fc) -> std::size_t {
      if (next == report_.frames.size() || stop_.stopRequested()) {
        fc.stop();
        return 0;
      }
      return next++;
    };
    auto work = [&](std::size_t k) { frame(report_.frames[k]); };
    tbb::parallel_pipeline(
        inFlight, tbb::make_filter<void, std::size_t>(tbb::filter_mode::serial_in_order, produce) &
                      tbb::make_filter<std::size_t, void>(tbb::filter_mode::parallel, work));
    writer_.drain();   // every frame's files written,
    commits_.drain();  // and in place, or its failure reported
    std::sort(report_.complete.begin(), report_.complete.end());
  }

 private:
  // A frame is computed on a pipeline thread and its files written there or, when the writer
  // has room for it, on the writer's thread while this one computes the next frame; the files are
  // synced and renamed, and their records written, on the commit queue's thread, where the
  // frame is then counted.
  void frame(int f) {
    auto st = std::make_shared<FrameStats>();
    io::CommitQueue::Batch batch = commits_.batch();
    std::shared_ptr<ComputedFrame> computed;
    if (!guarded(batch, [&] {
          computed = computeFrame(p_.scene, p_.timelines, f, dir_, skipExisting_, camera_, &stop_,
                                  *st, &p_.deforms);
        }))
      return;
    const bool toWrite = computed != nullptr;
    // The job owns the frame (its grids and meshes freed before the files wait for the disk).
    std::function<void()> write = [this, f, st, computed = std::move(computed), batch]() mutable {
      try {
        if (computed && !guarded(batch, [&] { writeFiles(*computed, &stop_, &batch, st); })) return;
        computed.reset();
        batch.end([this, f, st](std::exception_ptr error) { committed(f, *st, error); });
      } catch (...) {  // out of memory for the batch's own bookkeeping: the run fails cleanly
        failed(std::current_exception());
      }
    };
    if (toWrite && writer_.offer(write)) {
      std::lock_guard<std::mutex> lock(lock_);
      ++report_.writerFrames;
    } else {
      write();
    }
  }

  // Runs `work` in a TBB context of its own: when another frame fails, the pipeline is
  // cancelled, and that must not cut short the parallel loops inside this frame (a cut-short
  // loop leaves grids half computed); the frame stops at `stop_` instead. A failure is
  // reported and ends the batch (what the frame wrote before it is still put in place): false.
  bool guarded(io::CommitQueue::Batch& batch, const std::function<void()>& work) {
    try {
      tbb::task_group_context context(tbb::task_group_context::isolated);
      tbb::task_group group(context);
      group.run_and_wait(work);
      return true;
    } catch (...) {
      failed(std::current_exception());
      batch.end(nullptr);
      return false;
    }
  }

  // An Interrupted frame is just not complete; any other failure stops the run.
  void failed(std::exception_ptr error) {
    try {
      std::rethrow_exception(error);
    } catch (const io::Interrupted&) {
      return;
    } catch (...) {
    }
    std::lock_guard<std::mutex> lock(lock_);
    if (!report_.error) report_.error = error;
    stop_.fail();
  }

  // On the commit queue's thread, once frame f's files are in place (or failed).
  void committed(int f, const FrameStats& st, std::exception_ptr error) {
    if (error) return failed(error);
    std::lock_guard<std::mutex> lock(lock_);
    report_.written += st.written;
    report_.kept += st.kept;
    report_.stale += st.stale;
    report_.bytes += st.bytes;
    for (int t : st.tightTubes)
      ++report_.tightFrames[t];
    report_.complete.push_back(f);
    progress_.frameDone(f, report_.complete.size(), report_.frames.size(), secondsSince(start_));
  }

  const PreparedScene& p_;
  const std::string& dir_;
  const bool skipExisting_;
  const preview::Camera* camera_;
  Progress& progress_;
  RunInterrupter& stop_;
  RunReport& report_;
  Clock::time_point start_;
  std::mutex lock_;
  io::CommitQueue commits_;  // destroyed (drained) after the writer, whose frames it commits
  FrameWriter writer_;       // last: destroyed (drained) first
};

// With --skip-existing, the frames of the run that a stop or a failure left unreached but
// whose every file is current (a rerun keeps them all) are complete too.
void addCurrentFrames(const Scene& s, const std::string& dir, RunReport& report) {
  const RecordHasher hasher(s);
  const std::vector<int> reached = report.complete;
  for (int f : report.frames) {
    if (std::binary_search(reached.begin(), reached.end(), f)) continue;
    const std::vector<Output> outputs = frameOutputs(s, dir, f);
    if (std::all_of(outputs.begin(), outputs.end(), [&](const Output& o) {
          return recordState(o.path, hasher.hash(o, f)) == RecordState::Current;
        }))
      report.complete.push_back(f);
  }
  std::sort(report.complete.begin(), report.complete.end());
}

// The files of the sequence, once its frames are in place: the preview's sheets, and the
// point caches when the run holds every frame of the scene (a farm's chunk leaves them to
// `skelmorph cache`). Caches are kept under skipExisting only when their records say they
// were made from the frame files there now (and at the frame range, format and fps of the
// scene now).
void writeSequence(const PreparedScene& p, const std::string& dir, bool skipExisting,
                   const preview::Camera& camera, io::Interrupter* stop, RunReport& report) {
  const Scene& s = p.scene;
  if (s.preview.enabled) report.written += writeSheets(s, p.timelines, dir, camera);
  // The run's frames are distinct and within first..last: all of them when they are as many.
  const bool everyFrame = report.frames.size() == std::size_t(s.last - (long long)s.first + 1);
  if (!everyFrame) return;
  const CacheStats c = writeCaches(s, dir, skipExisting, stop, &p);
  report.written += c.written;
  report.kept += c.kept;
  report.stale += c.stale;
}

}  // namespace

double memoryBytes(double gib, const std::string& what) {
  if (!(gib > 0) || !std::isfinite(gib))
    throw io::InputError(what + " must be a positive number of GiB");
  return gib * kGiB;
}

std::vector<int> runFrames(const Scene& s, const RunOptions& options) {
  using Option = FrameSelectionError::Option;
  FrameRange range{s.first, s.last, 1};
  if (options.frames) {
    range = *options.frames;
    const std::string name =
        "frames " + std::to_string(range.first) + "-" + std::to_string(range.last);
    if (range.step < 1 || range.last < range.first)
      throw FrameSelectionError(
          Option::Frames,
          name + ":" + std::to_string(range.step) + ": expected FIRST <= LAST and STEP >= 1",
          "expected FIRST <= LAST and STEP >= 1");
    if (range.first < s.first || range.last > s.last) {
      const std::string reason = name + " are outside the scene's frames " +
                                 std::to_string(s.first) + "-" + std::to_string(s.last) +
                                 " ([timeline] frames of " + s.path + ")";
      throw FrameSelectionError(Option::Frames, reason, reason);
    }
  }
  // At most the scene's range (scene-format.md), checked above before the list is made.
  std::vector<int> frames;
  frames.reserve(static_cast<std::size_t>((long long)range.last - range.first) / range.step + 1);
  for (long long f = range.first; f <= range.last; f += range.step)
    frames.push_back(static_cast<int>(f));
  if (!options.chunk) return frames;
  const long long i = options.chunk->index, n = options.chunk->count;
  const long long total = static_cast<long long>(frames.size());
  const std::string name = "chunk " + std::to_string(i) + "/" + std::to_string(n) + ": ";
  if (n < 1 || i < 0 || i >= n)
    throw FrameSelectionError(Option::Chunk, name + "expected I/N, 0 <= I < N",
                              "expected I/N, 0 <= I < N");
  if (n > total) {
    const std::string reason = std::to_string(total) + " frame(s) to split (" + s.path +
                               "); use at most " + std::to_string(total) + " chunks";
    throw FrameSelectionError(Option::Chunk, name + reason, reason);
  }
  // Chunk i: frames [i*total/n, (i+1)*total/n): contiguous, sizes differ by at most one,
  // and the chunks 0..n-1 together are every frame exactly once.
  const auto begin = frames.begin() + static_cast<std::ptrdiff_t>(i * total / n);
  const auto end = frames.begin() + static_cast<std::ptrdiff_t>((i + 1) * total / n);
  return {begin, end};
}

std::string describeComplete(const RunReport& report) {
  std::vector<int> done = report.complete;
  std::sort(done.begin(), done.end());
  std::string text = std::to_string(done.size()) + " of " + std::to_string(report.frames.size()) +
                     " frames complete";
  if (done.empty()) return text;
  text += " (";
  for (std::size_t i = 0; i < done.size();) {
    std::size_t j = i;
    while (j + 1 < done.size() && done[j + 1] == done[j] + 1)
      ++j;
    text +=
        (i ? ", " : "") + std::to_string(done[i]) + (j > i ? "-" + std::to_string(done[j]) : "");
    i = j + 1;
  }
  return text + ")";
}

RunReport run(const Scene& scene, const RunOptions& options, Progress* progress,
              io::Interrupter* interrupter) {
  Progress silent;
  Progress& out = progress ? *progress : silent;
  RunReport report;
  report.frames = runFrames(scene, options);
  out.planned(report.frames);
  // Blend choices of skeletons that avoid self-intersection (over the whole animation, so
  // every chunk of a farm run chooses alike), then the contacts of this run's frames: warned
  // of, or the scene refused before anything is written ("error").
  // A stop meanwhile (loop timelines, the "avoid" choices, the contact search poll it) writes
  // nothing and reports what the folder already holds, as a stop between frames does.
  std::optional<PreparedScene> prepared;
  try {
    prepared.emplace(prepare(scene, interrupter));
    for (const std::string& line : prepared->choices)
      out.note(line);
    reportSelfIntersections(prepared->scene, prepared->timelines, report.frames, out, interrupter);
  } catch (const io::Interrupted&) {
    report.interrupted = true;
    report.signal = interrupter ? interrupter->signal() : 0;
    report.folder = options.out.empty() ? scene.folder : options.out;
    if (options.skipExisting) addCurrentFrames(scene, report.folder, report);
    return report;
  }
  const PreparedScene& p = *prepared;
  const Scene& s = p.scene;
  report.folder = options.out.empty() ? s.folder : options.out;
  prepareFolder(report.folder, out);
  // The camera is fixed for the sequence; framing it evaluates every frame, so only for previews.
  const preview::Camera camera =
      s.preview.enabled ? previewCamera(s, p.timelines) : preview::Camera{};
  std::unique_ptr<tbb::global_control> limit;
  if (options.threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                  options.threads);
  const FramePlan plan = planFrames(s, p.timelines, report.frames.size(), options, out);
  const Clock::time_point start = Clock::now();
  RunInterrupter stop(interrupter);  // the caller's stop, or a frame that failed
  FramePipeline(p, report.folder, options.skipExisting, s.preview.enabled ? &camera : nullptr, out,
                stop, interrupter, plan.writer, report)
      .run(plan.inFlight, start);
  report.interrupted = interrupter && interrupter->stopRequested();
  if (report.interrupted) report.signal = interrupter->signal();
  if (report.finished())
    writeSequence(p, report.folder, options.skipExisting, camera, &stop, report);
  else if (options.skipExisting)
    addCurrentFrames(s, report.folder, report);
  report.seconds = secondsSince(start);
  return report;
}

}  // namespace skelmorph::scene