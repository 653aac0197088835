#include "skelmorph/morph/blend.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <type_traits>

#include "continuation.h"
#include "kernels.h"
#include "skelmorph/io/text.h"
#include "skelmorph/morph/closure.h"
#include "skelmorph/morph/error.h"
#include "skelmorph/morph/resample.h"
#include "skelmorph/morph/rotation.h"

namespace skelmorph::morph {
namespace {

bool anyNonZero(const std::vector<double>& v) {
  for (double x : v)
    if (x != 0.0) return true;
  return false;
}

}  // namespace

Blender::Blender(const Key& key0, const Key& key1, const BlendOptions& options)
    : options_(options) {
  validatePolyline(key0.points, "key 0");
  validatePolyline(key1.points, "key 1");
  if (options.closed)
    for (int k = 0; k < 2; ++k)
      if (!isClosed((k ? key1 : key0).points))
        throw InvalidArgument("key " + std::to_string(k) +
                              " is not closed (its last point is not its first); a closed "
                              "blend needs two closed keys");
  if (key0.points.size() != key1.points.size())
    throw InvalidArgument("keys have " + std::to_string(key0.points.size()) + " and " +
                          std::to_string(key1.points.size()) +
                          " points; resample both to the same count to blend them");
  key0.twist.validate("key 0 twist field");
  key1.twist.validate("key 1 twist field");
  const Intrinsic k0 = encode(key0.points, options.frame, key0.twist, options.closed);
  Intrinsic k1 = encode(key1.points, options.frame, key1.twist, options.closed);
  if (!options.closed) {
    prepare(k0, k1);
    return;
  }
  // Both loops started at the vertex that does not depend on where their first point is
  // (evaluateLoop turns the in-betweens back), before the roll and the winding: a winding is a
  // roll ramp from the first vertex.
  seam_ = loopSeam({k0, k1});
  const Intrinsic s0 = fromVertex(k0, seam_);
  // A loop has no first bend: its Frenet start frame depends on where its seam is, so the
  // second key of a closed blend is always rolled minimally, then wound.
  Intrinsic s1 = fromVertex(k1, seam_);
  const double rho = minimalRoll(s0, s1);
  options_.roll = Roll::Frenet;
  s1 = fromVertex(rolled(s1, rho), 0, s0.theta[0]);
  prepare(s0, wound(s1, bestWinding(s0, s1, options_, seam_)));
  roll_ = rho;
}

Blender::Blender(const Intrinsic& key0, const Intrinsic& key1, const BlendOptions& options,
                 std::size_t seam, const io::Interrupter* interrupter)
    : options_(options), interrupter_(interrupter), seam_(seam) {
  if (key0.length.size() != key1.length.size())
    throw InvalidArgument("keys have " + std::to_string(key0.length.size()) + " and " +
                          std::to_string(key1.length.size()) + " edges");
  if (key0.frame != key1.frame) throw InvalidArgument("keys are encoded with different frames");
  if (options.closed && !(key0.closed && key1.closed))
    throw InvalidArgument("a closed blend needs two keys encoded as loops");
  if (seam != 0 && !(options.closed && seam < key0.length.size()))
    throw InvalidArgument("seam " + std::to_string(seam) + " of keys of " +
                          std::to_string(key0.length.size()) + " edges" +
                          (options.closed ? "" : ": only loops have a seam"));
  prepare(key0, key1);
  interrupter_ = nullptr;  // the caller's: not kept past the constructor
}

void Blender::prepare(const Intrinsic& key0, const Intrinsic& key1) {
  options_.speed.validate("speed field");
  for (std::size_t k = 0; k < options_.speed.value.size(); ++k)
    if (!(options_.speed.value[k] > 0))
      throw InvalidArgument("speed field: value " + io::exact(options_.speed.value[k]) +
                            " of entry " + std::to_string(k) + " must be > 0");
  Intrinsic k0 = key0, k1 = key1;
  if (options_.roll == Roll::Minimal) {
    roll_ = minimalRoll(k0, k1);
    k1 = rolled(k1, roll_);
  }
  if (options_.twistMode == TwistMode::Global) {
    k0 = bakeTwist(k0);
    k1 = bakeTwist(k1);
  }
  const std::size_t n = k0.length.size();
  closed_ = options_.closed;
  if (closed_ && n < 3) throw InvalidArgument("a closed blend needs keys of at least 3 edges");
  const std::size_t m = k0.q.size();  // joints: n - 1, or n round a loop
  P0a_ = k0.P0;
  P0b_ = k1.P0;
  R0_ = Slerp(k0.R0, k1.R0);
  length0_ = k0.length;
  length1_ = k1.length;
  if (options_.method == Method::Q) {
    slerp_.assign(9 * m, 0.0);
    for (std::size_t i = 0; i < m; ++i) {
      const Slerp q(k0.q[i], k1.q[i]);
      const double plane[9] = {q.Omega, q.q0[3], q.q0[0], q.q0[1], q.q0[2],
                               q.u[3],  q.u[0],  q.u[1],  q.u[2]};
      for (int k = 0; k < 9; ++k)
        slerp_[k * m + i] = plane[k];
    }
  } else {
    alpha0_ = k0.alpha;
    alpha1_ = k1.alpha;
    theta0_ = k0.theta;
    theta1_ = k1.theta;
    phi0_ = k0.phi;
    phi1_ = k1.phi;
    hasPhi_ = anyNonZero(phi0_) || anyNonZero(phi1_);
  }
  twist0_ = k0.twist;
  twist1_ = k1.twist;
  hasTwist_ = anyNonZero(twist0_) || anyNonZero(twist1_);
  if (!options_.speed.empty()) {
    // The speed field lives on the first key's normalised arc length, from its own first
    // point (a loop's key0 starts at vertex seam_ of it).
    std::vector<double> length = key0.length;
    std::rotate(length.begin(), length.begin() + (seam_ ? n - seam_ : 0), length.end());
    const double L = key0.totalLength();
    speedEdge_.resize(n);
    speedJoint_.resize(m);
    speedStart_ = options_.speed(0.0);
    double s = 0;
    for (std::size_t i = 0; i < n; ++i) {
      speedEdge_[i] = options_.speed((s + 0.5 * length[i]) / L);
      s += length[i];
      if (i < m) speedJoint_[i] = options_.speed(s / L);  // a loop's seam joint at u = 1
    }
    for (auto* v : {&speedEdge_, &speedJoint_})
      std::rotate(v->begin(), v->begin() + seam_, v->end());
  }
  if (closed_) {
    for (int k = 0; k < 2; ++k) {
      const std::vector<Vec3> p = reconstruct(k ? k1 : k0, false).points;
      Vec3& c = k ? centroid1_ : centroid0_;
      c = loopCentroid(p);
      std::vector<Vec3>& shape = k ? shape1_ : shape0_;
      shape.resize(n);
      for (std::size_t i = 0; i < n; ++i)
        shape[i] = p[i] - c;
    }
    if (options_.closure.continuation > 0) buildContinuation();
  }
}

namespace {

double smoothstep(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * (3 - 2 * u);
}

}  // namespace

// Continuation (detail::followBranch): the forward branch starts on the first key (no
// correction); if it folds or does not come back to no correction on the second key, a
// backward branch from the second key is followed too. Where both branches exist (from the
// backward branch's fold up to the forward one's), the animation goes from one to the other
// continuously (transition_); otherwise it changes branch where the two are closest, and jumps
// there.
void Blender::buildContinuation() {
  const int K = options_.closure.continuation;
  double L = 0;
  for (std::size_t i = 0; i < length0_.size(); ++i)
    L += std::max(length0_[i], length1_[i]);
  auto solveAt = [&](double t, const LoopCorrection* start, LoopCorrection& x) {
    Vec3 P0;
    Quat R0;
    std::vector<double> length;
    std::vector<Quat> q;
    Curve c;
    io::checkInterrupt(interrupter_);
    interpolateLoop(t, P0, R0, length, q);
    closeChain(P0, R0, length, q, c, options_.closure, start, &x);
  };
  auto follow = [&](double from, double to, std::vector<Sample>& branch,
                    std::vector<double>& folds) {
    detail::followBranch(from, to, K, L, solveAt, branch, folds);
  };
  std::vector<double> forwardFolds, backwardFolds;
  follow(0.0, 1.0, forward_, forwardFolds);
  if (forwardFolds.empty() && detail::correctionSize(forward_.back().x) <= 1e-6) return;
  follow(1.0, 0.0, backward_, backwardFolds);
  std::reverse(backward_.begin(), backward_.end());
  // The backward branch lifted its twist from t = 1 on its own: moved by whole 4 pi to meet the
  // forward branch's where the animation changes branch (below), so the frames do not spin.
  auto liftBackward = [&](double t) {
    LoopCorrection f, b;
    correctionAt(forward_, t, f);
    correctionAt(backward_, t, b);
    const double shift = 4 * M_PI * std::round((f.roll - b.roll) / (4 * M_PI));
    for (Sample& s : backward_)
      s.x.roll += shift;
  };
  // Both branches hold on [tB, tA]. The transition keeps a fifth of that away from each fold,
  // where a branch moves fast (as the square root of the distance to its fold).
  const double tA = forwardFolds.empty() ? 1.0 : forwardFolds.front();
  const double tB = backwardFolds.empty() ? 0.0 : backwardFolds.front();
  if (tB < tA) {
    transition_[0] = tB + 0.2 * (tA - tB);
    transition_[1] = tA - 0.2 * (tA - tB);
    switch_ = 0.5 * (transition_[0] + transition_[1]);
    liftBackward(transition_[0]);
    liftCrossing();
    return;
  }
  // Switch where the branches are closest, among the forward samples.
  double best = INFINITY;
  for (const Sample& f : forward_) {
    if (f.t == 0.0 || f.t == 1.0) continue;
    LoopCorrection b;
    correctionAt(backward_, f.t, b);
    const double d = detail::correctionDistance(f.x, b);
    if (d < best) {
      best = d;
      switch_ = f.t;
    }
  }
  liftBackward(switch_);
  for (double t : forwardFolds)
    if (t < switch_) jumps_.push_back(t);
  jumps_.push_back(switch_);
  for (double t : backwardFolds)
    if (t > switch_) jumps_.push_back(t);
  std::sort(jumps_.begin(), jumps_.end());
}

// In the crossing the chain is closed from the two branches' corrections blended; the twist it
// leaves is its own, not the blend of the branches' (which can differ by 2 pi or more): followed
// from the crossing's start on the forward branch's, in steps that halve until the twist moves
// by at most 1 rad, so that evaluations lift it from a reference within a radian; the backward
// branch then lifted to go on from the crossing's end.
void Blender::liftCrossing() {
  Vec3 P0;
  Quat R0;
  std::vector<double> length;
  std::vector<Quat> q;
  Curve c;
  ClosureOptions closure = options_.closure;
  closure.maxIterations = 0;
  auto rollAt = [&](double t, double reference) {
    LoopCorrection start;
    crossingStart(t, start);
    start.roll = reference;
    interpolateLoop(t, P0, R0, length, q);
    return closeChain(P0, R0, length, q, c, closure, &start).roll;
  };
  LoopCorrection first;
  correctionAt(forward_, transition_[0], first);
  auto twistSample = [](double t, double roll) {
    Sample s{t, {}};
    s.x.roll = roll;
    return s;
  };
  crossing_.push_back(twistSample(transition_[0], rollAt(transition_[0], first.roll)));
  const double span = transition_[1] - transition_[0];
  double step = span / 32;
  while (crossing_.back().t < transition_[1]) {
    const double t = crossing_.back().t, roll = crossing_.back().x.roll;
    const double next = std::min(t + step, transition_[1]);
    const double r = rollAt(next, roll);
    if (std::abs(r - roll) > 1.0 && step > span / 4096) {
      step /= 2;
      continue;
    }
    crossing_.push_back(twistSample(next, r));
    step = std::min(2 * step, span / 32);
  }
  // The backward branch goes on from where the crossing ends, by whole 4 pi (as liftBackward).
  LoopCorrection last;
  correctionAt(backward_, transition_[1], last);
  const double shift = 4 * M_PI * std::round((crossing_.back().x.roll - last.roll) / (4 * M_PI));
  for (Sample& s : backward_)
    s.x.roll += shift;
}

// The start of the closure in the crossing: the branches' corrections blended (smoothstep);
// its twist is the crossing's own (crossing_, set by the caller).
void Blender::crossingStart(double t, LoopCorrection& start) const {
  LoopCorrection b;
  correctionAt(forward_, t, start);
  correctionAt(backward_, t, b);
  const double w = smoothstep((t - transition_[0]) / (transition_[1] - transition_[0]));
  for (std::size_t j = 0; j < start.omega.size(); ++j) {
    start.omega[j] = (1 - w) * start.omega[j] + w * b.omega[j];
    start.delta[j] = (1 - w) * start.delta[j] + w * b.delta[j];
  }
}

void Blender::correctionAt(const std::vector<Sample>& branch, double t, LoopCorrection& x) {
  const auto it = std::upper_bound(branch.begin(), branch.end(), t,
                                   [](double v, const Sample& s) { return v < s.t; });
  const std::size_t k = std::min<std::size_t>(std::max<std::ptrdiff_t>(it - branch.begin(), 1) - 1,
                                              branch.size() - 2);
  const Sample &a = branch[k], &b = branch[k + 1];
  const double w = std::clamp((t - a.t) / (b.t - a.t), 0.0, 1.0);
  x.omega.resize(a.x.omega.size());
  x.delta.resize(a.x.delta.size());
  for (std::size_t j = 0; j < a.x.omega.size(); ++j) {
    x.omega[j] = (1 - w) * a.x.omega[j] + w * b.x.omega[j];
    x.delta[j] = (1 - w) * a.x.delta[j] + w * b.x.delta[j];
  }
  x.roll = (1 - w) * a.x.roll + w * b.x.roll;
}

// Reconstruction at time t, [Lazarus 1995] section 6: P_{t,0} lerped and R_{t,0} slerped,
// then R_{t,i+1} = R_{t,i} r_{t,i} (eq. 8) and P_{t,i+1} = P_{t,i} + R_{t,i} gamma_{t,i} (eq. 1)
// with gamma_{t,i} = ((1 - t)|e_{0,i}| + t |e_{1,i}|, 0, 0) (eq. 2). The propagation is a
// serial chain, so the loop keeps it short: the product pairs its sums and the frame is
// renormalised (one Newton step, no sqrt) every 16 edges, which holds |R| - 1 below 1e-14.
void Blender::evaluate(double t, Curve& out) const {
  using detail::Q4;
  if (!std::isfinite(t)) throw InvalidArgument("blend time t is not finite");
  if (closed_) {
    evaluateLoop(t, out);
    return;
  }
  const std::size_t n = length0_.size();
  out.points.resize(n + 1);
  out.frames.resize(n);
  const bool speed = !speedEdge_.empty();

  // Pass 1, independent per joint: the progressions r_{t,i}, parked in frames[i + 1].
  Quat* frames = out.frames.data();
  if (options_.method == Method::Q) {
    // slerp of q_{0,i}, q_{1,i} on the short arc: cos(t Omega) q0 + sin(t Omega) u
    if (n > 1)
      detail::slerpJoints(n - 1, t, speed ? speedJoint_.data() : nullptr, slerp_.data(),
                          frames[1].coeffs().data());
  } else if (n > 1) {
    detail::swingJoints(n - 1, t, speed ? speedJoint_.data() : nullptr, alpha0_.data(),
                        alpha1_.data(), theta0_.data(), theta1_.data(),
                        hasPhi_ ? phi0_.data() : nullptr, phi1_.data(), frames[1].coeffs().data());
  }

  // Pass 2, the propagation chain.
  const double t0 = speed ? speedLaw(speedStart_, t) : t;
  const Vec3 P = (1 - t0) * P0a_ + t0 * P0b_;
  const Q4 R0 = detail::toQ4(R0_(t0));
  auto te = [&](std::size_t i) { return speed ? speedLaw(speedEdge_[i], t) : t; };
  auto length = [&](std::size_t i) {
    const double e = te(i);
    return (1 - e) * length0_[i] + e * length1_[i];
  };
  auto twist = [&](std::size_t i) {
    const double e = te(i);
    return (1 - e) * twist0_[i] + e * twist1_[i];
  };
  // Method A without a twist part multiplies by pure swings (x = 0): a shorter product.
  Vec3* points = out.points.data();
  detail::propagate(options_.method == Method::A && !hasPhi_, hasTwist_, n, R0, P, frames, points,
                    length, twist);
}

// A loop at t: all n joints interpolated as pass 1 above does, the lengths lerped, then
// closed (closeChain), rolled by the twist field and placed (placeLoop).
void Blender::interpolateLoop(double t, Vec3& P0, Quat& R0, std::vector<double>& length,
                              std::vector<Quat>& q) const {
  const std::size_t n = length0_.size();
  const bool speed = !speedEdge_.empty();
  std::vector<Quat> joints(n + 1);  // the kernels' layout: joint j in joints[j + 1]
  if (options_.method == Method::Q) {
    detail::slerpJoints(n, t, speed ? speedJoint_.data() : nullptr, slerp_.data(),
                        joints[1].coeffs().data());
  } else {
    // alpha and phi lerped; the bend plane theta from the keys' planes weighted by their turns
    // (bendPlane): a nearly straight key's plane is noise and weighs nothing.
    std::vector<double> alpha(n), theta(n), phi(n);
    for (std::size_t j = 0; j < n; ++j) {
      const double te = speed ? speedLaw(speedJoint_[j], t) : t;
      const double w[2] = {1 - te, te}, a[2] = {alpha0_[j], alpha1_[j]},
                   th[2] = {theta0_[j], theta1_[j]};
      alpha[j] = w[0] * a[0] + w[1] * a[1];
      theta[j] = detail::bendPlane(2, w, 1, a, th, 1);
      phi[j] = w[0] * phi0_[j] + w[1] * phi1_[j];
    }
    detail::swingJoints(n, 0.0, nullptr, alpha.data(), alpha.data(), theta.data(), theta.data(),
                        hasPhi_ ? phi.data() : nullptr, phi.data(), joints[1].coeffs().data());
  }
  q.assign(joints.begin() + 1, joints.end());
  length.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double te = speed ? speedLaw(speedEdge_[i], t) : t;
    length[i] = (1 - te) * length0_[i] + te * length1_[i];
  }
  const double t0 = speed ? speedLaw(speedStart_, t) : t;
  P0 = (1 - t0) * P0a_ + t0 * P0b_;
  R0 = R0_(t0).normalized();
}

