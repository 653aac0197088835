#include "skelmorph/morph/closure.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Dense>

#include "skelmorph/io/text.h"
#include "skelmorph/morph/error.h"
#include "skelmorph/morph/intrinsic.h"
#include "skelmorph/morph/rotation.h"

namespace skelmorph::morph {
namespace {

using Mat3 = Eigen::Matrix3d;
using Vec5 = Eigen::Matrix<double, 5, 1>;
using Mat5 = Eigen::Matrix<double, 5, 5>;
using Mat23 = Eigen::Matrix<double, 2, 3>;

Mat3 hat(const Vec3& v) {
  Mat3 m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// Right Jacobian of the exponential of SO(3): exp(w + d) = exp(w) exp(Jr(w) d) to first order.
Mat3 rightJacobian(const Vec3& w) {
  const double a = w.norm();
  const Mat3 W = hat(w);
  if (a < 1e-6) return Mat3::Identity() - 0.5 * W + (1.0 / 6.0) * W * W;
  return Mat3::Identity() - (1 - std::cos(a)) / (a * a) * W +
         (a - std::sin(a)) / (a * a * a) * W * W;
}

// The rotation vector of a unit quaternion q = (cos(a/2), sin(a/2) u) as a u with a in
// [0, 2 pi]: the sign of q kept (logMap takes w >= 0), so that a path of products that is
// continuous as quaternions has a continuous logarithm through the rotations by pi.
Vec3 liftedLog(const Quat& q) {
  const Vec3 v(q.x(), q.y(), q.z());
  const double s = v.norm();
  if (s == 0) return q.w() >= 0 ? Vec3::Zero() : Vec3(2 * M_PI, 0, 0);
  return v * (2.0 * std::atan2(s, q.w()) / s);
}

// The chain with its corrections applied: frames R_0..R_n (R_n after the seam joint), points
// P_0..P_n, and the residual (E = P_n - P_0, g = log(R_n R_0^-1), world, lifted: the
// quaternion product's sign kept, so that g is continuous in t when the progressions are).
struct Chain {
  std::vector<Quat> R;
  std::vector<Vec3> P;
  Vec3 E, g;
  Vec3 v;  // the rotation vector that takes T_n onto T_0 (its angle at most pi)
};

void propagate(const Vec3& P0, const Quat& R0, const std::vector<double>& l,
               const std::vector<Quat>& q, Chain& c) {
  const std::size_t n = l.size();
  c.R.resize(n + 1);
  c.P.resize(n + 1);
  c.R[0] = R0;
  c.P[0] = P0;
  for (std::size_t i = 0; i < n; ++i) {
    c.P[i + 1] = c.P[i] + l[i] * firstColumn(c.R[i]);  // eq. 1
    c.R[i + 1] = (c.R[i] * q[i]).normalized();         // eq. 8
  }
  c.E = c.P[n] - c.P[0];
  c.g = liftedLog(c.R[n] * R0.conjugate());
  const Vec3 Tn = firstColumn(c.R[n]), T0 = firstColumn(R0), axis = Tn.cross(T0);
  const double s = axis.norm(), angle = std::atan2(s, Tn.dot(T0));
  c.v = s > 0 ? Vec3(axis * (angle / s)) : Vec3(angle * (R0 * Vec3::UnitZ()));
}

// Settled: the projected gradient below this (radians, relative length).
constexpr double kSettled = 1e-10;

// What a chain misses by: the gap, the rotation's angle (lifted), the angle between its last
// tangent T_n and T_0, and the lifted twist of the rotation about T_0 (radians, (-2 pi, 2 pi]).
Closure missOf(const Chain& c) {
  Closure r;
  r.gap = c.E.norm();
  r.angle = c.g.norm();
  const Vec3 T0 = firstColumn(c.R.front()), Tn = firstColumn(c.R.back());
  r.tangent = std::atan2(T0.cross(Tn).norm(), T0.dot(Tn));
  const Quat G = c.R.back() * c.R.front().conjugate();
  r.roll = 2 * std::atan2(G.vec().dot(T0), G.w());
  return r;
}

// The roll ramp psi_j = -roll sigma_j / L (sigma_j the arc length of edge j's middle from edge
// 0's; psi_n = -roll, edge 0 one loop on): R_j <- R_j rotX(psi_j) turns each frame about its own
// tangent, moves no point, and takes a twist `roll` about T_0 out of the frames' product.
std::vector<double> rollRamp(const std::vector<double>& l, double roll) {
  const std::size_t n = l.size();
  double L = 0;
  for (double x : l)
    L += x;
  std::vector<double> psi(n + 1, 0.0);
  double sigma = 0;
  for (std::size_t j = 1; j < n; ++j) {
    sigma += 0.5 * (l[j - 1] + l[j]);
    psi[j] = -roll * sigma / L;
  }
  psi[n] = -roll;
  return psi;
}

}  // namespace

std::size_t loopSeam(const std::vector<Intrinsic>& keys) {
  const std::size_t n = keys.empty() ? 0 : keys[0].alpha.size();
  if (n == 0) throw InvalidArgument("loopSeam: no keys, or keys with no joints");
  for (const Intrinsic& key : keys)
    if (key.alpha.size() != n || key.length.size() != n)
      throw InvalidArgument("loopSeam: keys of " + std::to_string(n) + " and " +
                            std::to_string(key.alpha.size()) + " joints");
  // Every joint's signature, rounded to 1e-9 (radians, or of the loops' length) so that
  // rounding seldom tells equal joints apart: the turning angle's change across it summed over
  // the keys (negated: the fastest first), then each key's own change, turning angle and next
  // edge's length (so that keys whose sums look alike from two joints, but not the keys
  // themselves, are told apart).
  double L = 0;
  for (const Intrinsic& key : keys)
    L += key.totalLength();
  const std::size_t width = 1 + 3 * keys.size();
  std::vector<long long> sig(n * width);
  auto q = [](double x) { return std::llround(x * 1e9); };
  for (std::size_t j = 0; j < n; ++j) {
    long long* row = sig.data() + j * width;
    double slope = 0;
    for (std::size_t k = 0; k < keys.size(); ++k) {
      const Intrinsic& key = keys[k];
      const double s = key.alpha[(j + 1) % n] - key.alpha[(j + n - 1) % n];
      slope += s;
      row[1 + 3 * k] = q(s);
      row[2 + 3 * k] = q(key.alpha[j]);
      row[3 + 3 * k] = q(key.length[(j + 1) % n] / L);
    }
    row[0] = q(-std::abs(slope));
  }
  auto at = [&](std::size_t j) { return sig.begin() + (j % n) * width; };
  // The least rotation of the signatures (two candidates compared a joint at a time, the
  // loser skipping past what it compared: O(n)); a loop that looks alike from several joints
  // (a symmetry) gives the first of them.
  std::size_t i = 0, k = 1, m = 0;
  while (i < n && k < n && m < n) {
    const auto a = at(i + m), b = at(k + m);
    if (std::equal(a, a + width, b)) {
      ++m;
      continue;
    }
    (std::lexicographical_compare(b, b + width, a, a + width) ? i : k) += m + 1;
    if (i == k) ++k;
    m = 0;
  }
  return (std::min(i, k) + 1) % n;  // joint j turns at vertex j + 1
}

void backFromSeam(Curve& loop, std::size_t seam) {
  const std::size_t n = loop.frames.size();
  if (seam == 0 || n == 0) return;
  std::rotate(loop.frames.begin(), loop.frames.begin() + (n - seam), loop.frames.end());
  std::rotate(loop.points.begin(), loop.points.begin() + (n - seam), loop.points.end() - 1);
  loop.points[n] = loop.points[0];
}

Vec3 loopCentroid(const std::vector<Vec3>& p) {
  Vec3 sum = Vec3::Zero();
  double L = 0;
  for (std::size_t i = 0; i + 1 < p.size(); ++i) {
    const double l = (p[i + 1] - p[i]).norm();
    sum += 0.5 * l * (p[i] + p[i + 1]);
    L += l;
  }
  return sum / L;
}

namespace {

// Weighted Kabsch: A minimises sum h_i |A (P_i - c) - Y_i|^2, Y_i = target(i); the loop turned
// by A about its centroid c, moved to `centroid`.
template <class Target>
void placeOnto(Curve& loop, Target target, const Vec3& centroid) {
  const std::size_t n = loop.points.size() - 1;
  const Vec3 c = loopCentroid(loop.points);
  Mat3 H = Mat3::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const double h = 0.5 * ((loop.points[i + 1] - loop.points[i]).norm() +
                            (loop.points[i] - loop.points[(i + n - 1) % n]).norm());
    H += h * target(i) * (loop.points[i] - c).transpose();
  }
  const Eigen::JacobiSVD<Mat3> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 D = Mat3::Identity();
  D(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  const Mat3 A = svd.matrixU() * D * svd.matrixV().transpose();
  const Quat R = Quat(A).normalized();
  for (std::size_t i = 0; i < n; ++i)
    loop.points[i] = A * (loop.points[i] - c) + centroid;
  loop.points[n] = loop.points[0];
  for (Quat& f : loop.frames)
    f = (R * f).normalized();
}

}  // namespace

void placeLoop(Curve& loop, const std::vector<Vec3>& shape0, const std::vector<Vec3>& shape1,
               const Vec3& centroid, double t) {
  placeOnto(
      loop, [&](std::size_t i) -> Vec3 { return (1 - t) * shape0[i] + t * shape1[i]; }, centroid);
}

void placeLoop(Curve& loop, const std::vector<std::vector<Vec3>>& shapes,
               const std::vector<double>& weights, const Vec3& centroid) {
  placeOnto(
      loop,
      [&](std::size_t i) {
        Vec3 y = Vec3::Zero();
        for (std::size_t k = 0; k < shapes.size(); ++k)
          y += weights[k] * shapes[k][i];
        return y;
      },
      centroid);
}

Closure loopResidual(const Vec3& P0, const Quat& R0, const std::vector<double>& length,
                     const std::vector<Quat>& q) {
  Chain c;
  propagate(P0, R0, length, q, c);
  return missOf(c);
}

double seamRoll(const std::vector<Quat>& frames) {
  const Quat& last = frames.back();
  const Quat carried = Quat::FromTwoVectors(firstColumn(last), firstColumn(frames.front())) * last;
  const Quat d = carried.conjugate() * frames.front();  // about x, up to rounding
  return std::remainder(2 * std::atan2(d.x(), d.w()), 2 * M_PI);
}

std::vector<Quat> closedFrames(const std::vector<Vec3>& points, FrameType type, int turns) {
  if (!isClosed(points))
    throw InvalidCurve(
        "closed frames need a closed curve (its last point its first, at least "
        "3 edges)");
  std::vector<Quat> frames = computeFrames(points, type);
  const std::vector<double> l = edgeLengths(points);
  const std::size_t n = l.size();
  double L = 0;
  for (double x : l)
    L += x;
  const double rho = seamRoll(frames) + 2 * M_PI * turns;
  double sigma = 0;  // arc length of edge i's middle from edge 0's
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) sigma += 0.5 * (l[i - 1] + l[i]);
    frames[i] = (frames[i] * rotX(rho * sigma / L)).normalized();
  }
  return frames;
}

