// A timeline of K >= 2 key curves at increasing times, blended with [Lazarus 1995].
#pragma once

#include <memory>
#include <vector>

#include "skelmorph/morph/blend.h"

namespace skelmorph::morph {

struct TimelineOptions {
  enum class Interp {
    Linear,  ///< the paper's blend between the two neighbouring keys
    Smooth,  ///< every interpolated quantity C1 in time across keys (see below)
  };
  BlendOptions blend;              ///< method, frames, twist mode, roll, speed (linear only)
  Interp interp = Interp::Linear;  ///< default linear
  int samples = 0;                 ///< resample every key to this many points (0: keep, >= 2)
};

inline constexpr io::NameTable<TimelineOptions::Interp, 2> kTimelineInterpNames{
    {{TimelineOptions::Interp::Linear, "linear"}, {TimelineOptions::Interp::Smooth, "smooth"}}};

/// A key's points as a timeline blends them (resampled), shared, never changed once made.
using KeyPoints = std::shared_ptr<const std::vector<Vec3>>;

/// Keys at strictly increasing times (any unit, typically frames). `Smooth` uses monotone
/// cubic Hermite (Fritsch-Carlson, C1, no overshoot) in time on the edge lengths and
/// angles and the twist, Catmull-Rom on the first point, and cubic Bezier quaternion
/// splines (De Casteljau with slerp, control points from the finite-difference angular
/// velocity) on the q_i and R_0. With two keys every spline degenerates to the linear blend.
class Timeline {
 public:
  /// Throws InvalidArgument for fewer than 2 keys, times not strictly increasing,
  /// different point counts (when samples = 0) and bad options; InvalidCurve names the key.
  /// `interrupter` is polled while the segments' Blenders are built (a loop's continuation
  /// takes seconds for hundreds of points; io::Interrupted), and not kept.
  Timeline(const std::vector<Key>& keys, const std::vector<double>& times,
           const TimelineOptions& options = {}, const io::Interrupter* interrupter = nullptr);
  /// The same timeline, bit for bit, with key k's resampled points taken from `resampled[k]`
  /// where it is not null instead of resampled again: what resampledKeys() of a timeline of
  /// the same `samples` holds for the same key points (scene::Timelines::rebuild after one key
  /// changed, or the blend options did). Entries past the keys, or all with samples = 0, are
  /// not read.
  Timeline(const std::vector<Key>& keys, const std::vector<double>& times,
           const TimelineOptions& options, const std::vector<KeyPoints>& resampled,
           const io::Interrupter* interrupter = nullptr);
  ~Timeline();
  Timeline(Timeline&&) noexcept;
  Timeline& operator=(Timeline&&) noexcept;

  /// The blended curve at `time`; times outside the keys clamp to the first/last key. With
  /// options.blend.closed every key must be closed (isClosed): keys are encoded as loops, each
  /// wound against the one before (bestWinding), and every curve is closed by closeChain().
  void evaluate(double time, Curve& out) const;
  Curve evaluate(double time) const;

  const std::vector<double>& times() const { return times_; }
  int pointCount() const;
  /// Every key's points resampled to options.samples (one a key, shared with the timelines
  /// built from them); empty with samples = 0, where the keys' own points are blended.
  const std::vector<KeyPoints>& resampledKeys() const { return resampled_; }

 private:
  struct Smooth;
  std::vector<double> times_;
  TimelineOptions options_;
  std::vector<Blender> segments_;     // linear
  std::unique_ptr<Smooth> smooth_;    // smooth
  std::size_t seam_ = 0;              // loops: the keys' vertex their arrays start at (loopSeam)
  std::vector<KeyPoints> resampled_;  // samples >= 2: each key resampled (resampledKeys)
  std::vector<Intrinsic> encodeKeys(const std::vector<Key>& keys,
                                    const std::vector<KeyPoints>& resampled);
  void evaluateOpen(double time, Curve& out) const;
  void evaluateSmoothLoop(std::size_t segment, double t, double time, Curve& out) const;
};

}  // namespace skelmorph::morph