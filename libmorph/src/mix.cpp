#include "skelmorph/morph/mix.h"

#include <cmath>

#include <Eigen/Eigenvalues>
#include <string>

#include "skelmorph/morph/error.h"
#include "skelmorph/morph/intrinsic.h"
#include "skelmorph/morph/rotation.h"

namespace skelmorph::morph {

namespace {

constexpr double kSumTolerance = 1e-9;

std::string keyName(std::size_t k) {
  return "key " + std::to_string(k);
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
  if (options.closed) throw InvalidArgument("a mix of closed keys is not supported yet");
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
    keys[k].twist.validate((keyName(k) + " twist field").c_str());
    Intrinsic e = encode(keys[k].points, options.frame, keys[k].twist, false);
    if (options.roll == Roll::Minimal && k > 0) e = rolled(e, minimalRoll(enc[0], e));
    enc.push_back(std::move(e));
  }
  if (options.twistMode == TwistMode::Global)
    for (Intrinsic& e : enc)
      e = bakeTwist(e);
  n_ = enc[0].length.size();
  const std::size_t m = enc[0].q.size();
  std::vector<Quat> r0;
  for (const Intrinsic& e : enc) {
    P0_.push_back(e.P0);
    r0.push_back(e.R0);
    lengths_.push_back(e.length);
    twist_.push_back(e.twist);
    for (double v : e.twist)
      hasTwist_ = hasTwist_ || v != 0;
  }
  R0mean_ = karcherMean(r0);
  for (const Quat& r : r0)
    R0log_.push_back(logMap(R0mean_.conjugate() * r));
  if (options.method == Method::Q) {
    qmean_.resize(m);
    qlog_.resize(3 * K * m);
    std::vector<Quat> joint(K);
    for (std::size_t i = 0; i < m; ++i) {
      for (std::size_t k = 0; k < K; ++k)
        joint[k] = enc[k].q[i];
      qmean_[i] = karcherMean(joint);
      for (std::size_t k = 0; k < K; ++k) {
        const Vec3 v = logMap(qmean_[i].conjugate() * joint[k]);
        for (int c = 0; c < 3; ++c)
          qlog_[3 * (K * i + k) + c] = v[c];
      }
    }
  } else {
    for (const Intrinsic& e : enc) {
      alpha_.push_back(e.alpha);
      theta_.push_back(e.theta);
      phi_.push_back(e.phi);
      for (double v : e.phi)
        hasPhi_ = hasPhi_ || v != 0;
    }
  }
  // Where the weight fields (masks) are sampled: the first key's normalised arc length.
  const double L = enc[0].totalLength();
  double s = 0;
  for (std::size_t i = 0; i < n_; ++i) {
    edgeU_.push_back((s + 0.5 * enc[0].length[i]) / L);
    s += enc[0].length[i];
    if (i + 1 < n_) jointU_.push_back(s / L);
  }
}

void Mixer::check(const double* w, std::size_t rows, const char* where) const {
  const std::size_t K = keyCount();
  for (std::size_t r = 0; r < rows; ++r) {
    double sum = 0;
    for (std::size_t k = 0; k < K; ++k) {
      if (!std::isfinite(w[K * r + k]))
        throw InvalidArgument("the weight of " + keyName(k) + " is not finite");
      sum += w[K * r + k];
    }
    if (!(std::abs(sum - 1) <= kSumTolerance))
      throw InvalidArgument(std::string("the weights sum to ") + std::to_string(sum) + where +
                            "; they must sum to 1");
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
  const Sampled w = sample(weights, false);
  check(w.start.data(), 1, " at the first point");
  for (std::size_t i = 0; i < n_; ++i)
    check(&w.edge[K * i], 1, (" on edge " + std::to_string(i)).c_str());
  for (std::size_t i = 0; i + 1 < n_; ++i)
    check(&w.joint[K * i], 1, (" at joint " + std::to_string(i)).c_str());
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
  auto row = [&](double u, std::vector<double>& out) {
    double others = 0;
    for (std::size_t k = 0; k < K; ++k) {
      out.push_back(relative && k == 0 ? 0.0 : fields[k](u));
      if (k > 0) others += out.back();
    }
    if (relative) out[out.size() - K] = 1 - others;
  };
  row(0.0, w.start);
  for (double u : edgeU_)
    row(u, w.edge);
  for (double u : jointU_)
    row(u, w.joint);
  return w;
}

void Mixer::mix(const Sampled& w, Curve& out) const {
  const std::size_t K = keyCount();
  const std::size_t n = n_;
  out.points.resize(n + 1);
  out.frames.resize(n);
  // The first point and frame.
  Vec3 P = Vec3::Zero(), r = Vec3::Zero();
  for (std::size_t k = 0; k < K; ++k) {
    P += w.start[k] * P0_[k];
    r += w.start[k] * R0log_[k];
  }
  Quat R = (R0mean_ * expMap(r)).normalized();
  out.points[0] = P;
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) {  // joint i - 1: the progression from edge i - 1 to edge i
      const double* wj = w.uniform ? w.start.data() : &w.joint[K * (i - 1)];
      Quat q;
      if (options_.method == Method::Q) {
        Vec3 v = Vec3::Zero();
        const double* logs = &qlog_[3 * K * (i - 1)];
        for (std::size_t k = 0; k < K; ++k)
          v += wj[k] * Vec3(logs[3 * k], logs[3 * k + 1], logs[3 * k + 2]);
        q = qmean_[i - 1] * expMap(v);
      } else {
        double alpha = 0, theta = 0, phi = 0;
        for (std::size_t k = 0; k < K; ++k) {
          alpha += wj[k] * alpha_[k][i - 1];
          theta += wj[k] * theta_[k][i - 1];
          if (hasPhi_) phi += wj[k] * phi_[k][i - 1];
        }
        q = swingQuat(alpha, theta);
        if (hasPhi_) q = q * rotX(phi);
      }
      R = (R * q).normalized();
    }
    const double* we = w.uniform ? w.start.data() : &w.edge[K * i];
    double length = 0, twist = 0;
    for (std::size_t k = 0; k < K; ++k) {
      length += we[k] * lengths_[k][i];
      if (hasTwist_) twist += we[k] * twist_[k][i];
    }
    if (!(length > 0))
      throw InvalidArgument("the weights make edge " + std::to_string(i) + " " +
                            std::to_string(length) +
                            " long; an extrapolation may not shrink an edge to zero or below");
    out.frames[i] = hasTwist_ ? (R * rotX(twist)).normalized() : R;
    P += length * firstColumn(R);
    out.points[i + 1] = P;
  }
}

}  // namespace skelmorph::morph