std::vector<Quat> polylineFrames(const std::vector<Vec3>& points, FrameType type, bool closed) {
  return closed ? closedFrames(points, type) : computeFrames(points, type);
}

namespace {

// The least change of lengths and progressions that closes a chain (closure.h). Unknowns
// x = (omega_j, delta_j): q_j = q0_j exp(omega_j), l_j = l0_j + delta_j; cost f = x^T W^-1 x / 2;
// conditions c(x) = (E, g) = 0 with Jacobian J (6 x 4n).
class LoopCloser {
 public:
  LoopCloser(const Vec3& P0, const Quat& R0, const std::vector<double>& l0,
             const std::vector<Quat>& q0, const ClosureOptions& options)
      : P0_(P0),
        R0_(R0),
        l0_(l0),
        q0_(q0),
        n_(l0.size()),
        omega_(n_, Vec3::Zero()),
        mu_(n_, 0.0),
        B_(n_),
        length_(l0),
        q_(q0) {
    for (double x : l0)
      L_ += x;
    wJoint_.resize(n_);
    wEdge_.resize(n_);
    for (std::size_t j = 0; j < n_; ++j) {
      wJoint_[j] = 0.5 * (l0[j] + l0[(j + 1) % n_]) / L_;  // |omega|^2 L / h
      wEdge_[j] = options.lengthWeight * l0[j] * L_;       // delta^2 / (beta l L)
    }
    K_.row(0) = -(R0 * Vec3::UnitY()).transpose();
    K_.row(1) = -(R0 * Vec3::UnitZ()).transpose();
    propagate(P0_, R0_, length_, q_, chain_);
  }

