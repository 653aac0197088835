#include "skelmorph/morph/timeline.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <string>

#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

#include "skelmorph/io/text.h"
#include "skelmorph/morph/closure.h"
#include "skelmorph/morph/error.h"
#include "skelmorph/morph/resample.h"
#include "skelmorph/morph/rotation.h"

namespace skelmorph::morph {
namespace {

// Cubic Bezier on the 3-sphere by De Casteljau with slerps.
Quat bezier(const Quat& p0, const Quat& p1, const Quat& p2, const Quat& p3, double t) {
  const Quat a = slerp(p0, p1, t), b = slerp(p1, p2, t), c = slerp(p2, p3, t);
  return slerp(slerp(a, b, t), slerp(b, c, t), t).normalized();
}

// Finite-difference tangents of a Catmull-Rom spline over non-uniform times.
std::vector<double> catmullRomTangents(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = x.size();
  std::vector<double> m(n);
  m[0] = (y[1] - y[0]) / (x[1] - x[0]);
  m[n - 1] = (y[n - 1] - y[n - 2]) / (x[n - 1] - x[n - 2]);
  for (std::size_t k = 1; k + 1 < n; ++k)
    m[k] = (y[k + 1] - y[k - 1]) / (x[k + 1] - x[k - 1]);
  return m;
}

// One scalar per key and per element, with Hermite tangents in time.
struct ScalarTrack {
  std::vector<std::vector<double>> value, slope;  // [key][element]
  void build(const std::vector<double>& times, const std::vector<std::vector<double>>& perKey,
             bool monotone) {
    const std::size_t K = perKey.size(), n = perKey[0].size();
    value = perKey;
    slope.assign(K, std::vector<double>(n));
    std::vector<double> y(K);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t k = 0; k < K; ++k)
        y[k] = perKey[k][i];
      const std::vector<double> m =
          monotone ? monotoneTangents(times, y) : catmullRomTangents(times, y);
      for (std::size_t k = 0; k < K; ++k)
        slope[k][i] = m[k];
    }
  }
  double at(const std::vector<double>& times, std::size_t k, std::size_t i, double time) const {
    return hermite(times[k], times[k + 1], value[k][i], value[k + 1][i], slope[k][i],
                   slope[k + 1][i], time);
  }
};

// Per element, the keys' quaternions (hemisphere-aligned) and per segment the two inner
// Bezier control points q_k exp(h w_k / 3) and q_{k+1} exp(-h w_{k+1} / 3), where w_k is the
// body angular velocity estimated by finite differences; one w_k serves both sides: C1.
struct QuatTrack {
  std::vector<std::vector<Quat>> key, out, in;  // [key or segment][element]
  void build(const std::vector<double>& times, std::vector<std::vector<Quat>> perKey) {
    const std::size_t K = perKey.size(), n = perKey[0].size();
    for (std::size_t k = 1; k < K; ++k)
      for (std::size_t i = 0; i < n; ++i)
        if (perKey[k - 1][i].coeffs().dot(perKey[k][i].coeffs()) < 0)
          perKey[k][i].coeffs() = -perKey[k][i].coeffs();
    key = perKey;
    out.assign(K - 1, std::vector<Quat>(n));
    in.assign(K - 1, std::vector<Quat>(n));
    std::vector<Vec3> w(K);
    for (std::size_t i = 0; i < n; ++i) {
      std::vector<Vec3> d(K - 1);  // log(q_k^{-1} q_{k+1}) / h_k
      for (std::size_t k = 0; k + 1 < K; ++k)
        d[k] = logMap(key[k][i].conjugate() * key[k + 1][i]) / (times[k + 1] - times[k]);
      w[0] = d[0];
      w[K - 1] = d[K - 2];
      for (std::size_t k = 1; k + 1 < K; ++k)
        w[k] = (d[k - 1] * (times[k] - times[k - 1]) + d[k] * (times[k + 1] - times[k])) /
               (times[k + 1] - times[k - 1]);
      for (std::size_t k = 0; k + 1 < K; ++k) {
        const double h = times[k + 1] - times[k];
        out[k][i] = (key[k][i] * expMap(w[k] * (h / 3))).normalized();
        in[k][i] = (key[k + 1][i] * expMap(-w[k + 1] * (h / 3))).normalized();
      }
    }
  }
  Quat at(std::size_t k, std::size_t i, double t) const {
    return bezier(key[k][i], out[k][i], in[k][i], key[k + 1][i], t);
  }
};

}  // namespace

