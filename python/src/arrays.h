// numpy arrays in and out of the module: what the bindings accept (any float dtype, C or
// Fortran order, (n, 3)), refused with messages naming the argument before anything large is
// allocated, and results handed to numpy without copies (the vectors are moved into the
// array's owner).
#pragma once

#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "skelmorph/morph/curve.h"
#include "skelmorph/morph/field.h"

namespace skelmorph::python {

namespace py = pybind11;

/// An (n, 3) array of a float dtype (float16 to longdouble, any strides) as points: refused
/// (io::InputError naming `what`) when it is not an array of that shape and kind, has more
/// than `maxPoints` rows (checked before converting), or holds a value that is not finite.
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
