#include "morph/blend.h"

#include <cmath>
#include <string>
#include <type_traits>

#include "kernels.h"
#include "morph/closure.h"
#include "morph/error.h"
#include "morph/rotation.h"

namespace morph {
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
  prepare(encode(key0.points, options.frame, key0.twist),
          encode(key1.points, options.frame, key1.twist));
}

Blender::Blender(const Intrinsic& key0, const Intrinsic& key1, const BlendOptions& options)
    : options_(options) {
  if (key0.length.size() != key1.length.size())
    throw InvalidArgument("keys have " + std::to_string(key0.length.size()) + " and " +
                          std::to_string(key1.length.size()) + " edges");
  if (key0.frame != key1.frame) throw InvalidArgument("keys are encoded with different frames");
  prepare(key0, key1);
}

void Blender::prepare(const Intrinsic& key0, const Intrinsic& key1) {
  options_.speed.validate("speed field");
  for (std::size_t k = 0; k < options_.speed.value.size(); ++k)
    if (!(options_.speed.value[k] > 0))
      throw InvalidArgument("speed field: value " + std::to_string(options_.speed.value[k]) +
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
  P0a_ = k0.P0;
  P0b_ = k1.P0;
  R0_ = Slerp(k0.R0, k1.R0);
  length0_ = k0.length;
  length1_ = k1.length;
  if (options_.method == Method::Q) {
    const std::size_t m = n - 1;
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
    // The speed field lives on the first key's normalised arc length.
    const double L = k0.totalLength();
    speedEdge_.resize(n);
    speedJoint_.resize(n - 1);
    speedStart_ = options_.speed(0.0);
    double s = 0;
    for (std::size_t i = 0; i < n; ++i) {
      speedEdge_[i] = options_.speed((s + 0.5 * k0.length[i]) / L);
      s += k0.length[i];
      if (i + 1 < n) speedJoint_[i] = options_.speed(s / L);
    }
  }
  if (options_.closed) {
    if (n < 3) throw InvalidArgument("a closed blend needs keys of at least 3 edges");
    rollTable_ = rollTable([this](double t) { return evaluate(t); }, 0.0, 1.0, kRollSamples);
    closed_ = true;
  }
}

// Reconstruction at time t, [Lazarus 1995] section 6: P_{t,0} lerped and R_{t,0} slerped,
// then R_{t,i+1} = R_{t,i} r_{t,i} (eq. 8) and P_{t,i+1} = P_{t,i} + R_{t,i} gamma_{t,i} (eq. 1)
// with gamma_{t,i} = ((1 - t)|e_{0,i}| + t |e_{1,i}|, 0, 0) (eq. 2). The propagation is a
// serial chain, so the loop keeps it short: the product pairs its sums and the frame is
// renormalised (one Newton step, no sqrt) every 16 edges, which holds |R| - 1 below 1e-14.
void Blender::evaluate(double t, Curve& out) const {
  using detail::Q4;
  if (!std::isfinite(t)) throw InvalidArgument("blend time t is not finite");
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
  out.points[0] = P;
  const Q4 R0 = detail::toQ4(R0_(t0));
  // Method A without a twist part multiplies by pure swings (x = 0): a shorter product.
  auto chain = [&](auto swingOnly, Q4 R, Vec3 P) {
    for (std::size_t i = 0; i < n; ++i) {
      if (i > 0) {
        if constexpr (decltype(swingOnly)::value)
          R = detail::mulSwing(R, detail::toQ4(frames[i]));
        else
          R = detail::mul(R, detail::toQ4(frames[i]));
        if ((i & 15) == 0) R = detail::renormalize(R);
      }
      const double te = speed ? speedLaw(speedEdge_[i], t) : t;
      if (hasTwist_) {
        double s, c;
        detail::sinCos(0.5 * ((1 - te) * twist0_[i] + te * twist1_[i]), s, c);
        frames[i] = detail::toQuat(detail::mul(R, Q4{c, s, 0, 0}));
      } else {
        frames[i] = detail::toQuat(R);
      }
      P += ((1 - te) * length0_[i] + te * length1_[i]) * detail::tangent(R);
      out.points[i + 1] = P;
    }
  };
  if (options_.method == Method::A && !hasPhi_)
    chain(std::true_type{}, R0, P);
  else
    chain(std::false_type{}, R0, P);
  if (closed_) closeLoop(out, rollHint(rollTable_, 0.0, 1.0, t));
}

Curve Blender::evaluate(double t) const {
  Curve out;
  evaluate(t, out);
  return out;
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

}  // namespace morph
