// The run's file names and files for importers (python/src/bind_files.cpp): skelmorph.frame_path,
// is_closed, scene_files, read_point_cache, write_point_cache, read_curve, write_curve,
// read_mesh and option_names.
#pragma once

#include <pybind11/pybind11.h>

namespace skelmorph::python {

/// Adds those functions to the module.
void bindFiles(pybind11::module_& m);

}  // namespace skelmorph::python
