#include "kernels.h"

#include <algorithm>
#include <cmath>

#include "skelmorph/morph/field.h"

// One clone per instruction set, picked at load time by an ifunc resolver. ThreadSanitizer
// builds (make tsan) go without: an instrumented resolver runs before TSan is initialised.
#ifdef SKELMORPH_NO_CLONES
#define SKELMORPH_CLONES
#else
#define SKELMORPH_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#endif

namespace skelmorph::morph::detail {

// No contraction to FMA here (the project builds with -ffp-contract=off through
// -std=c++17), so the AVX-512 and AVX2 clones round exactly like the default one.
SKELMORPH_CLONES void slerpJoints(std::size_t m, double t, const double* speed,
                                  const double* planes, double* out) {
  const double* Omega = planes;
  const double *aw = planes + m, *ax = planes + 2 * m, *ay = planes + 3 * m, *az = planes + 4 * m;
  const double *bw = planes + 5 * m, *bx = planes + 6 * m, *by = planes + 7 * m,
               *bz = planes + 8 * m;
  auto joint = [&](std::size_t i, double ti) {
    double s, c;
    sinCosHalfPi(ti * Omega[i], s, c);
    out[4 * i + 0] = c * ax[i] + s * bx[i];
    out[4 * i + 1] = c * ay[i] + s * by[i];
    out[4 * i + 2] = c * az[i] + s * bz[i];
    out[4 * i + 3] = c * aw[i] + s * bw[i];
  };
  if (speed) {
    for (std::size_t i = 0; i < m; ++i)
      joint(i, speedLaw(speed[i], t));
  } else {
    for (std::size_t i = 0; i < m; ++i)
      joint(i, t);
  }
}

namespace {

template <bool kSpeed, bool kPhi>
inline void swingLoop(std::size_t m, double t, const double* speed, const double* alpha0,
                      const double* alpha1, const double* theta0, const double* theta1,
                      const double* phi0, const double* phi1, double* out) {
  for (std::size_t i = 0; i < m; ++i) {
    const double ti = kSpeed ? speedLaw(speed[i], t) : t;
    double sa, ca, st, ct;
    sinCosHalfPi(0.5 * ((1 - ti) * alpha0[i] + ti * alpha1[i]), sa, ca);
    sinCos((1 - ti) * theta0[i] + ti * theta1[i], st, ct);
    const double y = -sa * st, z = sa * ct;  // eq. 10: axis (0, -sin theta, cos theta)
    if (kPhi) {
      double sp, cp;
      sinCos(0.5 * ((1 - ti) * phi0[i] + ti * phi1[i]), sp, cp);
      out[4 * i + 0] = ca * sp;  // swing * rotX(phi)
      out[4 * i + 1] = y * cp + z * sp;
      out[4 * i + 2] = z * cp - y * sp;
      out[4 * i + 3] = ca * cp;
    } else {
      out[4 * i + 0] = 0.0;
      out[4 * i + 1] = y;
      out[4 * i + 2] = z;
      out[4 * i + 3] = ca;
    }
  }
}

}  // namespace

SKELMORPH_CLONES void swingJoints(std::size_t m, double t, const double* speed,
                                  const double* alpha0, const double* alpha1, const double* theta0,
                                  const double* theta1, const double* phi0, const double* phi1,
                                  double* out) {
  if (speed && phi0)
    swingLoop<true, true>(m, t, speed, alpha0, alpha1, theta0, theta1, phi0, phi1, out);
  else if (speed)
    swingLoop<true, false>(m, t, speed, alpha0, alpha1, theta0, theta1, phi0, phi1, out);
  else if (phi0)
    swingLoop<false, true>(m, t, speed, alpha0, alpha1, theta0, theta1, phi0, phi1, out);
  else
    swingLoop<false, false>(m, t, speed, alpha0, alpha1, theta0, theta1, phi0, phi1, out);
}

SKELMORPH_CLONES void mixJointsQ(std::size_t m, std::size_t K, const double* weights,
                                 std::size_t stride, const double* logs, const double* mean,
                                 double* out) {
  constexpr std::size_t kBlock = 256;
  double vx[kBlock], vy[kBlock], vz[kBlock];
  const double *mw = mean, *mx = mean + m, *my = mean + 2 * m, *mz = mean + 3 * m;
  for (std::size_t i0 = 0; i0 < m; i0 += kBlock) {
    const std::size_t b = std::min(kBlock, m - i0);
    for (std::size_t i = 0; i < b; ++i)
      vx[i] = vy[i] = vz[i] = 0.0;
    for (std::size_t k = 0; k < K; ++k) {
      const double* lx = logs + 3 * k * m + i0;
      const double* ly = lx + m;
      const double* lz = ly + m;
      const double* w = weights + stride * i0 + k;
      if (stride == 0) {
        const double wk = *w;
        for (std::size_t i = 0; i < b; ++i) {
          vx[i] += wk * lx[i];
          vy[i] += wk * ly[i];
          vz[i] += wk * lz[i];
        }
      } else {
        for (std::size_t i = 0; i < b; ++i) {
          const double wk = w[stride * i];
          vx[i] += wk * lx[i];
          vy[i] += wk * ly[i];
          vz[i] += wk * lz[i];
        }
      }
    }
    for (std::size_t i = 0; i < b; ++i) {
      // exp(v) = (cos |v|/2, sin(|v|/2) v / |v|); sinCos is exact at 0, so v = 0 gives 1.
      const double angle = std::sqrt(vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i]);
      double s, c;
      sinCos(0.5 * angle, s, c);
      const double f = s / (angle > 0 ? angle : 1.0);
      const std::size_t j = i0 + i;
      const Q4 q = mul(Q4{mw[j], mx[j], my[j], mz[j]}, Q4{c, f * vx[i], f * vy[i], f * vz[i]});
      out[4 * j + 0] = q.x;
      out[4 * j + 1] = q.y;
      out[4 * j + 2] = q.z;
      out[4 * j + 3] = q.w;
    }
  }
}

SKELMORPH_CLONES void mixValues(std::size_t count, std::size_t m, std::size_t K,
                                const double* weights, std::size_t stride, const double* values,
                                double* out) {
  for (std::size_t i = 0; i < count; ++i)
    out[i] = 0.0;
  for (std::size_t k = 0; k < K; ++k) {
    const double* v = values + k * m;
    const double* w = weights + k;
    if (stride == 0) {
      const double wk = *w;
      for (std::size_t i = 0; i < count; ++i)
        out[i] += wk * v[i];
    } else {
      for (std::size_t i = 0; i < count; ++i)
        out[i] += w[stride * i] * v[i];
    }
  }
}

SKELMORPH_CLONES void splineSpeeds(std::size_t count, double knot, const Vec3& b, const Vec3& c2,
                                   const Vec3& d, const double* u, double* out) {
  const double bx = b.x(), by = b.y(), bz = b.z(), cx = c2.x(), cy = c2.y(), cz = c2.z();
  const double dx = d.x(), dy = d.y(), dz = d.z();
  for (std::size_t i = 0; i < count; ++i) {
    const double h = u[i] - knot, h3 = 3 * h;
    const double x = bx + h * (cx + h3 * dx);
    const double y = by + h * (cy + h3 * dy);
    const double z = bz + h * (cz + h3 * dz);
    out[i] = std::sqrt(x * x + y * y + z * z);
  }
}

}  // namespace skelmorph::morph::detail
