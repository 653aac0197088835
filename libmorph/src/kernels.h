// Internal: the inner-loop arithmetic of blend evaluation, written so that the compiler can
// keep it in registers: a plain quaternion product whose partial sums pair up (12 cycles of
// latency on the propagation chain instead of 16), and sine/cosine polynomials that inline
// (a call to libm's sin/cos per edge costs more than the rest of the loop).
#pragma once

#include "morph/curve.h"

namespace morph::detail {

struct Q4 {
  double w, x, y, z;
};

inline Q4 toQ4(const Quat& q) {
  return {q.w(), q.x(), q.y(), q.z()};
}
inline Quat toQuat(const Q4& q) {
  return Quat(q.w, q.x, q.y, q.z);
}

/// Hamilton product a * b.
inline Q4 mul(const Q4& a, const Q4& b) {
  return {(a.w * b.w - a.x * b.x) - (a.y * b.y + a.z * b.z),
          (a.w * b.x + a.x * b.w) + (a.y * b.z - a.z * b.y),
          (a.w * b.y - a.x * b.z) + (a.y * b.w + a.z * b.x),
          (a.w * b.z + a.x * b.y) - (a.y * b.x - a.z * b.w)};
}

/// One Newton step towards unit norm, q (3 - |q|^2) / 2: squares the norm error, no sqrt.
inline Q4 renormalize(const Q4& q) {
  const double f = 1.5 - 0.5 * ((q.w * q.w + q.x * q.x) + (q.y * q.y + q.z * q.z));
  return {q.w * f, q.x * f, q.y * f, q.z * f};
}

/// First column of the rotation of a unit quaternion: the frame's tangent.
inline Vec3 tangent(const Q4& q) {
  return Vec3(1.0 - 2.0 * (q.y * q.y + q.z * q.z), 2.0 * (q.x * q.y + q.w * q.z),
              2.0 * (q.x * q.z - q.w * q.y));
}

/// sin and cos of |h| <= pi/4 (+1e-9) by their Taylor series to degree 17 and 16
/// (truncation below 3e-18), evaluated with Estrin's scheme for a short dependency chain.
/// Exact at h = 0.
inline void sinCosQuarterPi(double h, double& s, double& c) {
  constexpr double s3 = -1.0 / 6, s5 = 1.0 / 120, s7 = -1.0 / 5040, s9 = 1.0 / 362880,
                   s11 = -1.0 / 39916800, s13 = 1.0 / 6227020800.0, s15 = -1.0 / 1307674368000.0,
                   s17 = 1.0 / 355687428096000.0;
  constexpr double c2 = -1.0 / 2, c4 = 1.0 / 24, c6 = -1.0 / 720, c8 = 1.0 / 40320,
                   c10 = -1.0 / 3628800, c12 = 1.0 / 479001600, c14 = -1.0 / 87178291200.0,
                   c16 = 1.0 / 20922789888000.0;
  const double z = h * h, z2 = z * z, z4 = z2 * z2;
  const double ps =
      ((s3 + s5 * z) + z2 * (s7 + s9 * z)) + z4 * ((s11 + s13 * z) + z2 * (s15 + s17 * z));
  const double pc =
      ((c2 + c4 * z) + z2 * (c6 + c8 * z)) + z4 * ((c10 + c12 * z) + z2 * (c14 + c16 * z));
  s = h + (h * z) * ps;
  c = 1.0 + z * pc;
}

/// sin and cos of |x| <= pi/2: the half angle, then sin 2h = 2 s c, cos 2h = (c - s)(c + s).
inline void sinCosHalfPi(double x, double& s, double& c) {
  double sh, ch;
  sinCosQuarterPi(0.5 * x, sh, ch);
  s = 2.0 * sh * ch;
  c = (ch - sh) * (ch + sh);
}

/// sin and cos of any finite x: reduced modulo 2 pi (Cody-Waite, two-part 2 pi) to
/// [-pi, pi], then a quarter angle and two double-angle steps.
inline void sinCos(double x, double& s, double& c) {
  constexpr double kInvTwoPi = 0.15915494309189533577;
  constexpr double kTwoPiHi = 6.28318530717958623200;      // 2 pi rounded to double
  constexpr double kTwoPiLo = 2.44929359829470635445e-16;  // 2 pi - kTwoPiHi
  constexpr double kRound = 6755399441055744.0;            // 1.5 * 2^52: round to nearest
  const double k = (x * kInvTwoPi + kRound) - kRound;
  const double r = (x - k * kTwoPiHi) - k * kTwoPiLo;
  double sh, ch;
  sinCosHalfPi(0.5 * r, sh, ch);
  s = 2.0 * sh * ch;
  c = (ch - sh) * (ch + sh);
}

/// Method Q's progressions for m joints: out[4 i .. 4 i + 3] = (x, y, z, w) of
/// cos(t_i Omega_i) q0_i + sin(t_i Omega_i) u_i, with t_i = speedLaw(a_i, t) when `speed`
/// (a_i per joint) is given, else t. `planes` holds Omega, q0 (w, x, y, z), u (w, x, y, z) as
/// 9 consecutive arrays of m values. Built for AVX2 and plain x86-64 with the same rounding.
void slerpJoints(std::size_t m, double t, const double* speed, const double* planes, double* out);

/// Method A's progressions for m joints, eq. 10 with alpha and theta (and phi, when phi0 is
/// given) lerped at t_i: out[4 i ..] = (x, y, z, w) of S(alpha, theta) rotX(phi).
void swingJoints(std::size_t m, double t, const double* speed, const double* alpha0,
                 const double* alpha1, const double* theta0, const double* theta1,
                 const double* phi0, const double* phi1, double* out);

}  // namespace morph::detail
