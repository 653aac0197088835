#include "skelmorph/morph/frames.h"

#include <cmath>

#include "frames_detail.h"
#include "skelmorph/morph/error.h"
#include "skelmorph/morph/rotation.h"

namespace skelmorph::morph {
namespace {

Quat frameFromColumns(const Vec3& T, const Vec3& b) {
  Eigen::Matrix3d m;
  m.col(0) = T;
  m.col(1) = b.cross(T);
  m.col(2) = b;
  return Quat(m).normalized();
}

// The unit vector along b orthogonal to T, or zero when b is (nearly) along T.
Vec3 orthogonalTo(const Vec3& b, const Vec3& T) {
  const Vec3 p = b - b.dot(T) * T;
  const double n = p.norm();
  return n > 1e-8 ? Vec3(p / n) : Vec3::Zero();
}

// The world axis least aligned with T (ties to x, y, z in that order), made orthogonal.
Vec3 fallbackBinormal(const Vec3& T) {
  int best = 0;
  for (int k = 1; k < 3; ++k)
    if (std::abs(T[k]) < std::abs(T[best])) best = k;
  return orthogonalTo(Vec3::Unit(best), T);
}

std::vector<Vec3> unitTangents(const std::vector<Vec3>& points) {
  std::vector<Vec3> T(points.size() - 1);
  for (std::size_t i = 0; i + 1 < points.size(); ++i)
    T[i] = (points[i + 1] - points[i]).normalized();
  return T;
}

double wrapNear(double angle, double reference) {
  return angle - 2.0 * M_PI * std::round((angle - reference) / (2.0 * M_PI));
}

}  // namespace

Quat initialFrame(const std::vector<Vec3>& points) {
  validatePolyline(points);
  const std::vector<Vec3> T = unitTangents(points);
  for (std::size_t i = 0; i + 1 < T.size(); ++i) {
    const Vec3 c = T[i].cross(T[i + 1]);
    if (c.norm() > kBendEpsilon) {
      const Vec3 b = orthogonalTo(c.normalized(), T[0]);
      if (b.squaredNorm() > 0) return frameFromColumns(T[0], b);
      break;
    }
  }
  return frameFromColumns(T[0], fallbackBinormal(T[0]));
}

std::vector<Quat> computeFrames(const std::vector<Vec3>& points, FrameType type) {
  return detail::propagate(points, type).frames;
}

namespace detail {

Propagation propagate(const std::vector<Vec3>& points, FrameType type) {
  validatePolyline(points);
  const std::vector<Vec3> T = unitTangents(points);
  const std::size_t n = T.size();
  Propagation out;
  out.frames.resize(n);
  out.q.resize(n - 1);
  out.alpha.resize(n - 1);
  out.theta.resize(n - 1);
  out.phi.assign(n - 1, 0.0);
  std::vector<bool> defined(n - 1, false);

  if (type == FrameType::Rpaf) {
    Quat R = initialFrame(points);
    double thetaLast = 0;
    bool anyDefined = false;
    for (std::size_t i = 0; i + 1 < n; ++i) {
      out.frames[i] = R;
      // The frame's own tangent (not T_i) so that rounding does not accumulate.
      const Vec3 t = firstColumn(R);
      const Vec3 c = t.cross(T[i + 1]);
      const double s = c.norm(), cosine = t.dot(T[i + 1]);
      double alpha = std::atan2(s, cosine), theta = thetaLast;
      if (s > kBendEpsilon) {
        const Vec3 b = R.conjugate() * (c / s);  // eq. 10: b = (0, -sin theta, cos theta)
        theta = wrapNear(std::atan2(-b.y(), b.z()), thetaLast);
        defined[i] = true;
      } else if (cosine < 0) {
        alpha = M_PI;  // reversal: axis undefined, turn about the carried binormal
        defined[i] = true;
      } else {
        alpha = 0;
      }
      if (defined[i]) {
        if (!anyDefined) {
          // Leading straight edges take the first defined binormal angle.
          for (std::size_t k = 0; k < i; ++k)
            out.theta[k] = theta;
          anyDefined = true;
        }
        thetaLast = theta;
      }
      out.alpha[i] = alpha;
      out.theta[i] = theta;
      out.q[i] = swingQuat(alpha, theta);  // eq. 9: R_{i+1} = R_i exp(alpha_i b_i)
      R = (R * out.q[i]).normalized();
    }
    out.frames[n - 1] = R;
    return out;
  }

  // Frenet: binormal at the end of each edge, undefined ones carried.
  std::vector<Vec3> B(n, Vec3::Zero());
  int first = -1;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const Vec3 c = T[i].cross(T[i + 1]);
    if (c.norm() > kBendEpsilon) {
      B[i] = c.normalized();
      if (first < 0) first = static_cast<int>(i);
    }
  }
  Vec3 carry = first >= 0 ? B[first] : fallbackBinormal(T[0]);
  for (std::size_t i = 0; i < n; ++i) {
    if (B[i].squaredNorm() == 0) {
      Vec3 b = orthogonalTo(carry, T[i]);
      B[i] = b.squaredNorm() > 0 ? b : fallbackBinormal(T[i]);
    }
    carry = B[i];
    out.frames[i] = frameFromColumns(T[i], orthogonalTo(B[i], T[i]));
  }
  double thetaLast = 0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    out.q[i] = (out.frames[i].conjugate() * out.frames[i + 1]).normalized();
    const SwingTwist st = swingTwist(out.q[i], thetaLast);
    out.alpha[i] = st.alpha;
    out.theta[i] = wrapNear(st.theta, thetaLast);
    out.phi[i] = st.phi;
    thetaLast = out.theta[i];
  }
  return out;
}

}  // namespace detail
}  // namespace skelmorph::morph