Closure Blender::loopResidual(double t) const {
  if (!closed_) return {};
  Vec3 P0;
  Quat R0;
  std::vector<double> length;
  std::vector<Quat> q;
  interpolateLoop(t, P0, R0, length, q);
  return morph::loopResidual(P0, R0, length, q);
}

void Blender::evaluateLoop(double t, Curve& out) const {
  Vec3 P0;
  Quat R0;
  std::vector<double> length;
  std::vector<Quat> q;
  interpolateLoop(t, P0, R0, length, q);
  LoopCorrection start;
  ClosureOptions closure = options_.closure;
  if (t > transition_[0] && t < transition_[1]) {
    // Between the branches: their corrections blended, the chain closed from there with no
    // least-change steps (the least change jumps from one branch to the other), so the
    // in-between goes continuously from one branch's closure to the other's.
    crossingStart(t, start);
    LoopCorrection twist;  // the crossing's own twist, followed in t (liftCrossing)
    correctionAt(crossing_, t, twist);
    start.roll = twist.roll;
    closure.maxIterations = 0;
  } else if (!forward_.empty()) {
    correctionAt(t < switch_ ? forward_ : backward_, t, start);
  }
  closeChain(P0, R0, length, q, out, closure, forward_.empty() ? nullptr : &start);
  const bool speed = !speedEdge_.empty();
  if (hasTwist_)
    for (std::size_t i = 0; i < out.frames.size(); ++i) {
      const double te = speed ? speedLaw(speedEdge_[i], t) : t;
      out.frames[i] = (out.frames[i] * rotX((1 - te) * twist0_[i] + te * twist1_[i])).normalized();
    }
  // Placed at the edges' times averaged by the first key's lengths (a speed field's value at
  // the first point would make the placement depend on where the loop starts).
  double t0 = t;
  if (speed) {
    double L = 0, sum = 0;
    for (std::size_t i = 0; i < length0_.size(); ++i) {
      L += length0_[i];
      sum += length0_[i] * speedLaw(speedEdge_[i], t);
    }
    t0 = sum / L;
  }
  placeLoop(out, shape0_, shape1_, (1 - t0) * centroid0_ + t0 * centroid1_, t0);
  backFromSeam(out, seam_);  // back to the keys' own first point
}

