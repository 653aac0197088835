#include "skelmorph/morph/mix.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>
#include <string>

#include "continuation.h"
#include "kernels.h"
#include "skelmorph/io/text.h"
#include "skelmorph/morph/closure.h"
#include "skelmorph/morph/error.h"
#include "skelmorph/morph/intrinsic.h"
#include "skelmorph/morph/rotation.h"

namespace skelmorph::morph {

namespace {

constexpr double kSumTolerance = 1e-9;

std::string keyName(std::size_t k) {
  return "key " + std::to_string(k);
}

struct WeightSum {
  double value = 0;        ///< the sum of the weights, as exactly as a double holds it
  bool overflows = false;  ///< the sum is beyond the doubles (each weight finite)
};

// Neumaier's compensated sum of w[0..K) scaled by a power of 2 near 1 / largest (exact), so
// that neither the sum nor its terms overflow and cancellation loses nothing: 3.4e38, -3.4e38
// and 1 sum to 1, not 0.
WeightSum sumWeights(const double* w, std::size_t K, double largest) {
  int e = 0;
  if (largest > 0) std::frexp(largest, &e);
  double s = 0, c = 0;
  for (std::size_t k = 0; k < K; ++k) {
    const double x = std::ldexp(w[k], -e), t = s + x;
    c += std::abs(s) >= std::abs(x) ? (s - t) + x : (x - t) + s;
    s = t;
  }
  WeightSum out;
  out.value = std::ldexp(s + c, e);
  out.overflows = !std::isfinite(out.value);
  return out;
}

}  // namespace

Quat karcherMean(const std::vector<Quat>& q) {
  if (q.empty()) throw InvalidArgument("karcherMean: no rotations");
  // Started from the quaternion average of Markley et al. 2007 (the principal eigenvector of
  // sum q q^T): it does not depend on the order of the rotations or on their signs, so
  // neither does the mean the iteration settles on.
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  for (const Quat& qk : q)
    M += qk.coeffs().normalized() * qk.coeffs().normalized().transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(M);
  Eigen::Vector4d v = eig.eigenvectors().col(3);
  if (v[3] < 0) v = -v;  // (x, y, z, w): w >= 0
  Quat x(v[3], v[0], v[1], v[2]);
  for (int iteration = 0; iteration < 100; ++iteration) {
    Vec3 step = Vec3::Zero();
    for (const Quat& qk : q)
      step += logMap(x.conjugate() * qk);  // short arc: logMap takes w >= 0
    step /= double(q.size());
    x = (x * expMap(step)).normalized();
    if (step.norm() < 1e-15) break;
  }
  return x;
}

Mixer::Mixer(const std::vector<Key>& keys, const BlendOptions& options) : options_(options) {
  if (keys.empty()) throw InvalidArgument("a mix needs at least one key");
  if (!options.speed.empty())
    throw InvalidArgument("a speed field applies to a two-key blend, not to a mix");
  const std::size_t K = keys.size();
  std::vector<Intrinsic> enc;
  for (std::size_t k = 0; k < K; ++k) {
    validatePolyline(keys[k].points, keyName(k).c_str());
    if (keys[k].points.size() != keys[0].points.size())
      throw InvalidArgument(keyName(k) + " has " + std::to_string(keys[k].points.size()) +
                            " points and key 0 " + std::to_string(keys[0].points.size()) +
                            "; resample the keys to one count to mix them");
    if (options.closed && !isClosed(keys[k].points))
      throw InvalidArgument(keyName(k) +
                            " is not closed (its last point is not its first); a closed mix "
                            "needs closed keys");
    keys[k].twist.validate((keyName(k) + " twist field").c_str());
    enc.push_back(encode(keys[k].points, options.frame, keys[k].twist, options.closed));
  }
  if (options.closed) {
    // Every loop started at the vertex that does not depend on where their first point is (as
    // a closed blend's keys), before the rolls and windings; mixLoop turns the weights to it
    // and the mix back.
    seam_ = loopSeam(enc);
    for (Intrinsic& e : enc)
      e = fromVertex(e, seam_);
  }
  for (std::size_t k = 1; k < K; ++k) {
    Intrinsic& e = enc[k];
    if (options.closed) {
      // As a closed blend's second key (Blender): rolled minimally onto the first, then wound.
      e = fromVertex(rolled(e, minimalRoll(enc[0], e)), 0, enc[0].theta[0]);
      BlendOptions judged = options;
      judged.roll = Roll::Frenet;
      e = wound(e, bestWinding(enc[0], e, judged, seam_));
    } else if (options.roll == Roll::Minimal) {
      e = rolled(e, minimalRoll(enc[0], e));
    }
  }
  if (options.twistMode == TwistMode::Global)
    for (Intrinsic& e : enc)
      e = bakeTwist(e);
  n_ = enc[0].length.size();
  K_ = K;
  closed_ = options.closed;
  if (closed_ && n_ < 3) throw InvalidArgument("a closed mix needs keys of at least 3 edges");
  // Where the weight fields (masks) are sampled: the first key's normalised arc length, from
  // its own first point (a loop's arrays start at vertex seam_).
  std::vector<double> length0 = enc[0].length;
  std::rotate(length0.begin(), length0.begin() + (seam_ ? n_ - seam_ : 0), length0.end());
  const double L = enc[0].totalLength();
  double s = 0;
  for (std::size_t i = 0; i < n_; ++i) {
    edgeU_.push_back((s + 0.5 * length0[i]) / L);
    s += length0[i];
    if (i + 1 < n_ || closed_) jointU_.push_back(s / L);  // a loop's seam joint at u = 1
  }
  const std::size_t m = enc[0].q.size();
  auto append = [](std::vector<double>& to, const std::vector<double>& values) {
    to.insert(to.end(), values.begin(), values.end());
  };
  std::vector<Quat> r0;
  for (const Intrinsic& e : enc) {
    P0_.push_back(e.P0);
    r0.push_back(e.R0);
    append(lengths_, e.length);
    append(twist_, e.twist);
    for (double v : e.twist)
      hasTwist_ = hasTwist_ || v != 0;
  }
  R0mean_ = karcherMean(r0);
  for (const Quat& r : r0)
    R0log_.push_back(logMap(R0mean_.conjugate() * r));
  if (options.method == Method::Q) {
    qmean_.resize(4 * m);
    qlog_.resize(3 * K * m);
    std::vector<Quat> joint(K);
    for (std::size_t i = 0; i < m; ++i) {
      for (std::size_t k = 0; k < K; ++k)
        joint[k] = enc[k].q[i];
      const Quat mean = karcherMean(joint);
      qmean_[i] = mean.w();
      qmean_[m + i] = mean.x();
      qmean_[2 * m + i] = mean.y();
      qmean_[3 * m + i] = mean.z();
      for (std::size_t k = 0; k < K; ++k) {
        const Vec3 v = logMap(mean.conjugate() * joint[k]);
        for (int c = 0; c < 3; ++c)
          qlog_[(3 * k + c) * m + i] = v[c];
      }
    }
  } else {
    for (const Intrinsic& e : enc) {
      append(alpha_, e.alpha);
      append(theta_, e.theta);
      append(phi_, e.phi);
      for (double v : e.phi)
        hasPhi_ = hasPhi_ || v != 0;
    }
  }
  if (closed_) {
    for (const Intrinsic& e : enc) {
      const std::vector<Vec3> p = reconstruct(e, false).points;
      centroids_.push_back(loopCentroid(p));
      shapes_.emplace_back(n_);
      for (std::size_t i = 0; i < n_; ++i)
        shapes_.back()[i] = p[i] - centroids_.back();
    }
    for (std::size_t i = 0; i < n_; ++i) {
      double l = 0;
      for (std::size_t k = 0; k < K; ++k)
        l = std::max(l, lengths_[k * n_ + i]);
      longest_ += l;
    }
  }
}

void Mixer::check(const double* w, std::size_t rows, const char* where, bool indexed) const {
  const std::size_t K = keyCount();
  for (std::size_t r = 0; r < rows; ++r) {
    const double* row = w + K * r;
    double largest = 0;
    for (std::size_t k = 0; k < K; ++k) {
      if (!std::isfinite(row[k]))
        throw InvalidArgument("the weight of " + keyName(k) + " is not finite");
      largest = std::max(largest, std::abs(row[k]));
    }
    const WeightSum sum = sumWeights(row, K, largest);
    if (sum.overflows || !(std::abs(sum.value - 1) <= kSumTolerance)) {
      std::string what = sum.overflows ? "the weights sum past the largest double (" +
                                             io::exact(std::numeric_limits<double>::max()) + ")"
                                       : "the weights sum to " + io::exact(sum.value);
      what += where + (indexed ? " " + std::to_string(r) : std::string()) +
              "; they must sum to 1 (within " + io::exact(kSumTolerance) + ")";
      // Near a weight this large the doubles are further apart than the tolerance: 1 - w
      // computed by the caller already lost the 1 it should add (3.4e38 and 1 - 3.4e38 sum to 0).
      const double spacing = std::nextafter(largest, INFINITY) - largest;
      if (spacing > kSumTolerance)
        what += ": weights as large as " + io::exact(largest) +
                " cannot sum to 1 that closely (doubles there are " + io::number(spacing, 3) +
                " apart)";
      throw InvalidArgument(what);
    }
  }
}

void Mixer::evaluate(const std::vector<double>& weights, Curve& out) const {
  const std::size_t K = keyCount();
  if (weights.size() != K)
    throw InvalidArgument(std::to_string(weights.size()) + " weights for " + std::to_string(K) +
                          " keys");
  check(weights.data(), 1, "");
  Sampled w;
  w.start = weights;
  w.uniform = true;
  w.from = std::max_element(weights.begin(), weights.end()) - weights.begin();
  mix(w, out);
}

Curve Mixer::evaluate(const std::vector<double>& weights) const {
  Curve out;
  evaluate(weights, out);
  return out;
}

void Mixer::evaluate(const std::vector<ScalarField>& weights, Curve& out) const {
  const std::size_t K = keyCount();
  if (weights.size() != K)
    throw InvalidArgument(std::to_string(weights.size()) + " weight fields for " +
                          std::to_string(K) + " keys");
  for (std::size_t k = 0; k < K; ++k) {
    if (weights[k].empty())
      throw InvalidArgument("the weight field of " + keyName(k) + " is empty");
    weights[k].validate((keyName(k) + " weight field").c_str());
  }
  Sampled w = sample(weights, false);
  check(w.start.data(), 1, " at the first point");
  check(w.edge.data(), n_, " on edge", true);
  check(w.joint.data(), jointCount(), " at joint", true);
  // Loops are closed along the path from the key that weighs most over the edges.
  std::vector<double> total(K, 0.0);
  for (std::size_t i = 0; i < n_; ++i)
    for (std::size_t k = 0; k < K; ++k)
      total[k] += w.edge[K * i + k];
  w.from = std::max_element(total.begin(), total.end()) - total.begin();
  mix(w, out);
}

void Mixer::evaluateRelative(const std::vector<ScalarField>& targets, Curve& out) const {
  const std::size_t K = keyCount();
  if (targets.size() + 1 != K)
    throw InvalidArgument(std::to_string(targets.size()) + " target weights for " +
                          std::to_string(K - 1) + " targets (keys after the base)");
  std::vector<ScalarField> fields{ScalarField::constant(0)};
  for (std::size_t k = 0; k < targets.size(); ++k) {
    if (targets[k].empty())
      throw InvalidArgument("the weight field of " + keyName(k + 1) + " is empty");
    targets[k].validate((keyName(k + 1) + " weight field").c_str());
    fields.push_back(targets[k]);
  }
  mix(sample(fields, true), out);  // validated fields: finite weights
}

Mixer::Sampled Mixer::sample(const std::vector<ScalarField>& fields, bool relative) const {
  const std::size_t K = keyCount();
  Sampled w;
  w.start.resize(K);
  w.edge.resize(K * edgeU_.size());
  w.joint.resize(K * jointU_.size());
  const double origin = 0.0;
  for (std::size_t k = relative ? 1 : 0; k < K; ++k) {
    fields[k].sampleIncreasing(&origin, 1, w.start.data() + k, 1);
    fields[k].sampleIncreasing(edgeU_.data(), edgeU_.size(), w.edge.data() + k, K);
    if (!jointU_.empty())  // a curve of one edge has no joint: no row to point into
      fields[k].sampleIncreasing(jointU_.data(), jointU_.size(), w.joint.data() + k, K);
  }
  if (relative)  // the base takes the rest, row by row
    for (std::vector<double>* rows : {&w.start, &w.edge, &w.joint})
      for (std::size_t r = 0; r < rows->size(); r += K) {
        double others = 0;
        for (std::size_t k = 1; k < K; ++k)
          others += (*rows)[r + k];
        (*rows)[r] = 1 - others;
      }
  return w;
}

namespace {

// The first point and frame of a mix: the weighted first points, the first frames' mean turned
// by their weighted logarithms.
void mixStart(const double* w, const std::vector<Vec3>& P0, const Quat& R0mean,
              const std::vector<Vec3>& R0log, Vec3& P, Quat& R) {
  Vec3 r = Vec3::Zero();
  P = Vec3::Zero();
  for (std::size_t k = 0; k < P0.size(); ++k) {
    P += w[k] * P0[k];
    r += w[k] * R0log[k];
  }
  R = (R0mean * expMap(r)).normalized();
}

[[noreturn]] void shrunkEdge(std::size_t i, double length) {
  throw InvalidArgument("the weights make edge " + std::to_string(i) + " " + io::exact(length) +
                        " long; an extrapolation may not shrink an edge to zero or below");
}

// A point of the closure's path in weight space (Mixer::mixLoop).
struct PathSample {
  double t;
  LoopCorrection x;
};

}  // namespace

double Mixer::edgeMix(const Sampled& w, const std::vector<double>& values, std::size_t i) const {
  const std::size_t K = keyCount();
  const double* we = w.uniform ? w.start.data() : &w.edge[K * i];
  double sum = 0;
  for (std::size_t k = 0; k < K; ++k)
    sum += we[k] * values[k * n_ + i];
  return sum;
}

void Mixer::mixJoints(const Sampled& w, double* q) const {
  const std::size_t K = keyCount(), m = jointCount();
  if (m == 0) return;
  const double* wj = w.uniform ? w.start.data() : w.joint.data();
  const std::size_t sj = w.uniform ? 0 : K;
  if (options_.method == Method::Q) {
    detail::mixJointsQ(m, K, wj, sj, qlog_.data(), qmean_.data(), q);
    return;
  }
  // The angles mixed a block at a time, then eq. 10 (swingJoints at t = 0 takes them as they
  // are: (1 - 0) a + 0 a = a).
  constexpr std::size_t kBlock = 256;
  double alpha[kBlock], theta[kBlock], phi[kBlock];
  for (std::size_t i0 = 0; i0 < m; i0 += kBlock) {
    const std::size_t b = std::min(kBlock, m - i0);
    const double* wb = wj + sj * i0;
    detail::mixValues(b, m, K, wb, sj, alpha_.data() + i0, alpha);
    if (closed_) {  // round a loop: the planes averaged by the keys' turns (as Blender's)
      for (std::size_t i = 0; i < b; ++i)
        theta[i] =
            detail::bendPlane(K, wb + sj * i, 1, alpha_.data() + i0 + i, theta_.data() + i0 + i, m);
    } else {
      detail::mixValues(b, m, K, wb, sj, theta_.data() + i0, theta);
    }
    if (hasPhi_) detail::mixValues(b, m, K, wb, sj, phi_.data() + i0, phi);
    // The kernel takes turns |alpha| <= pi, all that keys and their blends have; extrapolating
    // weights can turn further, and such a block is built by eq. 10 with the library's sines.
    bool inRange = true;
    for (std::size_t i = 0; i < b; ++i)
      inRange = inRange && std::abs(alpha[i]) <= M_PI;
    if (inRange) {
      detail::swingJoints(b, 0.0, nullptr, alpha, alpha, theta, theta, hasPhi_ ? phi : nullptr, phi,
                          q + 4 * i0);
      continue;
    }
    for (std::size_t i = 0; i < b; ++i) {
      Quat r = swingQuat(alpha[i], theta[i]);
      if (hasPhi_) r = r * rotX(phi[i]);
      for (int c = 0; c < 4; ++c)
        q[4 * (i0 + i) + c] = r.coeffs()[c];
    }
  }
}

// Two passes, as Blender::evaluate: the joints' progressions independently (the kernels), then
// the propagation chain with the edges' lengths and twists mixed as it goes.
void Mixer::mix(const Sampled& w, Curve& out) const {
  if (closed_) {
    mixLoop(w, w.from, out);
    return;
  }
  const std::size_t n = n_;
  out.points.resize(n + 1);
  out.frames.resize(n);
  Vec3 P;
  Quat R;
  mixStart(w.start.data(), P0_, R0mean_, R0log_, P, R);
  // Pass 1: joint j's progression in frames[j + 1] (the kernels' layout).
  if (n > 1) mixJoints(w, out.frames[1].coeffs().data());

  // Pass 2: the chain.
  std::size_t bad = n;  // the first edge the weights shrink to zero or below
  double badLength = 0;
  auto length = [&](std::size_t i) {
    const double l = edgeMix(w, lengths_, i);
    if (!(l > 0) && bad == n) {
      bad = i;
      badLength = l;
    }
    return l;
  };
  auto twist = [&](std::size_t i) { return edgeMix(w, twist_, i); };
  const detail::Q4 R0 = detail::toQ4(R);
  Quat* frames = out.frames.data();
  Vec3* points = out.points.data();
  detail::propagate(options_.method == Method::A && !hasPhi_, hasTwist_, n, R0, P, frames, points,
                    length, twist);
  if (bad < n) shrunkEdge(bad, badLength);
}

// A mix of loops: the mixed chain of n joints closed by closeChain(). The least-change closure
// can have several branches; the one taken is followed (detail::followBranch) along the
// straight path in weight space (1 - s) e_from + s w, s from 0 (key `from`, closed: no
// correction) to 1, so that weights that move continuously (a slider's keys) move the loop
// continuously unless the path crosses a fold. Then the twist and the placement.
void Mixer::mixLoop(const Sampled& weights, std::size_t from, Curve& out) const {
  const std::size_t K = keyCount(), n = n_;
  // The keys' arrays start at vertex seam_: so do the weights on edges and joints.
  Sampled w = weights;
  if (!w.uniform)
    for (std::vector<double>* rows : {&w.edge, &w.joint})
      std::rotate(rows->begin(), rows->begin() + K * seam_, rows->end());
  Vec3 P0;
  Quat R0;
  std::vector<double> length(n);
  std::vector<Quat> q(n);
  auto chain = [&](const Sampled& v) {
    mixStart(v.start.data(), P0_, R0mean_, R0log_, P0, R0);
    mixJoints(v, q.data()->coeffs().data());
    const double* we = v.uniform ? v.start.data() : v.edge.data();
    detail::mixValues(n, n, K, we, v.uniform ? 0 : K, lengths_.data(), length.data());
    for (std::size_t u = 0; u < n; ++u) {  // in the keys' own order: the first edge named
      const std::size_t i = (u + n - seam_) % n;
      if (!(length[i] > 0)) shrunkEdge(u, length[i]);
    }
  };
  auto along = [&](double s) {
    Sampled v = w;
    for (std::vector<double>* rows : {&v.start, &v.edge, &v.joint})
      for (std::size_t r = 0; r < rows->size(); ++r)
        (*rows)[r] = s * (*rows)[r] + (r % K == from ? 1 - s : 0.0);
    return v;
  };
  bool corner = true;  // the weights are key `from`'s alone: nothing to follow
  for (const std::vector<double>* rows : {&w.start, &w.edge, &w.joint})
    for (std::size_t r = 0; r < rows->size(); ++r)
      corner = corner && (*rows)[r] == (r % K == from ? 1.0 : 0.0);
  // The weights' own lengths first: they name the edge an extrapolation shrinks (the lengths
  // are linear along the path, so between two positive ends they stay positive).
  chain(w);
  std::vector<PathSample> branch;
  if (!corner && options_.closure.continuation > 0) {
    std::vector<double> folds;  // past a fold the path takes the branch it lands on
    auto solve = [&](double s, const LoopCorrection* start, LoopCorrection& x) {
      chain(along(s));
      Curve c;
      closeChain(P0, R0, length, q, c, options_.closure, start, &x);
    };
    try {
      detail::followBranch(0.0, 1.0, options_.closure.continuation, longest_, solve, branch, folds);
    } catch (const InvalidCurve&) {
      branch.clear();  // a chain on the path that does not close: close the weights' from scratch
    }
    chain(w);
  }
  closeChain(P0, R0, length, q, out, options_.closure, branch.empty() ? nullptr : &branch.back().x);
  if (hasTwist_) {
    for (std::size_t i = 0; i < n; ++i)
      out.frames[i] = (out.frames[i] * rotX(edgeMix(w, twist_, i))).normalized();
  }
  // Placed by the weights over the whole loop (constant weights: themselves; masks: their
  // mean over the edges by the first key's lengths), not by those at its first point, which
  // would make the placement depend on where the seam is.
  std::vector<double> place = w.start;
  if (!w.uniform) {
    std::fill(place.begin(), place.end(), 0.0);
    double L = 0;
    for (std::size_t i = 0; i < n; ++i) {
      L += lengths_[i];
      for (std::size_t k = 0; k < K; ++k)
        place[k] += lengths_[i] * w.edge[K * i + k];
    }
    for (double& x : place)
      x /= L;
  }
  Vec3 centroid = Vec3::Zero();
  for (std::size_t k = 0; k < K; ++k)
    centroid += place[k] * centroids_[k];
  placeLoop(out, shapes_, place, centroid);
  backFromSeam(out, seam_);  // back to the keys' own first point
}

}  // namespace skelmorph::morph