  // Starts from corrections already found (a neighbouring t's): the branch they are on.
  void start(const LoopCorrection& x) {
    omega_ = x.omega;
    mu_ = x.delta;
    refresh();
  }
  LoopCorrection corrections() const { return {omega_, mu_}; }

  double merit() const { return chain_.E.norm() / L_ + chain_.v.norm(); }
  const Chain& chain() const { return chain_; }
  const std::vector<double>& length() const { return length_; }
  const std::vector<Quat>& q() const { return q_; }
  double cost() const {
    double f = 0;
    for (std::size_t j = 0; j < n_; ++j)
      f += omega_[j].squaredNorm() / wJoint_[j] + mu_[j] * mu_[j] / wEdge_[j];
    return 0.5 * f;
  }

  // Gauss-Newton steps of least norm (dx = W J^T A^-1 (-c)) until closed: quadratic near the
  // conditions, each step halved while it does not lower the residual.
  bool restore(double tolerance, int steps) {
    for (int it = 0; it < steps; ++it) {
      if (merit() <= tolerance) return true;
      linearise();
      const Vec5 lambda = solve(-residual());
      std::vector<Vec3> dOmega;
      std::vector<double> dMu;
      transposeTimes(lambda, dOmega, dMu);
      const double before = merit();
      double step = 1;
      for (int halving = 0; halving < 30; ++halving, step *= 0.5) {
        apply(dOmega, dMu, step);
        if (merit() < before) break;
        apply(dOmega, dMu, -step);
      }
      if (!(merit() < before)) return false;
    }
    return merit() <= tolerance;
  }

