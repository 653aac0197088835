// The Python module skelmorph._skelmorph: blends, tubes, convolution surfaces and scenes on
// numpy arrays. The package's __init__.py re-exports it; docs/python.md is the reference.
// Arrays in: any float dtype, any strides, (n, 3) (python/src/arrays.h). Arrays out: float64
// points, int32 faces, float32 normals and UVs, owned by the array or by the Mesh they view.
// One file of bindings a library (bind_*.cpp); this one joins them, and maps the libraries'
// exceptions to Python's.
#include <pybind11/pybind11.h>

#include <exception>

#include "bind_axial.h"
#include "bind_blend.h"
#include "bind_convolve.h"
#include "bind_files.h"
#include "bind_live.h"
#include "bind_mesh.h"
#include "bind_scene.h"
#include "skelmorph/io/error.h"
#include "skelmorph/io/heap.h"

namespace py = pybind11;

namespace skelmorph::python {
namespace {

// InputError (a ValueError), OutputError (an OSError), Interrupted (KeyboardInterrupt).
void registerErrors(py::module_& m) {
  static py::exception<io::InputError> inputError(m, "InputError", PyExc_ValueError);
  static py::exception<io::OutputError> outputError(m, "OutputError", PyExc_OSError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const io::Interrupted& e) {
      PyErr_SetString(PyExc_KeyboardInterrupt, e.what());
    } catch (const io::InputError& e) {
      inputError(e.what());
    } catch (const io::OutputError& e) {
      outputError(e.what());
    }
  });
}

}  // namespace
}  // namespace skelmorph::python

PYBIND11_MODULE(_skelmorph, m) {
  using namespace skelmorph::python;
  m.doc() = "skelmorph's C++ core; use the skelmorph package.";
  // glibc's heap as the command line sets it (docs/python.md, "Memory"): a frame's arrays of
  // megabytes reused from the heap, not mapped and faulted in afresh by every call.
  skelmorph::io::tuneHeap();
  m.attr("_heap_pad_bytes") = skelmorph::io::heapPadBytes();
  registerErrors(m);
  bindBlend(m);
  bindMesh(m);  // before the functions and classes that return a Mesh
  bindLive(m);
  bindConvolve(m);
  bindScene(m);
  bindFiles(m);
  bindAxial(m);
}