int bestWinding(const Intrinsic& key0, const Intrinsic& key1, const BlendOptions& options,
                std::size_t seam) {
  // The closure takes the twist out first (closeChain), so a winding is judged by what is
  // left, the gap and the tangent's miss; among equals, the one whose in-betweens end on the
  // second key's own frames (no whole turn of twist left at t = 1).
  int best = 0;
  double bestMiss = INFINITY, bestEnd = INFINITY;
  BlendOptions judged = options;
  judged.closure.continuation = 0;  // the open chains only
  for (int turns : {0, 1, -1, 2, -2}) {
    const Blender b(key0, wound(key1, turns), judged, seam);
    double miss = 0;
    for (int k = 1; k < 16; ++k) {
      const Closure r = b.loopResidual(k / 16.0);
      miss = std::max(miss, r.tangent + 2 * M_PI * r.gap / key0.totalLength());
    }
    const double end = std::abs(b.loopResidual(1.0).roll);
    if (miss < bestMiss * (1 - 1e-6) || (miss <= bestMiss * (1 + 1e-6) && end < bestEnd - 1e-6)) {
      best = turns;
      bestMiss = miss;
      bestEnd = end;
    }
  }
  return best;
}

Curve Blender::evaluate(double t) const {
  Curve out;
  evaluate(t, out);
  return out;
}

