#include "skelmorph/scene/evaluate.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <sstream>

#include "skelmorph/morph/mix.h"
#include "skelmorph/morph/resample.h"
#include "timelines_counters.h"

namespace skelmorph::scene {

double Shape::weightAt(double frame) const {
  if (weightFrames.size() == 1) return weightValues[0];
  // The slider's keys as a field over [0, 1]: its interpolation, ends held.
  const double f0 = weightFrames.front(), f1 = weightFrames.back();
  morph::ScalarField f;
  f.interp = weightInterp;
  f.value = weightValues;
  for (double x : weightFrames)
    f.position.push_back((x - f0) / (f1 - f0));
  f.position.back() = 1;
  return f((frame - f0) / (f1 - f0));
}

namespace {

// The key of skeleton `sk` whose curve the timeline refuses (as resampled to the skeleton's
// samples: a closed line doubling back resamples onto itself), by its place in the scene;
// returns when every key is a valid curve.
void requireValidKeys(const Scene& s, const Skeleton& sk) {
  for (std::size_t k = 0; k < sk.keys.size(); ++k) {
    const Key& key = sk.keys[k];
    std::string what = "skeleton '" + sk.name + "' key " + std::to_string(k);
    try {
      if (sk.options.samples >= 2) {
        what += " resampled to " + std::to_string(sk.options.samples) +
                " points (samples = " + std::to_string(sk.options.samples) + ")";
        morph::validatePolyline(morph::resampleArcLength(key.points, sk.options.samples),
                                what.c_str());
      } else {
        morph::validatePolyline(key.points, what.c_str());
      }
    } catch (const morph::InvalidCurve& e) {
      if (key.line > 0) throw SceneError(s.path, key.line, key.column, e.what());
      throw SceneError(s.path + ": " + e.what());
    }
  }
}

std::atomic<std::size_t> mixerCount{0};

// A skeleton's blend shapes: its key (the base) and its shapes encoded, once per Timelines.
morph::Mixer shapeMixer(const Scene& s, const Skeleton& sk) {
  ++mixerCount;
  std::vector<morph::Key> keys;
  keys.push_back({sk.options.samples >= 2
                      ? morph::resampleArcLength(sk.keys[0].points, sk.options.samples)
                      : sk.keys[0].points,
                  sk.keys[0].twist});
  for (const Shape& sh : sk.shapes)
    keys.push_back({sh.points, sh.twist});
  try {
    return morph::Mixer(keys, sk.options.blend);  // closed: the key and its shapes are loops
  } catch (const morph::Error& e) {
    throw SceneError(s.path + ": skeleton '" + sk.name + "': its blend shapes: " + e.what());
  }
}

// The mix at `frame` (morph::Mixer::evaluateRelative): each shape's weight at this frame
// times its mask, the base taking the rest.
void mixShapes(const Scene& s, const Skeleton& sk, const morph::Mixer& mixer, double frame,
               morph::Curve& out) {
  std::vector<morph::ScalarField> weights;
  for (const Shape& sh : sk.shapes) {
    morph::ScalarField w = sh.mask;
    const double slider = sh.weightAt(frame);
    for (double& v : w.value)
      v *= slider;
    weights.push_back(std::move(w));
  }
  try {
    mixer.evaluateRelative(weights, out);
  } catch (const morph::Error& e) {
    std::ostringstream at;
    at << frame;
    throw SceneError(s.path + ": skeleton '" + sk.name + "' at frame " + at.str() +
                     ": its blend shapes: " + e.what());
  }
}

// The frames a run evaluates (the scene's frames and the half frames its velocities take) are
// mixed once when the scene is prepared: an extrapolating weight that would shrink an edge to
// nothing is found before anything is written, not by that frame mid-run. Every half frame
// when that is at most 2e7 point-shape evaluations (0.2 s; 2e6 frames of 64 points and three
// shapes would take 10 s), else the frames where a slider has a key and the ends: between
// them linear sliders move linearly, and so do the edge lengths, which are linear in the
// weights (smooth sliders are monotone there, so their extremes are the ends too, one by one).
void requireShapesMixEveryFrame(const Scene& s, const Skeleton& sk, const morph::Mixer& mixer) {
  morph::Curve scratch;
  const double lo = s.first - 0.5, hi = s.last + 0.5;
  // A loop's mix closes along a path of about 33 closures of some 20 steps each. Past the cap,
  // the keyed frames check the lengths (linear in the weights) but not the closure between
  // them: a loop that does not close there fails at that frame in the run (docs/blend-shapes.md).
  const double work = 2 * (hi - lo + 1) * double(pointCount(sk)) * double(sk.shapes.size()) *
                      (sk.options.blend.closed ? 600.0 : 1.0);
  if (work <= 2e7) {
    for (double f = lo; f <= hi; f += 0.5)
      mixShapes(s, sk, mixer, f, scratch);
    return;
  }
  std::vector<double> frames{lo, hi};
  for (const Shape& sh : sk.shapes)
    for (double f : sh.weightFrames)
      if (f > lo && f < hi) frames.push_back(std::round(2 * f) / 2);  // a run's half frames
  std::sort(frames.begin(), frames.end());
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  for (double f : frames)
    mixShapes(s, sk, mixer, f, scratch);
}

}  // namespace

std::shared_ptr<const Timelines::Entry> Timelines::build(
    const Scene& s, std::size_t i, const io::Interrupter* interrupter,
    const std::vector<morph::KeyPoints>& resampled) {
  const Skeleton& sk = s.skeletons[i];
  std::optional<morph::Mixer> mixer;
  if (!sk.shapes.empty()) {
    mixer.emplace(shapeMixer(s, sk));
    requireShapesMixEveryFrame(s, sk, *mixer);
  }
  std::vector<morph::Key> keys;
  std::vector<double> times;
  for (const Key& k : sk.keys) {
    keys.push_back({k.points, k.twist});
    times.push_back(k.frame);
  }
  std::vector<morph::KeyPoints> kept = resampled;
  if (keys.size() == 1) {  // one key: the same curve on every frame
    keys.push_back(keys[0]);
    times.push_back(times[0] + 1);
    if (!kept.empty()) kept.resize(2, kept[0]);
  }
  try {
    return std::make_shared<const Entry>(
        Entry{morph::Timeline(keys, times, sk.options, kept, interrupter), std::move(mixer)});
  } catch (const morph::Error& e) {
    requireValidKeys(s, sk);  // a key's curve: named by its line and column
    throw SceneError(s.path + ": skeleton '" + sk.name + "': " + e.what());
  }
}

void Timelines::rebuild(const Scene& s, std::size_t i, const io::Interrupter* interrupter) {
  skeletons_.at(i) = build(s, i, interrupter);
}

namespace {

// Bit for bit, not by value: -0.0 == 0.0, and the resampled points of one are not the other's.
bool sameBits(const std::vector<morph::Vec3>& a, const std::vector<morph::Vec3>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(morph::Vec3)) == 0);
}

}  // namespace

