// Scalar fields along a curve (morph/field.h): constant, piecewise linear and the C1
// monotone cubic, against their definitions; validate() names what is wrong.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "skelmorph/morph/error.h"
#include "skelmorph/morph/field.h"

using namespace skelmorph;

using morph::ScalarField;

namespace {

// The message of the InvalidArgument that validate() throws ("" when it accepts the field).
std::string errorOf(const ScalarField& f) {
  try {
    f.validate("twist");
  } catch (const morph::InvalidArgument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ScalarField, ConstantHoldsEverywhere) {
  const ScalarField f = ScalarField::constant(0.75);
  EXPECT_EQ(errorOf(f), "");
  for (double u : {-1.0, 0.0, 0.3, 1.0, 2.0})
    EXPECT_EQ(f(u), 0.75) << u;
  ScalarField smooth = f;
  smooth.interp = ScalarField::Interp::Smooth;
  EXPECT_EQ(smooth(0.5), 0.75);
}

TEST(ScalarField, LinearInterpolatesBetweenPositions) {
  const ScalarField f{{0.2, 0.5, 0.9}, {1.0, -2.0, 4.0}};
  ASSERT_EQ(errorOf(f), "");
  // The end values hold beyond the first and last positions.
  EXPECT_EQ(f(0.0), 1.0);
  EXPECT_EQ(f(0.2), 1.0);
  EXPECT_EQ(f(0.9), 4.0);
  EXPECT_EQ(f(1.0), 4.0);
  EXPECT_EQ(f(0.5), -2.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int k = 0; k < 200; ++k) {
    const double u = 0.2 + 0.7 * unit(rng);
    const std::size_t i = u < 0.5 ? 0 : 1;
    const double s = (u - f.position[i]) / (f.position[i + 1] - f.position[i]);
    EXPECT_NEAR(f(u), (1 - s) * f.value[i] + s * f.value[i + 1], 1e-12) << u;
  }
}

TEST(ScalarField, SmoothIsMonotoneC1AndThroughItsValues) {
  // Increasing data with a steep step and a flat stretch: a plain cubic spline would
  // overshoot here; Fritsch-Carlson must not.
  const ScalarField f{
      {0.0, 0.3, 0.35, 0.7, 1.0}, {0.0, 0.1, 2.0, 2.0, 3.0}, ScalarField::Interp::Smooth};
  ASSERT_EQ(errorOf(f), "");
  for (std::size_t k = 0; k < f.position.size(); ++k)
    EXPECT_NEAR(f(f.position[k]), f.value[k], 1e-12) << k;
  EXPECT_EQ(f(-0.5), 0.0);
  EXPECT_EQ(f(1.5), 3.0);
  const int n = 4000;
  double previous = f(0.0);
  for (int i = 1; i <= n; ++i) {
    const double u = double(i) / n, v = f(u);
    EXPECT_GE(v, previous - 1e-12) << "decreases at u = " << u;
    previous = v;
  }
  // Flat between equal values (no bump between 0.35 and 0.7).
  for (double u = 0.35; u <= 0.7; u += 0.01)
    EXPECT_NEAR(f(u), 2.0, 1e-12) << u;
  // C1: the one-sided slopes agree at every interior position.
  const double h = 1e-7;
  for (std::size_t k = 1; k + 1 < f.position.size(); ++k) {
    const double u = f.position[k];
    const double left = (f(u) - f(u - h)) / h, right = (f(u + h) - f(u)) / h;
    EXPECT_NEAR(left, right, 1e-3 * (1 + std::abs(left))) << "kink at u = " << u;
  }
}

TEST(ScalarField, SmoothStaysWithinNeighbouringValues) {
  // Up and down data: each piece stays between its two end values (local extrema flat).
  const ScalarField f{
      {0.0, 0.25, 0.5, 0.75, 1.0}, {0.0, 1.0, -1.0, 0.5, 0.4}, ScalarField::Interp::Smooth};
  for (std::size_t k = 0; k + 1 < f.position.size(); ++k) {
    const double lo = std::min(f.value[k], f.value[k + 1]),
                 hi = std::max(f.value[k], f.value[k + 1]);
    for (int i = 0; i <= 100; ++i) {
      const double u = f.position[k] + (f.position[k + 1] - f.position[k]) * i / 100.0;
      EXPECT_GE(f(u), lo - 1e-12) << u;
      EXPECT_LE(f(u), hi + 1e-12) << u;
    }
  }
}

TEST(ScalarField, ValidateNamesWhatIsWrong) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(errorOf({{0.0, 1.0}, {1.0}}), "twist: 2 positions but 1 values");
  EXPECT_EQ(errorOf({{0.0, nan}, {1.0, 2.0}}), "twist: entry 1 is not finite");
  EXPECT_EQ(errorOf({{0.0, 1.0}, {1.0, INFINITY}}), "twist: entry 1 is not finite");
  EXPECT_NE(errorOf({{0.0, 1.5}, {1.0, 2.0}}).find("of entry 1 is outside [0, 1]"),
            std::string::npos);
  EXPECT_NE(errorOf({{-0.1, 1.0}, {1.0, 2.0}}).find("of entry 0 is outside [0, 1]"),
            std::string::npos);
  EXPECT_EQ(errorOf({{0.0, 0.5, 0.5}, {1.0, 2.0, 3.0}}),
            "twist: positions must increase strictly (entry 2)");
  EXPECT_EQ(errorOf({{0.6, 0.4}, {1.0, 2.0}}), "twist: positions must increase strictly (entry 1)");
  EXPECT_EQ(errorOf({{0.0, 1.0}, {-5.0, 5.0}}), "");  // values themselves are not limited here
  EXPECT_EQ(errorOf({}), "");                         // empty: the caller decides
}

// sampleIncreasing() walks the positions once for a sorted run of u (masks at every edge and
// joint): the very values operator() gives, bit for bit, positions and ends included.
TEST(ScalarField, SampleIncreasingIsOperatorCallBitwise) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (ScalarField::Interp interp : {ScalarField::Interp::Linear, ScalarField::Interp::Smooth})
    for (int trial = 0; trial < 20; ++trial) {
      ScalarField f;
      f.interp = interp;
      const int count = 1 + trial % 6;
      for (int k = 0; k < count; ++k) {
        f.position.push_back(unit(rng));
        f.value.push_back(4 * unit(rng) - 2);
      }
      std::sort(f.position.begin(), f.position.end());
      std::vector<double> u = f.position;  // the positions themselves, the ends, and between
      u.push_back(0.0);
      u.push_back(1.0);
      for (int i = 0; i < 200; ++i)
        u.push_back(unit(rng));
      std::sort(u.begin(), u.end());
      std::vector<double> got(2 * u.size(), -7.0);
      f.sampleIncreasing(u.data(), u.size(), got.data(), 2);
      for (std::size_t i = 0; i < u.size(); ++i) {
        EXPECT_EQ(got[2 * i], f(u[i])) << "u = " << u[i];
        EXPECT_EQ(got[2 * i + 1], -7.0);  // the stride's gaps untouched
      }
    }
}
