// Internal: the inner-loop arithmetic of blend evaluation, written so that the compiler can
// keep it in registers: a plain quaternion product whose partial sums pair up (12 cycles of
// latency on the propagation chain instead of 16), and sine/cosine polynomials that inline
// (a call to libm's sin/cos per edge costs more than the rest of the loop).
#pragma once

#include <cmath>

#include "skelmorph/morph/curve.h"

namespace skelmorph::morph::detail {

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

/// sin and cos of |h| <= pi/4 (+1e-9): minimax polynomials of degree 13 and 14 on
/// [-pi/4, pi/4] (the classic coefficients of Sun's fdlibm kernels, error below 1 ulp of the
/// polynomial part), evaluated with Estrin's scheme for a short dependency chain. Exact at 0.
inline void sinCosQuarterPi(double h, double& s, double& c) {
  constexpr double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                   S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                   S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
  constexpr double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                   C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                   C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
  const double z = h * h, z2 = z * z, z4 = z2 * z2;
  const double ps = (S1 + S2 * z) + z2 * (S3 + S4 * z) + z4 * (S5 + S6 * z);
  const double pc = (C1 + C2 * z) + z2 * (C3 + C4 * z) + z4 * (C5 + C6 * z);
  s = h + (h * z) * ps;
  c = (1.0 - 0.5 * z) + z2 * pc;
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
/// 9 consecutive arrays of m values. Built for AVX-512, AVX2 and x86-64, rounding alike.
void slerpJoints(std::size_t m, double t, const double* speed, const double* planes, double* out);

/// Hamilton product a * b for b = (w, 0, y, z), a swing of eq. 10 (no twist part).
inline Q4 mulSwing(const Q4& a, const Q4& b) {
  return {a.w * b.w - (a.y * b.y + a.z * b.z), a.x * b.w + (a.y * b.z - a.z * b.y),
          (a.w * b.y + a.y * b.w) - a.x * b.z, (a.w * b.z + a.z * b.w) + a.x * b.y};
}

/// Method A's progressions for m joints, eq. 10 with alpha and theta (and phi, when phi0 is
/// given) lerped at t_i: out[4 i ..] = (x, y, z, w) of S(alpha, theta) rotX(phi).
void swingJoints(std::size_t m, double t, const double* speed, const double* alpha0,
                 const double* alpha1, const double* theta0, const double* theta1,
                 const double* phi0, const double* phi1, double* out);

/// Method A round a loop: the bend plane of K keys' joint (radians): the keys' planes, each
/// taken within pi of the plane of the key that turns most there (w_k alpha_k largest),
/// averaged with weights w_k alpha_k / sum_j w_j alpha_j, each key's share of the mixed turn.
/// A key that is straight there (its binormal angle noise) weighs nothing; keys that turn alike
/// are lerped as the paper does (K = 2, weights (1 - t, t): theta_0 + t d, d the short way
/// round); the plane moves continuously with the weights, and is key k's own for one-hot
/// weights. Where the mixed turn is 0 or below (the swing then turns by nothing), the weights
/// alone. Values of key k at alpha[k * stride], theta[k * stride], weights at w[k * wstride].
inline double bendPlane(std::size_t K, const double* w, std::size_t wstride, const double* alpha,
                        const double* theta, std::size_t stride) {
  double turn = 0, most = -INFINITY;
  std::size_t r = 0;
  for (std::size_t k = 0; k < K; ++k) {
    const double a = w[k * wstride] * alpha[k * stride];
    turn += a;
    if (std::abs(a) > most) {
      most = std::abs(a);
      r = k;
    }
  }
  const double ref = theta[r * stride];
  double plane = ref;
  for (std::size_t k = 0; k < K; ++k) {
    if (k == r) continue;
    const double d = theta[k * stride] - ref;
    const double share = turn > 0 ? w[k * wstride] * alpha[k * stride] / turn : w[k * wstride];
    plane += share * (d - 2 * M_PI * std::round(d / (2 * M_PI)));
  }
  return plane;
}

/// Blend shapes' method Q progressions for m joints: out[4 i .. 4 i + 3] = (x, y, z, w) of
/// mean_i exp(v_i), v_i = sum_k w_{i,k} v_{k,i} summed in key order. `logs` holds the K keys'
/// rotation vectors about the mean as 3 K arrays of m values (key k's x, y, z in arrays 3 k,
/// 3 k + 1, 3 k + 2); `mean` the means as 4 arrays (w, x, y, z); w_{i,k} = weights[stride i + k]
/// (stride 0: one row of K for every joint). Worked in blocks that stay in L1, so that each
/// key's rotation vectors are read once.
void mixJointsQ(std::size_t m, std::size_t K, const double* weights, std::size_t stride,
                const double* logs, const double* mean, double* out);

/// Weighted sums of K keys' values: out[i] = sum_k weights[stride i + k] values[k m + i] for
/// i < count, summed in key order (method A's angles and the edges' twists of a mix).
void mixValues(std::size_t count, std::size_t m, std::size_t K, const double* weights,
               std::size_t stride, const double* values, double* out);

/// The speeds |b + h (2 c + 3 h d)|, h = u[i] - knot, of a cubic segment P(u) = a + b h +
/// c h^2 + d h^3 (resample.cpp's CubicSpline) at count parameters u, c2 = 2 c: the operations
/// of Eigen's (b + h * (2 * c + 3 * h * d)).norm() in the same order, so the same bits, two or
/// four at a time.
void splineSpeeds(std::size_t count, double knot, const Vec3& b, const Vec3& c2, const Vec3& d,
                  const double* u, double* out);

/// q unchanged, but opaque to the optimiser: an empty asm that takes and gives back its four
/// values in SSE registers (no instruction). Stored as frames[i] in the chain below, R would
/// otherwise start GCC 12's SLP vectoriser (-O3) on the four adjacent stores: it rebuilt the
/// whole product R_{i-1} q_i a second time in packed form (unpck/shuf, a spill) beside the scalar
/// one the tangent and the next step need, and BM_BlendQ/1e6 took 1.37x as long (the regression
/// of 00830e3, which moved the chain here; docs/performance.md "The chain's stores"). Bits are
/// unchanged: the same scalar product is computed once.
inline Q4 opaque(Q4 q) {
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__)) && defined(__SSE2__)
  asm("" : "+x"(q.w), "+x"(q.x), "+x"(q.y), "+x"(q.z));
#endif
  return q;
}