KeyPair matchKeys(std::vector<Vec3> points0, std::vector<Vec3> points1, int samples,
                  const std::string& name0, const std::string& name1,
                  const std::string& samplesOption) {
  KeyPair k;
  if (samples >= 2) {
    k.key0.points = resampleArcLength(points0, samples);
    k.key1.points = resampleArcLength(points1, samples);
    const std::string to = " resampled to " + std::to_string(samples) + " points (" +
                           samplesOption.substr(0, samplesOption.find(' ')) + ")";
    validatePolyline(k.key0.points, (name0 + to).c_str());
    validatePolyline(k.key1.points, (name1 + to).c_str());
  } else if (points0.size() != points1.size()) {
    throw io::InputError(name0 + " has " + std::to_string(points0.size()) + " points and " + name1 +
                         " has " + std::to_string(points1.size()) + "; pass " + samplesOption +
                         " to resample both");
  } else {
    k.key0.points = std::move(points0);
    k.key1.points = std::move(points1);
  }
  k.closed = isClosed(k.key0.points) && isClosed(k.key1.points);
  return k;
}

bool mixOfLoops(const std::vector<std::vector<Vec3>>& points, const std::vector<std::string>& names,
                int samples, const std::string& samplesOption) {
  const bool closed = !points.empty() && isClosed(points[0]);
  auto kind = [](bool loop) { return loop ? "closed" : "open"; };
  for (std::size_t k = 1; k < points.size(); ++k)
    if (isClosed(points[k]) != closed)
      throw io::InputError(names[k] + " is " + kind(!closed) + " and " + names[0] + " is " +
                           kind(closed) + ": a mix takes loops only or open curves only");
  if (closed && samples >= 2 && samples < 4)
    throw io::InputError(samplesOption.substr(0, samplesOption.find(' ')) + " " +
                         std::to_string(samples) +
                         ": the keys are loops, which need at least 4 points (3 and the first "
                         "again)");
  return closed;
}