  // One step of gradient projection on the closed chains: the cost's gradient in the metric W
  // is x itself, its part along the conditions' tangent space P x = x - W J^T A^-1 J x; step
  // x - alpha P x, then restore(). Returns |P x| (the distance from stationarity).
  double projectedGradient(double& alpha, double tolerance) {
    linearise();
    const Vec5 lambda = solve(timesX());
    std::vector<Vec3> dOmega;
    std::vector<double> dMu;
    transposeTimes(lambda, dOmega, dMu);  // W J^T A^-1 J x
    double size = 0;
    for (std::size_t j = 0; j < n_; ++j) {
      dOmega[j] -= omega_[j];  // -P x
      dMu[j] -= mu_[j];
      size = std::max({size, dOmega[j].norm(), std::abs(dMu[j])});
    }
    const double before = cost();
    const std::vector<Vec3> omega = omega_;
    const std::vector<double> mu = mu_;
    for (int tries = 0; tries < 12; ++tries, alpha *= 0.5) {
      apply(dOmega, dMu, alpha);
      if (restore(tolerance, 8) && cost() < before) {
        alpha = std::min(1.0, 2 * alpha);
        return size;
      }
      omega_ = omega;
      mu_ = mu;
      refresh();
    }
    return 0;  // no descent left at rounding level
  }

 private:
  Vec5 residual() const {
    Vec5 c;
    c << chain_.E, K_ * -chain_.v;
    return c;
  }

  // J at x: M = JlInv(g) (the g rows), B_j the world axes of omega_j (R_{j+1} Jr(omega_j)),
  // and A = J W J^T from the sums S0 = sum w C, S1 = sum w [r] C, S2 = sum w [r] C [r]^T,
  // SL = sum w T T^T (C = B B^T, r = P_n - P_{j+1}, T = T_j = dP_n / ddelta_j).
  void linearise() {
    const Chain& c = chain_;
    Mat3 S0 = Mat3::Zero(), S1 = Mat3::Zero(), S2 = Mat3::Zero(), SL = Mat3::Zero();
    for (std::size_t j = 0; j < n_; ++j) {
      B_[j] = c.R[j + 1].toRotationMatrix() * rightJacobian(omega_[j]);
      const Mat3 C = wJoint_[j] * B_[j] * B_[j].transpose();
      const Mat3 X = hat(c.P[n_] - c.P[j + 1]);
      S0 += C;
      S1 += X * C;
      S2 += X * C * X.transpose();
      const Vec3 T = firstColumn(c.R[j]);
      SL += wEdge_[j] * T * T.transpose();
    }
    A_.topLeftCorner<3, 3>() = S2 + SL;
    A_.topRightCorner<3, 2>() = -S1 * K_.transpose();
    A_.bottomLeftCorner<2, 3>() = A_.topRightCorner<3, 2>().transpose();
    A_.bottomRightCorner<2, 2>() = K_ * S0 * K_.transpose();
  }
  Vec5 solve(const Vec5& b) const { return A_.ldlt().solve(b); }

  // J x.
  Vec5 timesX() const {
    const Chain& c = chain_;
    Vec3 e = Vec3::Zero(), a = Vec3::Zero();
    for (std::size_t j = 0; j < n_; ++j) {
      const Vec3 w = B_[j] * omega_[j];
      a += w;
      e += w.cross(c.P[n_] - c.P[j + 1]) + mu_[j] * firstColumn(c.R[j]);
    }
    Vec5 out;
    out << e, K_ * a;
    return out;
  }