struct Timeline::Smooth {
  Method method = Method::Q;
  bool hasPhi = false, hasTwist = false;
  ScalarTrack length, alpha, theta, phi, twist, p0x, p0y, p0z;
  QuatTrack q, R0;
};

Timeline::~Timeline() = default;
Timeline::Timeline(Timeline&&) noexcept = default;
Timeline& Timeline::operator=(Timeline&&) noexcept = default;

Timeline::Timeline(const std::vector<Key>& keys, const std::vector<double>& times,
                   const TimelineOptions& options, const io::Interrupter* interrupter)
    : Timeline(keys, times, options, {}, interrupter) {}

// Every key encoded once (the constructor's first step), resampled_ filled.
std::vector<Intrinsic> Timeline::encodeKeys(const std::vector<Key>& keys,
                                            const std::vector<KeyPoints>& resampled) {
  const TimelineOptions& options = options_;
  // Encode every key once: the keys checked and resampled one after the other, up to the
  // first that fails (each resampling runs on every core, and holds a spline table of about
  // 240 bytes a point: one at a time), then the keys before it encoded in parallel (each
  // alone: the same bits on any number of threads; an encoding is a serial chain, so two
  // keys' take two cores). A key's error is told in key order, as if they had been prepared
  // one after the other: an encoding's error before a later key's check. With Roll::Minimal
  // each key is then rolled against the previous one.
  const std::size_t K = keys.size();
  resampled_.resize(options.samples >= 2 ? K : 0);
  std::vector<Intrinsic> enc(K);
  std::vector<std::exception_ptr> encoding(K);  // each key's encoding's error
  std::exception_ptr checked;                   // the first key's that failed its checks
  auto pointsOf = [&](std::size_t k) -> const std::vector<Vec3>& {
    return options.samples >= 2 ? *resampled_[k] : keys[k].points;
  };
  auto checkKey = [&](std::size_t k) {  // its checks, its resampling, its count
    const std::string name = "key " + std::to_string(k);
    validatePolyline(keys[k].points, name.c_str());
    keys[k].twist.validate((name + " twist field").c_str());
    if (options.samples >= 2) {
      if (k < resampled.size() && resampled[k]) {
        if (resampled[k]->size() != std::size_t(options.samples))
          throw InvalidArgument(name + ": resampled points of " +
                                std::to_string(resampled[k]->size()) +
                                " given for samples = " + std::to_string(options.samples));
        resampled_[k] = resampled[k];  // these points, validated when they were made
      } else {
        resampled_[k] = std::make_shared<const std::vector<Vec3>>(
            resampleArcLength(keys[k].points, options.samples));
        // a loop that doubles back can resample onto itself
        validatePolyline(
            *resampled_[k],
            (name + " resampled to " + std::to_string(options.samples) + " points").c_str());
      }
    }
    if (options.blend.closed && !isClosed(pointsOf(k)))
      throw InvalidArgument(name +
                            " is not closed (its last point is not its first); the keys "
                            "of a closed skeleton must all be closed");
    if (k > 0 && pointsOf(k).size() != pointsOf(0).size())
      throw InvalidArgument(name + " has " + std::to_string(pointsOf(k).size()) +
                            " points but key 0 has " + std::to_string(pointsOf(0).size()) +
                            "; set samples to resample the keys to one count");
  };
  auto encodeKey = [&](std::size_t k) {
    try {
      enc[k] = encode(pointsOf(k), options.blend.frame, keys[k].twist, options.blend.closed);
    } catch (...) {
      encoding[k] = std::current_exception();
    }
  };
  std::size_t good = 0;  // the keys before the first that fails its checks
  try {
    for (; good < K; ++good)
      checkKey(good);
  } catch (...) {
    checked = std::current_exception();
  }
  // Isolated: a cancelled caller cannot skip a key's work and leave it unmade.
  tbb::task_group_context own(tbb::task_group_context::isolated);
  tbb::parallel_for(std::size_t(0), good, encodeKey, own);
  for (std::size_t k = 0; k < good; ++k)
    if (encoding[k]) std::rethrow_exception(encoding[k]);
  if (checked) std::rethrow_exception(checked);
  return enc;
}

