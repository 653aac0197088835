// What every binding file shares: the C++ object of a Python `self` refused when it was never
// initialised, a second __init__ refused, a name from a library's name table, a number in a
// message. Used by bind_blend.cpp, bind_mesh.cpp, bind_scene.cpp and the others.
#pragma once

#include <cmath>
#include <cstdlib>
#include <string>
#include <typeinfo>

#include <pybind11/pybind11.h>

#include "arrays.h"
#include "skelmorph/io/error.h"
#include "skelmorph/io/names.h"
#include "skelmorph/io/text.h"

namespace skelmorph::python {

namespace py = pybind11;

using io::exact;  // numbers in messages: the fewest digits that read back (io/text.h)

// The C++ object of `self`, an instance of T; TypeError when it is none (an instance made
// by T.__new__ without __init__ holds no T: its memory is whatever it was) or not a T.
template <class T>
T& initialised(const py::handle& self, const char* name) {
  static const py::detail::type_info* info = py::detail::get_type_info(typeid(T));
  if (!info || !PyObject_TypeCheck(self.ptr(), info->type))
    throw py::type_error(std::string("expected a skelmorph.") + name + ", got " + typeName(self));
  const py::detail::value_and_holder vh =
      reinterpret_cast<py::detail::instance*>(self.ptr())->get_value_and_holder(info, false);
  if (!vh || !vh.holder_constructed())
    throw py::type_error(std::string("this skelmorph.") + name +
                         " was never initialised (made by __new__ without __init__); make "
                         "one with skelmorph's functions or its constructor");
  return *vh.value_ptr<T>();
}

// A method f(const T&, args...) bound so that it refuses an uninitialised self (initialised).
template <class T, class R, class... A>
auto method(R (*f)(const T&, A...), const char* name) {
  return [f, name](py::handle self, A... a) -> R {
    return f(initialised<T>(self, name), std::forward<A>(a)...);
  };
}

// A read-only property `get(const T&)` that refuses an uninitialised self.
template <class T, class F>
auto guarded(F get, const char* name) {
  return [get, name](py::handle self) { return get(initialised<T>(self, name)); };
}

// pybind11 ignores a second __init__ of an instance already made (its dispatcher returns
// None: the object stays what the first made it): refuse it instead.
template <class T>
void refuseSecondInit(py::class_<T>& cls, const char* name) {
  py::object init = cls.attr("__init__");
  // Its docstring: the constructor's (signature first, as help() and the stubs' test read it).
  const std::string doc = py::str(init.attr("__doc__"));
  cls.attr("__init__") = py::cpp_function(
      [init, name](py::handle self, py::args args, py::kwargs kwargs) {
        static const py::detail::type_info* info = py::detail::get_type_info(typeid(T));
        if (PyObject_TypeCheck(self.ptr(), info->type) &&
            reinterpret_cast<py::detail::instance*>(self.ptr())
                ->get_value_and_holder(info, false)
                .holder_constructed())
          throw py::type_error(std::string(name) +
                               ".__init__: this one is already made; make a new " + name);
        init(self, *args, **kwargs);
      },
      // Not named __init__: pybind11 would take it for a constructor and ignore it likewise.
      py::name("init"), py::is_method(cls), py::doc(doc.c_str()));
}

// The value named `name` in `table`, or io::InputError listing the names.
template <class E, std::size_t N>
E choiceArg(const io::NameTable<E, N>& table, const std::string& name, const char* what) {
  if (const auto v = io::valueOf(table, name)) return *v;
  std::string names;
  for (std::size_t k = 0; k < N; ++k)
    names += std::string(k ? (k + 1 == N ? " or " : ", ") : "") + "'" + table[k].name + "'";
  throw io::InputError(std::string(what) + " must be " + names + ", got '" + name + "'");
}

}  // namespace skelmorph::python