  // W J^T lambda.
  void transposeTimes(const Vec5& lambda, std::vector<Vec3>& dOmega,
                      std::vector<double>& dMu) const {
    const Chain& c = chain_;
    const Vec3 lE = lambda.head<3>(), lG = K_.transpose() * lambda.tail<2>();
    dOmega.resize(n_);
    dMu.resize(n_);
    for (std::size_t j = 0; j < n_; ++j) {
      dOmega[j] = wJoint_[j] * B_[j].transpose() * ((c.P[n_] - c.P[j + 1]).cross(lE) + lG);
      dMu[j] = wEdge_[j] * firstColumn(c.R[j]).dot(lE);
    }
  }

  void apply(const std::vector<Vec3>& dOmega, const std::vector<double>& dMu, double step) {
    for (std::size_t j = 0; j < n_; ++j) {
      omega_[j] += step * dOmega[j];
      mu_[j] += step * dMu[j];
    }
    refresh();
  }
  void refresh() {
    for (std::size_t j = 0; j < n_; ++j) {
      q_[j] = (q0_[j] * expMap(omega_[j])).normalized();
      length_[j] = l0_[j] + mu_[j];
    }
    propagate(P0_, R0_, length_, q_, chain_);
    // An edge at a tenth of its length or less is no least change: refused as no progress.
    for (std::size_t j = 0; j < n_; ++j)
      if (!(length_[j] > 0.1 * l0_[j])) chain_.E = Vec3::Constant(INFINITY);
  }

  const Vec3 P0_;
  const Quat R0_;
  const std::vector<double>& l0_;
  const std::vector<Quat>& q0_;
  const std::size_t n_;
  double L_ = 0;
  std::vector<double> wJoint_, wEdge_;
  std::vector<Vec3> omega_;
  std::vector<double> mu_;
  std::vector<Mat3> B_;
  // The tangent rows: the residual (v . e1, v . e2) with e1, e2 the normal axes of R_0, which
  // a world rotation a of T_n changes by K a, K = -(e1, e2)^T.
  Mat23 K_;
  Mat5 A_;
  std::vector<double> length_;
  std::vector<Quat> q_;
  Chain chain_;
};

}  // namespace

// Restoration to a closed chain, then gradient projection to the least cost among closed
// chains (a stationary point: P x = 0, the Lagrangian's stationarity W^-1 x = J^T lambda), so
// the result is the constrained minimum near the uncorrected chain and does not depend on
// which joint is the seam, up to how far the projection settled (kSettled).
Closure closeChain(const Vec3& P0, const Quat& R0, std::vector<double>& length,
                   std::vector<Quat>& q, Curve& out, const ClosureOptions& options,
                   const LoopCorrection* start, LoopCorrection* solved) {
  const std::size_t n = length.size();
  if (n < 3 || q.size() != n)
    throw InvalidArgument("a closed chain needs n >= 3 edges and n joints, got " +
                          std::to_string(n) + " and " + std::to_string(q.size()));
  Chain open;
  propagate(P0, R0, length, q, open);
  Closure report = missOf(open);
  const std::vector<double> l0 = length;
  const std::vector<Quat> q0 = q;
  LoopCloser closer(P0, R0, l0, q0, options);
  if (start && start->omega.size() == n && start->delta.size() == n) closer.start(*start);
  const double tolerance = 1e-15 * (8 + std::sqrt(double(n)));
  if (!closer.restore(tolerance, 50) && !(closer.merit() <= 1e-12))
    throw InvalidCurve("the loop could not be closed (residual " + io::number(closer.merit()) +
                       "): keys too far apart to blend as one closed loop");
  double alpha = 1;
  for (int it = 0; it < options.maxIterations; ++it) {
    report.iterations = it + 1;
    const double size = closer.projectedGradient(alpha, tolerance);
    if (size <= kSettled) break;
  }
  // The shape is closed; its frames' product is now a twist about T_0 alone (lifted: the
  // quaternions' sign kept, so continuous in t), taken out by a roll ramp. A product through
  // -1 (a whole turn) is +2 pi or -2 pi by rounding: the start's twist picks the lift, 4 pi
  // apart, that continues it.
  const Chain& c = closer.chain();
  double roll = missOf(c).roll;
  if (start && start->omega.size() == n)
    roll += 4 * M_PI * std::round((start->roll - roll) / (4 * M_PI));
  if (solved) {
    *solved = closer.corrections();
    solved->roll = roll;
  }
  const std::vector<double> psi = rollRamp(closer.length(), roll);
  length = closer.length();
  q = closer.q();
  out.points.assign(c.P.begin(), c.P.end());
  out.points[n] = out.points[0];
  out.frames.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    out.frames[j] = (c.R[j] * rotX(psi[j])).normalized();
    q[j] = (rotX(-psi[j]) * q[j] * rotX(psi[j + 1])).normalized();
  }
  report.roll = roll;
  return report;
}

}  // namespace skelmorph::morph