Timeline::Timeline(const std::vector<Key>& keys, const std::vector<double>& times,
                   const TimelineOptions& options, const std::vector<KeyPoints>& resampled,
                   const io::Interrupter* interrupter)
    : times_(times), options_(options) {
  if (keys.size() < 2)
    throw InvalidArgument("a timeline needs at least 2 keys, got " + std::to_string(keys.size()));
  if (times.size() != keys.size())
    throw InvalidArgument("a timeline needs one time per key: " + std::to_string(keys.size()) +
                          " keys, " + std::to_string(times.size()) + " times");
  for (std::size_t k = 0; k < times.size(); ++k) {
    if (!std::isfinite(times[k]))
      throw InvalidArgument("time of key " + std::to_string(k) + " is not finite");
    if (k > 0 && !(times[k] > times[k - 1]))
      throw InvalidArgument("key times must increase strictly: key " + std::to_string(k) + " at " +
                            io::exact(times[k]) + " follows " + io::exact(times[k - 1]));
  }
  if (options.samples != 0 && options.samples < 2)
    throw InvalidArgument("samples must be >= 2 (or 0 to keep the points), got " +
                          std::to_string(options.samples));
  const bool smooth = options.interp == TimelineOptions::Interp::Smooth;
  if (smooth && !options.blend.speed.empty())
    throw InvalidArgument("a speed field applies to linear timelines only");

  std::vector<Intrinsic> enc = encodeKeys(keys, resampled);
  if (options.blend.closed) {
    // Every loop started at the vertex that does not depend on where their first point is,
    // before the rolls and windings (a winding is a roll ramp from the first vertex); the
    // curves are turned back on evaluation.
    seam_ = loopSeam(enc);
    for (Intrinsic& e : enc)
      e = fromVertex(e, seam_);
  }
  for (std::size_t k = 1; k < enc.size(); ++k)
    if (options.blend.roll == Roll::Minimal || options.blend.closed) {  // loops: always (blend.h)
      enc[k] = rolled(enc[k], minimalRoll(enc[k - 1], enc[k]));
      if (options.blend.closed) enc[k] = fromVertex(enc[k], 0, enc[k - 1].theta[0]);
    }
  BlendOptions pair = options.blend;
  pair.roll = Roll::Frenet;  // rolls are already applied, consistently across segments
  // Loops: each key wound against the one before, so that frames do not jump at a key.
  if (pair.closed)
    for (std::size_t k = 1; k < enc.size(); ++k)
      enc[k] = wound(enc[k], bestWinding(enc[k - 1], enc[k], pair, seam_));

  if (!smooth) {
    segments_.reserve(keys.size() - 1);
    for (std::size_t k = 0; k + 1 < keys.size(); ++k)
      segments_.emplace_back(enc[k], enc[k + 1], pair, seam_, interrupter);
    return;
  }

  smooth_ = std::make_unique<Smooth>();
  Smooth& s = *smooth_;
  s.method = pair.method;
  const std::size_t K = enc.size();
  std::vector<std::vector<double>> len(K), al(K), th(K), ph(K), tw(K), px(K), py(K), pz(K);
  std::vector<std::vector<Quat>> qs(K), r0(K);
  for (std::size_t k = 0; k < K; ++k) {
    const Intrinsic key = pair.twistMode == TwistMode::Global ? bakeTwist(enc[k]) : enc[k];
    len[k] = key.length;
    al[k] = key.alpha;
    th[k] = key.theta;
    ph[k] = key.phi;
    tw[k] = key.twist;
    px[k] = {key.P0.x()};
    py[k] = {key.P0.y()};
    pz[k] = {key.P0.z()};
    qs[k] = key.q;
    r0[k] = {key.R0};
    for (double v : key.phi)
      s.hasPhi = s.hasPhi || v != 0.0;
    for (double v : key.twist)
      s.hasTwist = s.hasTwist || v != 0.0;
  }
  s.length.build(times_, len, true);
  s.twist.build(times_, tw, true);
  s.p0x.build(times_, px, false);
  s.p0y.build(times_, py, false);
  s.p0z.build(times_, pz, false);
  s.R0.build(times_, r0);
  if (s.method == Method::Q) {
    if (!qs[0].empty()) s.q.build(times_, qs);
  } else if (!al[0].empty()) {
    s.alpha.build(times_, al, true);
    s.theta.build(times_, th, true);
    s.phi.build(times_, ph, true);
  }
}