/// The propagation chain of an evaluation: R_0 = R, R_i = R_{i-1} q_i (q_i read from
/// frames[i], i >= 1, as a pass of slerpJoints() or swingJoints() left it; kSwingOnly: pure
/// swings, x = 0), renormalised every 16 steps; frames[i] <- R_i rotX(twist(i)) when kTwist,
/// else R_i; points[i + 1] = points[i] + length(i) T(R_i), points[0] = P.
template <bool kSwingOnly, bool kTwist, class Length, class Twist>
inline void propagate(std::size_t n, Q4 R, Vec3 P, Quat* frames, Vec3* points, Length length,
                      Twist twist) {
  points[0] = P;
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) {
      if constexpr (kSwingOnly)
        R = mulSwing(R, toQ4(frames[i]));
      else
        R = mul(R, toQ4(frames[i]));
      if ((i & 15) == 0) R = renormalize(R);
    }
    if constexpr (kTwist) {
      double s, c;
      sinCos(0.5 * twist(i), s, c);
      frames[i] = toQuat(mul(R, Q4{c, s, 0, 0}));
    } else {
      frames[i] = toQuat(opaque(R));
    }
    P += length(i) * tangent(R);
    points[i + 1] = P;
  }
}

/// propagate() with its compile-time choices made at run time (swingOnly: method A without a
/// twist part; twist: a twist field on the edges).
template <class Length, class Twist>
inline void propagate(bool swingOnly, bool twist, std::size_t n, Q4 R, Vec3 P, Quat* frames,
                      Vec3* points, Length length, Twist twistAt) {
  if (swingOnly && twist)
    propagate<true, true>(n, R, P, frames, points, length, twistAt);
  else if (swingOnly)
    propagate<true, false>(n, R, P, frames, points, length, twistAt);
  else if (twist)
    propagate<false, true>(n, R, P, frames, points, length, twistAt);
  else
    propagate<false, false>(n, R, P, frames, points, length, twistAt);
}

}  // namespace skelmorph::morph::detail
