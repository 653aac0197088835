// The run's file names for importers (python/src/bind_files.cpp): skelmorph.frame_path,
// skelmorph.is_closed and skelmorph.scene_files.
#pragma once

#include <pybind11/pybind11.h>

namespace skelmorph::python {

/// Adds frame_path, is_closed and scene_files to the module.
void bindFiles(pybind11::module_& m);

}  // namespace skelmorph::python
