#include "skelmorph/morph/field.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "skelmorph/io/text.h"
#include "skelmorph/morph/error.h"

namespace skelmorph::morph {

void ScalarField::validate(const char* what) const {
  const std::string name(what);
  if (position.size() != value.size())
    throw InvalidArgument(name + ": " + std::to_string(position.size()) + " positions but " +
                          std::to_string(value.size()) + " values");
  for (std::size_t k = 0; k < value.size(); ++k) {
    if (!std::isfinite(position[k]) || !std::isfinite(value[k]))
      throw InvalidArgument(name + ": entry " + std::to_string(k) + " is not finite");
    if (position[k] < 0.0 || position[k] > 1.0)
      throw InvalidArgument(name + ": position " + io::exact(position[k]) + " of entry " +
                            std::to_string(k) + " is outside [0, 1] (normalised arc length)");
    if (k > 0 && !(position[k] > position[k - 1]))
      throw InvalidArgument(name + ": positions must increase strictly (entry " +
                            std::to_string(k) + ")");
  }
}

std::vector<double> monotoneTangents(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = x.size();
  std::vector<double> m(n, 0.0);
  if (n < 2) return m;
  std::vector<double> d(n - 1);
  for (std::size_t k = 0; k + 1 < n; ++k)
    d[k] = (y[k + 1] - y[k]) / (x[k + 1] - x[k]);
  m[0] = d[0];
  m[n - 1] = d[n - 2];
  for (std::size_t k = 1; k + 1 < n; ++k) {
    if (d[k - 1] * d[k] <= 0) {
      m[k] = 0;  // local extremum: flat, so no overshoot
      continue;
    }
    const double catmullRom = (y[k + 1] - y[k - 1]) / (x[k + 1] - x[k - 1]);
    const double bound = 3.0 * std::min(std::abs(d[k - 1]), std::abs(d[k]));
    m[k] = std::copysign(std::min(std::abs(catmullRom), bound), catmullRom);
  }
  return m;
}

double hermite(double x0, double x1, double y0, double y1, double m0, double m1, double x) {
  const double h = x1 - x0, s = (x - x0) / h;
  const double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * y0 + (s3 - 2 * s2 + s) * h * m0 + (-2 * s3 + 3 * s2) * y1 +
         (s3 - s2) * h * m1;
}

double ScalarField::operator()(double u) const {
  if (value.empty()) return 0.0;
  if (value.size() == 1 || u <= position.front()) return value.front();
  if (u >= position.back()) return value.back();
  const std::size_t k =
      std::upper_bound(position.begin(), position.end(), u) - position.begin() - 1;
  if (interp == Interp::Linear) {
    const double s = (u - position[k]) / (position[k + 1] - position[k]);
    return (1 - s) * value[k] + s * value[k + 1];
  }
  const std::vector<double> m = monotoneTangents(position, value);
  return hermite(position[k], position[k + 1], value[k], value[k + 1], m[k], m[k + 1], u);
}

void ScalarField::sampleIncreasing(const double* u, std::size_t count, double* out,
                                   std::size_t stride) const {
  if (value.size() <= 1) {
    for (std::size_t i = 0; i < count; ++i)
      out[i * stride] = value.empty() ? 0.0 : value.front();
    return;
  }
  const std::vector<double> m =
      interp == Interp::Smooth ? monotoneTangents(position, value) : std::vector<double>();
  std::size_t k = 0;  // position[k] <= u < position[k + 1], as operator()'s upper_bound
  for (std::size_t i = 0; i < count; ++i) {
    const double x = u[i];
    double v;
    if (x <= position.front()) {
      v = value.front();
    } else if (x >= position.back()) {
      v = value.back();
    } else {
      while (position[k + 1] <= x)
        ++k;
      if (interp == Interp::Linear) {
        const double s = (x - position[k]) / (position[k + 1] - position[k]);
        v = (1 - s) * value[k] + s * value[k + 1];
      } else {
        v = hermite(position[k], position[k + 1], value[k], value[k + 1], m[k], m[k + 1], x);
      }
    }
    out[i * stride] = v;
  }
}

}  // namespace skelmorph::morph