void Timelines::rebuild(const Scene& s, std::size_t i, const Scene& before,
                        const io::Interrupter* interrupter) {
  const std::vector<morph::KeyPoints>& had = skeletons_.at(i)->timeline.resampledKeys();
  const Skeleton& sk = s.skeletons.at(i);
  const Skeleton& old = before.skeletons.at(i);
  std::vector<morph::KeyPoints> kept(sk.keys.size());
  if (sk.options.samples == old.options.samples && old.keys.size() <= had.size())
    for (std::size_t k = 0; k < sk.keys.size() && k < old.keys.size(); ++k)
      if (sameBits(sk.keys[k].points, old.keys[k].points)) kept[k] = had[k];
  skeletons_.at(i) = build(s, i, interrupter, kept);
}

Timelines buildTimelines(const Scene& s, const io::Interrupter* interrupter) {
  Timelines out;
  for (std::size_t i = 0; i < s.skeletons.size(); ++i)
    out.skeletons_.push_back(Timelines::build(s, i, interrupter));
  return out;
}

std::vector<morph::Curve> evaluate(const Scene& s, const Timelines& timelines, double frame) {
  if (timelines.size() != s.skeletons.size())
    throw SceneError(s.path + ": evaluate: timelines of " + std::to_string(timelines.size()) +
                     " skeletons for a scene of " + std::to_string(s.skeletons.size()));
  std::vector<morph::Curve> curves(s.skeletons.size());
  for (std::size_t i = 0; i < s.skeletons.size(); ++i) {
    if (const morph::Mixer* mixer = timelines.mixer(i))
      mixShapes(s, s.skeletons[i], *mixer, frame, curves[i]);
    else
      timelines.timeline(i).evaluate(frame, curves[i]);
    const int parent = s.skeletons[i].parent;
    if (parent < 0) continue;
    morph::Vec3 P = curves[parent].points.front();
    morph::Quat R = curves[parent].frames.front();
    morph::frameAt(curves[parent], s.skeletons[i].attachAt, P, R);
    for (morph::Vec3& p : curves[i].points)
      p = P + R * p;
    for (morph::Quat& q : curves[i].frames)
      q = (R * q).normalized();
  }
  return curves;
}

std::vector<vdb::ConvolutionCurve> convolutionCurves(const Convolution& c,
                                                     const std::vector<morph::Curve>& curves) {
  std::vector<vdb::ConvolutionCurve> cc;
  for (int i : c.skeletons)
    cc.push_back({curves[i].points, c.radius, 1.0});
  return cc;
}

namespace detail {

std::size_t mixersBuilt() {
  return mixerCount.load();
}

}  // namespace detail
}  // namespace skelmorph::scene