#include "arrays.h"

#include <cmath>
#include <memory>

#include "skelmorph/io/error.h"
#include "skelmorph/io/text.h"

namespace skelmorph::python {

namespace {

std::string shapeOf(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t k = 0; k < a.ndim(); ++k)
    s += (k ? ", " : "") + std::to_string(a.shape(k));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// `value` as a float64 array of `columns` columns (any float dtype and strides), refused
// otherwise, with at most `maxRows` rows.
py::array_t<double> floatRows(const py::handle& value, const std::string& what,
                              py::ssize_t columns, std::size_t maxRows, const char* expected) {
  py::array a;
  try {
    a = py::array::ensure(value);
  } catch (const py::error_already_set&) {
  }
  if (!a) throw io::InputError(what + ": expected " + expected + ", got a " +
                               std::string(py::str(value.get_type().attr("__name__"))));
  if (a.dtype().kind() != 'f')
    throw io::InputError(what + ": expected " + expected + ", got dtype " +
                         std::string(py::str(a.dtype())) +
                         " (pass numpy.asarray(x, dtype=float) for integers)");
  if (a.ndim() != 2 || a.shape(1) != columns)
    throw io::InputError(what + ": expected " + expected + ", got shape " + shapeOf(a));
  if (static_cast<std::size_t>(a.shape(0)) > maxRows)
    throw io::InputError(what + ": " + std::to_string(a.shape(0)) + " rows; at most " +
                         std::to_string(maxRows) + " are accepted");
  // float64 of any strides is read in place; other float dtypes are converted (bounded above).
  return py::array_t<double>::ensure(a);
}

}  // namespace

std::vector<morph::Vec3> pointsArg(const py::handle& array, const std::string& what,
                                   std::size_t maxPoints) {
  const py::array_t<double> a = floatRows(array, what, 3, maxPoints, "an (n, 3) float array");
  const auto r = a.unchecked<2>();
  std::vector<morph::Vec3> points(static_cast<std::size_t>(r.shape(0)));
  for (py::ssize_t i = 0; i < r.shape(0); ++i) {
    points[i] = morph::Vec3(r(i, 0), r(i, 1), r(i, 2));
    if (!points[i].allFinite())
      throw io::InputError(what + ": point " + std::to_string(i) + " (" + io::number(r(i, 0)) +
                           ", " + io::number(r(i, 1)) + ", " + io::number(r(i, 2)) +
                           ") is not finite");
  }
  return points;
}

morph::ScalarField fieldArg(const py::handle& value, const std::string& what, bool positive,
                            morph::ScalarField::Interp interp) {
  morph::ScalarField f;
  f.interp = interp;
  if (py::isinstance<py::float_>(value) || py::isinstance<py::int_>(value)) {
    f = morph::ScalarField::constant(value.cast<double>());
  } else {
    const py::array_t<double> a =
        floatRows(value, what, 2, 1 << 20, "a number or a (k, 2) float array of (u, value)");
    const auto r = a.unchecked<2>();
    for (py::ssize_t i = 0; i < r.shape(0); ++i) {
      f.position.push_back(r(i, 0));
      f.value.push_back(r(i, 1));
    }
    if (f.value.empty()) throw io::InputError(what + ": a field needs at least one (u, value) row");
  }
  for (std::size_t i = 0; i < f.value.size(); ++i)
    if (!std::isfinite(f.value[i]) || (positive && !(f.value[i] > 0)))
      throw io::InputError(what + ": value " + io::number(f.value[i]) + " must be " +
                           (positive ? "a number > 0" : "finite"));
  f.validate(what.c_str());
  return f;
}

py::array pointsArray(std::vector<morph::Vec3>&& points) {
  if (points.empty()) return py::array_t<double>(std::vector<py::ssize_t>{0, 3});
  auto* owned = new std::vector<morph::Vec3>(std::move(points));
  py::capsule owner(owned, [](void* p) { delete static_cast<std::vector<morph::Vec3>*>(p); });
  static_assert(sizeof(morph::Vec3) == 3 * sizeof(double), "Vec3 is three packed doubles");
  return py::array(py::dtype::of<double>(), {owned->size(), std::size_t(3)},
                   {sizeof(morph::Vec3), sizeof(double)}, owned->data()->data(), owner);
}

py::array framesArray(const std::vector<morph::Quat>& frames) {
  py::array_t<double> out({frames.size(), std::size_t(3), std::size_t(3)});
  auto w = out.mutable_unchecked<3>();
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const Eigen::Matrix3d R = frames[i].toRotationMatrix();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        w(i, r, c) = R(r, c);
  }
  return out;
}

}  // namespace skelmorph::python
