#include "skelmorph/morph/rotation.h"

#include <cmath>

namespace skelmorph::morph {

Quat rotX(double angle) {
  return Quat(std::cos(0.5 * angle), std::sin(0.5 * angle), 0.0, 0.0);
}

// eq. 10 of [Lazarus 1995]: the progression about b = (0, -sin theta, cos theta).
Quat swingQuat(double alpha, double theta) {
  const double s = std::sin(0.5 * alpha);
  return Quat(std::cos(0.5 * alpha), 0.0, -s * std::sin(theta), s * std::cos(theta));
}

Vec3 firstColumn(const Quat& q) {
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  return Vec3(1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + w * z), 2.0 * (x * z - w * y));
}

SwingTwist swingTwist(const Quat& q, double thetaHint) {
  SwingTwist out;
  const Vec3 T = firstColumn(q);
  const Vec3 axis = Vec3::UnitX().cross(T);  // (0, -T.z, T.y)
  const double s = axis.norm();
  out.alpha = std::atan2(s, T.x());
  if (s > 1e-10) {
    out.theta = std::atan2(-axis.y(), axis.z());
    out.axisDefined = true;
  } else {
    out.theta = thetaHint;
    out.axisDefined = false;
  }
  const Quat swing = swingQuat(out.alpha, out.theta);
  const Quat twist = swing.conjugate() * q;  // a rotation about x
  out.phi = 2.0 * std::atan2(twist.x(), twist.w());
  if (out.phi > M_PI) out.phi -= 2.0 * M_PI;
  if (out.phi <= -M_PI) out.phi += 2.0 * M_PI;
  return out;
}

Slerp::Slerp(const Quat& a, const Quat& b) {
  q0 = a.coeffs();
  Eigen::Vector4d q1 = b.coeffs();
  double c = q0.dot(q1);
  if (c < 0) {  // short arc: q1 and -q1 are the same rotation
    q1 = -q1;
    c = -c;
  }
  const Eigen::Vector4d perp = q1 - c * q0;
  const double s = perp.norm();
  Omega = std::atan2(s, c);
  u = s > 0 ? Eigen::Vector4d(perp / s) : Eigen::Vector4d::Zero();
}

Quat Slerp::operator()(double t) const {
  const double a = t * Omega;
  const Eigen::Vector4d r = std::cos(a) * q0 + std::sin(a) * u;
  Quat out;
  out.coeffs() = r;
  return out;
}

Quat slerp(const Quat& q0, const Quat& q1, double t) {
  return Slerp(q0, q1)(t);
}

double sphereDistance(const Quat& q0, const Quat& q1) {
  const double c = std::abs(q0.coeffs().dot(q1.coeffs()));
  const double s = (q1.coeffs() - (q0.coeffs().dot(q1.coeffs())) * q0.coeffs()).norm();
  return std::atan2(s, c);
}

Vec3 logMap(const Quat& q) {
  Eigen::Vector4d c = q.coeffs();
  if (c.w() < 0) c = -c;
  const Vec3 v(c.x(), c.y(), c.z());
  const double s = v.norm();
  if (s == 0) return Vec3::Zero();
  const double half = std::atan2(s, c.w());
  return v * (2.0 * half / s);
}

Quat expMap(const Vec3& v) {
  const double angle = v.norm();
  if (angle == 0) return Quat::Identity();
  const Vec3 axis = v / angle;
  const double s = std::sin(0.5 * angle);
  return Quat(std::cos(0.5 * angle), s * axis.x(), s * axis.y(), s * axis.z());
}

}  // namespace skelmorph::morph