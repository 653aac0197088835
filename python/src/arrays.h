// numpy arrays in and out of the module: what the bindings accept (any float dtype, C or
// Fortran order, (n, 3)), refused with messages naming the argument before anything large is
// allocated, and results handed to numpy without copies (the vectors are moved into the
// array's owner).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "skelmorph/morph/curve.h"
#include "skelmorph/morph/field.h"

namespace skelmorph::python {

namespace py = pybind11;

/// The Python type of `value` with its article ("a str", "an int", "a NoneType"), for messages.
std::string typeName(const py::handle& value);

/// A null array (py::array() is an empty one, not null).
py::array noArray();

/// numpy's reading of `value` as an array, or a null array when numpy cannot make one (a ragged
/// list; the error numpy raised is cleared).
py::array arrayOf(const py::handle& value);

/// `value` as a real number: a Python int or float, or a numpy scalar or 0-d array of a bool,
/// integer or float dtype (np.float32(0.5), np.int64(0), np.array(0.5)); std::nullopt for
/// anything else (str, complex, None, a sequence). An int too large for a double is +-inf.
std::optional<double> numberOf(const py::handle& value);

/// numberOf(value), or io::InputError "WHAT: expected EXPECTED, got a TYPE".
double numberArg(const py::handle& value, const std::string& what,
                 const std::string& expected = "a number");

/// An integer in [lo, hi]: a Python int or a numpy integer scalar or 0-d array; io::InputError
/// naming `what` for anything else (a float, a str, None) or a value out of that range.
long long integerArg(const py::handle& value, const std::string& what, long long lo, long long hi);

/// A 1-D array (or sequence) of real numbers (bool, integer or float dtypes), copied: what is
/// read later with the GIL released cannot be changed by another thread meanwhile.
/// io::InputError "WHAT: expected EXPECTED, got ..." for anything else.
std::vector<double> numbersArg(const py::handle& value, const std::string& what,
                               const std::string& expected);

/// `value` as a sequence (a list, a tuple, a 1-D or larger array), refused (io::InputError
/// "WHAT: expected EXPECTED, got a TYPE") when it is none, a str or bytes.
py::sequence sequenceArg(const py::handle& value, const std::string& what,
                         const std::string& expected);

/// `value` as a float64 array of `ndim` dimensions from an array or sequence of real numbers
/// (bool, integer or float dtypes; float64 is not copied), else io::InputError naming `what`.
py::array_t<double> realArray(const py::handle& value, const std::string& what,
                              const std::string& expected, int ndim);

/// `path`, refused (io::InputError "WHAT: embedded null byte ...", a ValueError as from
/// Python's open()) when it holds a NUL byte, which the system would cut it at.
const std::string& pathArg(const std::string& path, const std::string& what);

/// An (n, 3) array of a float dtype (float16 to longdouble, any strides) as points: refused
/// (io::InputError naming `what`) when it is not an array of that shape and kind, has more
/// than `maxPoints` rows (checked before converting), or holds a value that is not finite.
/// The points are copied (with the GIL held). A last point within round-off of the first is
/// set to it (morph::snapClosure, the command line's curve readers' rule), so that a ring
/// computed in floating point is the same loop here as in a file.
std::vector<morph::Vec3> pointsArg(const py::handle& array, const std::string& what,
                                   std::size_t maxPoints = morph::kMaxCurvePoints);

/// A number, or a (k, 2) float array of (normalised arc length u, value) rows, as a field
/// (validated: positions strictly increasing in [0, 1], values finite; `positive` asks
/// values > 0).
morph::ScalarField fieldArg(const py::handle& value, const std::string& what, bool positive,
                            morph::ScalarField::Interp interp);

/// `points` as an (n, 3) float64 array that owns them (no copy).
py::array pointsArray(std::vector<morph::Vec3>&& points);

/// `frames` as an (n, 3, 3) float64 array of rotation matrices (columns T, N, B).
py::array framesArray(const std::vector<morph::Quat>& frames);

/// A read-only view of `count` rows of `columns` values of type T at `data`, kept alive by
/// `owner`.
template <class T>
py::array viewOf(const T* data, std::size_t count, std::size_t columns, std::size_t rowBytes,
                 const py::handle& owner) {
  py::array a(py::dtype::of<T>(), {count, columns}, {rowBytes, sizeof(T)}, data, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

}  // namespace skelmorph::python