std::vector<Key> matchKeyList(std::vector<std::vector<Vec3>> points, int samples,
                              const std::vector<std::string>& names,
                              const std::string& samplesOption) {
  std::vector<Key> keys(points.size());
  const std::size_t count = points.empty() ? 0 : points[0].size();
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (samples >= 2) {
      keys[k].points = resampleArcLength(points[k], samples);
      validatePolyline(keys[k].points,
                       (names[k] + " resampled to " + std::to_string(samples) + " points (" +
                        samplesOption.substr(0, samplesOption.find(' ')) + ")")
                           .c_str());
    } else if (points[k].size() != count) {
      throw io::InputError(names[0] + " has " + std::to_string(count) + " points and " + names[k] +
                           " has " + std::to_string(points[k].size()) + "; pass " + samplesOption +
                           " to resample them all");
    } else {
      keys[k].points = std::move(points[k]);
    }
  }
  return keys;
}

Curve blend(const Key& key0, const Key& key1, double t, const BlendOptions& options) {
  return Blender(key0, key1, options).evaluate(t);
}

Curve straighten(const std::vector<Vec3>& points, double s) {
  BlendOptions options;
  options.method = Method::Q;
  options.twistMode = TwistMode::Global;
  const Key key0{points, {}};
  const Key key1{points, ScalarField::constant(M_PI)};
  return Blender(key0, key1, options).evaluate(0.5 * s);
}

}  // namespace skelmorph::morph