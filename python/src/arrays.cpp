#include "arrays.h"

#include <cmath>
#include <memory>

#include "skelmorph/io/error.h"
#include "skelmorph/io/input.h"
#include "skelmorph/io/text.h"
#include "skelmorph/morph/curve_io.h"

namespace skelmorph::python {

namespace {

std::string shapeOf(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t k = 0; k < a.ndim(); ++k)
    s += (k ? ", " : "") + std::to_string(a.shape(k));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

bool isReal(char kind) {
  return kind == 'b' || kind == 'i' || kind == 'u' || kind == 'f';
}

// What `value` is, for "expected ..., got WHAT": its dtype when it is an array or numpy made
// one of a numeric kind, else its Python type; the hint for integers only where it applies.
std::string gotOf(const py::handle& value, const py::array& a, bool floatsOnly) {
  const char kind = a ? a.dtype().kind() : 'O';
  const bool sequence =
      PySequence_Check(value.ptr()) && !PyUnicode_Check(value.ptr()) && !PyBytes_Check(value.ptr());
  const bool array = py::isinstance<py::array>(value) || (sequence && a && isReal(kind));
  std::string got = array ? "dtype " + std::string(py::str(a.dtype())) : typeName(value);
  if (floatsOnly && array && (kind == 'b' || kind == 'i' || kind == 'u'))
    got += " (pass numpy.asarray(x, dtype=float) for integers)";
  return got;
}

// `value` as a float64 array of `columns` columns (any float dtype and strides), refused
// otherwise, with at most `maxRows` rows.
py::array_t<double> floatRows(const py::handle& value, const std::string& what, py::ssize_t columns,
                              std::size_t maxRows, const char* expected) {
  const py::array a = arrayOf(value);
  if (!a || a.dtype().kind() != 'f')
    throw io::InputError(what + ": expected " + expected + ", got " + gotOf(value, a, true));
  if (a.ndim() != 2 || a.shape(1) != columns)
    throw io::InputError(what + ": expected " + expected + ", got shape " + shapeOf(a));
  if (static_cast<std::size_t>(a.shape(0)) > maxRows)
    throw io::InputError(what + ": " + std::to_string(a.shape(0)) + " rows; at most " +
                         std::to_string(maxRows) + " are accepted");
  // float64 of any strides is read in place; other float dtypes are converted (bounded above).
  return py::array_t<double>::ensure(a);
}

}  // namespace

// A null array (py::array() is an empty one).
py::array noArray() {
  return py::reinterpret_steal<py::array>(py::handle());
}

py::array arrayOf(const py::handle& value) {
  py::array a = noArray();
  try {
    a = py::array::ensure(value);
  } catch (const py::error_already_set&) {
  }
  PyErr_Clear();
  return a;
}

std::string typeName(const py::handle& value) {
  const std::string type = py::str(py::type::handle_of(value).attr("__name__"));
  return (std::string("aeiouAEIOU").find(type[0]) == std::string::npos ? "a " : "an ") + type;
}

std::optional<double> numberOf(const py::handle& value) {
  PyObject* o = value.ptr();
  if (PyFloat_Check(o)) return PyFloat_AS_DOUBLE(o);
  if (PyLong_Check(o)) {
    const double v = PyLong_AsDouble(o);
    if (v == -1.0 && PyErr_Occurred()) {  // beyond a double: an overflow
      PyErr_Clear();
      return std::copysign(HUGE_VAL,
                           py::reinterpret_borrow<py::int_>(value) < py::int_(0) ? -1 : 1);
    }
    return v;
  }
  if (PyUnicode_Check(o) || PyBytes_Check(o) ||
      (PySequence_Check(o) && !py::isinstance<py::array>(value)))
    return std::nullopt;  // numpy would read "0.5" and [0.5] as numbers
  const py::array a = arrayOf(value);
  if (!a || a.ndim() != 0 || !isReal(a.dtype().kind())) return std::nullopt;
  const auto d = py::array_t<double, py::array::forcecast>::ensure(a);
  if (!d) return std::nullopt;
  return *d.data();
}

double numberArg(const py::handle& value, const std::string& what, const std::string& expected) {
  if (const std::optional<double> v = numberOf(value)) return *v;
  throw io::InputError(what + ": expected " + expected + ", got " +
                       gotOf(value, arrayOf(value), false));
}

long long integerArg(const py::handle& value, const std::string& what, long long lo, long long hi) {
  py::object v;
  if (PyLong_Check(value.ptr())) {
    v = py::reinterpret_borrow<py::object>(value);
  } else if (!PyUnicode_Check(value.ptr()) && !PyBytes_Check(value.ptr()) &&
             !PyFloat_Check(value.ptr())) {
    const py::array a = arrayOf(value);
    if (a && a.ndim() == 0 &&
        (a.dtype().kind() == 'i' || a.dtype().kind() == 'u' || a.dtype().kind() == 'b'))
      v = a.attr("item")();  // a Python int
  }
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (!v)
    throw io::InputError(what + ": expected an integer in " + range + ", got " +
                         gotOf(value, arrayOf(value), false));
  int overflow = 0;
  const long long n = PyLong_AsLongLongAndOverflow(v.ptr(), &overflow);
  if (n == -1 && PyErr_Occurred()) PyErr_Clear(), overflow = 1;
  if (overflow || n < lo || n > hi)
    throw io::InputError(what + ": " + std::string(py::str(v)) + " is not in " + range);
  return n;
}

py::sequence sequenceArg(const py::handle& value, const std::string& what,
                         const std::string& expected) {
  PyObject* o = value.ptr();
  const bool zeroD =
      py::isinstance<py::array>(value) && py::reinterpret_borrow<py::array>(value).ndim() == 0;
  if (!PySequence_Check(o) || PyUnicode_Check(o) || PyBytes_Check(o) || zeroD)
    throw io::InputError(what + ": expected " + expected + ", got " + typeName(value));
  return py::reinterpret_borrow<py::sequence>(value);
}

py::array_t<double> realArray(const py::handle& value, const std::string& what,
                              const std::string& expected, int ndim) {
  const py::array a =
      PyUnicode_Check(value.ptr()) || PyBytes_Check(value.ptr()) ? noArray() : arrayOf(value);
  if (!a || !isReal(a.dtype().kind()))
    throw io::InputError(what + ": expected " + expected + ", got " + gotOf(value, a, false));
  if (a.ndim() != ndim)
    throw io::InputError(what + ": expected " + expected + ", got shape " + shapeOf(a));
  return py::array_t<double, py::array::forcecast>::ensure(a);
}

std::vector<double> numbersArg(const py::handle& value, const std::string& what,
                               const std::string& expected) {
  const auto d = realArray(value, what, expected, 1);
  const auto r = d.unchecked<1>();
  std::vector<double> out(static_cast<std::size_t>(r.shape(0)));
  for (py::ssize_t i = 0; i < r.shape(0); ++i)
    out[i] = r(i);
  return out;
}

const std::string& pathArg(const std::string& path, const std::string& what) {
  io::requireNoNulByte(path, what);
  return path;
}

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
  morph::snapClosure(points);  // the curve readers' rule: a ring in floating point is a loop
  return points;
}

morph::ScalarField fieldArg(const py::handle& value, const std::string& what, bool positive,
                            morph::ScalarField::Interp interp) {
  morph::ScalarField f;
  f.interp = interp;
  if (const std::optional<double> v = numberOf(value)) {
    f = morph::ScalarField::constant(*v);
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
