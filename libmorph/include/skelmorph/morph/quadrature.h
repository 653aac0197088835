// Gauss-Legendre quadrature nodes and weights (exact for polynomials of degree 15).
#pragma once

namespace skelmorph::morph {

/// The 8-point rule on [-1, 1]: nodes +-kGaussNode[k] with weights kGaussWeight[k].
constexpr double kGaussNode[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                                  0.9602898564975363};
constexpr double kGaussWeight[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                                    0.1012285362903763};

/// Integral of f over [a, b] by the 8-point rule.
template <class F>
double gaussLegendre8(F&& f, double a, double b) {
  const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
  double total = 0;
  for (int k = 0; k < 4; ++k)
    total += kGaussWeight[k] * (f(mid - half * kGaussNode[k]) + f(mid + half * kGaussNode[k]));
  return total * half;
}

}  // namespace skelmorph::morph