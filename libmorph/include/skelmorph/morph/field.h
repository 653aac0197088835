// Scalar fields along a curve (paper section 5): values given at arc-length positions
// and interpolated along the curve, used for twist angles and transformation speed.
#pragma once

#include <vector>

#include "skelmorph/io/names.h"

namespace skelmorph::morph {

/// A scalar field over the normalised arc length u in [0, 1] (0 at the first point,
/// 1 at the last). Outside the first/last position the end value holds.
struct ScalarField {
  enum class Interp {
    Linear,  ///< piecewise linear between positions
    Smooth,  ///< C1 monotone cubic Hermite (Fritsch-Carlson): no overshoot between values
  };
  std::vector<double> position;  ///< normalised arc length of each value, strictly increasing
  std::vector<double> value;     ///< field values (radians for a twist, a > 0 for a speed)
  Interp interp = Interp::Linear;

  static ScalarField constant(double v) { return ScalarField{{0.0}, {v}, Interp::Linear}; }
  bool empty() const { return value.empty(); }
  /// Throws InvalidArgument for mismatched sizes, non-finite or non-increasing positions.
  void validate(const char* what) const;
  double operator()(double u) const;
  /// The field at count non-decreasing positions u, into out[0], out[stride], ...: the values
  /// operator() gives, one walk through the positions (masks sampled at every edge and joint).
  void sampleIncreasing(const double* u, std::size_t count, double* out, std::size_t stride) const;
};

inline constexpr io::NameTable<ScalarField::Interp, 2> kFieldInterpNames{
    {{ScalarField::Interp::Linear, "linear"}, {ScalarField::Interp::Smooth, "smooth"}}};

/// Tangents of a C1 monotone cubic Hermite through (x_k, y_k) (Fritsch-Carlson limiter:
/// zero at local extrema, |m| <= 3 min(|d_{k-1}|, |d_k|)); x strictly increasing.
std::vector<double> monotoneTangents(const std::vector<double>& x, const std::vector<double>& y);

/// Cubic Hermite on [x0, x1] with end values y0, y1 and end slopes m0, m1 at x.
double hermite(double x0, double x1, double y0, double y1, double m0, double m1, double x);

/// The speed law of the paper's section 5.2: f(t) = a t / (a t + 1 - t) for a speed a > 0.
/// f(0) = 0 and f(1) = 1 exactly, f'(t) = a / (a t + 1 - t)^2 > 0, f'(0) = a, f'(1) = 1/a;
/// a = 1 is the uniform blend, a > 1 changes early, a < 1 late. C-infinity on [0, 1].
inline double speedLaw(double a, double t) {
  return a * t / (a * t + (1.0 - t));
}

}  // namespace skelmorph::morph