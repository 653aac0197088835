// Reading and writing polylines: `.xyz` text (one "x y z" a line, '#' comments) and
// Wavefront `.obj` ("v" lines joined by "l" polylines).
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include "morph/curve.h"

namespace morph {

/// Reads a polyline, format by extension (.xyz or .obj, case-insensitive). Throws
/// io::InputError when the file cannot be read or is not a regular file, ParseError naming file:line for a malformed
/// line, InvalidCurve for fewer than 2 points or non-finite coordinates.
std::vector<Vec3> readPolyline(const std::string& path);

/// The same from a stream; `name` is used in messages, `obj` picks the format.
std::vector<Vec3> readXyz(std::istream& in, const std::string& name);
std::vector<Vec3> readObj(std::istream& in, const std::string& name);

/// Writes a polyline, format by extension (.xyz or .obj), each coordinate in the shortest
/// form that reads back to the same double. The write is atomic (temporary file in the
/// same folder, then rename); on failure no file is left and io::OutputError names the path.
void writePolyline(const std::string& path, const std::vector<Vec3>& points);

}  // namespace morph
