#include "kernels.h"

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

}  // namespace skelmorph::morph::detail