int Timeline::pointCount() const {
  if (smooth_) return static_cast<int>(smooth_->length.value[0].size()) + 1;
  return segments_.front().pointCount();
}

void Timeline::evaluate(double time, Curve& out) const {
  evaluateOpen(time, out);
}

void Timeline::evaluateOpen(double time, Curve& out) const {
  if (!std::isfinite(time)) throw InvalidArgument("timeline time is not finite");
  const std::size_t K = times_.size();
  time = std::clamp(time, times_.front(), times_.back());
  const std::size_t k = std::min<std::size_t>(
      std::upper_bound(times_.begin(), times_.end(), time) - times_.begin() - 1, K - 2);
  const double t = (time - times_[k]) / (times_[k + 1] - times_[k]);
  if (!smooth_) {
    segments_[k].evaluate(t, out);
    return;
  }
  const Smooth& s = *smooth_;
  const std::size_t n = s.length.value[0].size();
  if (options_.blend.closed) {
    evaluateSmoothLoop(k, t, time, out);
    return;
  }
  out.points.resize(n + 1);
  out.frames.resize(n);
  out.points[0] = Vec3(s.p0x.at(times_, k, 0, time), s.p0y.at(times_, k, 0, time),
                       s.p0z.at(times_, k, 0, time));
  Quat R = s.R0.at(k, 0, t);
  for (std::size_t i = 0; i < n; ++i) {
    const double gamma = s.length.at(times_, k, i, time);
    out.frames[i] = s.hasTwist ? R * rotX(s.twist.at(times_, k, i, time)) : R;
    out.points[i + 1] = out.points[i] + gamma * firstColumn(R);
    if (i + 1 == n) break;
    Quat r;
    if (s.method == Method::Q) {
      r = s.q.at(k, i, t);
    } else {
      r = swingQuat(s.alpha.at(times_, k, i, time), s.theta.at(times_, k, i, time));
      if (s.hasPhi) r = r * rotX(s.phi.at(times_, k, i, time));
    }
    R = (R * r).normalized();
  }
}

// A smooth loop: every joint's progression from its spline, the chain closed by closeChain,
// then rolled by the twist; placed by the first point and frame's splines (C1 in time).
void Timeline::evaluateSmoothLoop(std::size_t k, double t, double time, Curve& out) const {
  const Smooth& s = *smooth_;
  const std::size_t n = s.length.value[0].size();
  const Vec3 P0(s.p0x.at(times_, k, 0, time), s.p0y.at(times_, k, 0, time),
                s.p0z.at(times_, k, 0, time));
  const Quat R0 = s.R0.at(k, 0, t);
  std::vector<double> length(n);
  std::vector<Quat> q(n);
  for (std::size_t i = 0; i < n; ++i) {
    length[i] = s.length.at(times_, k, i, time);
    if (s.method == Method::Q) {
      q[i] = s.q.at(k, i, t);
    } else {
      q[i] = swingQuat(s.alpha.at(times_, k, i, time), s.theta.at(times_, k, i, time));
      if (s.hasPhi) q[i] = q[i] * rotX(s.phi.at(times_, k, i, time));
    }
  }
  closeChain(P0, R0, length, q, out, options_.blend.closure);
  if (s.hasTwist)
    for (std::size_t i = 0; i < n; ++i)
      out.frames[i] = (out.frames[i] * rotX(s.twist.at(times_, k, i, time))).normalized();
  backFromSeam(out, seam_);  // back to the keys' own first point
}

Curve Timeline::evaluate(double time) const {
  Curve out;
  evaluate(time, out);
  return out;
}

}  // namespace skelmorph::morph