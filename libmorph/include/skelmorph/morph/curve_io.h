// Reading and writing polylines: `.xyz` text (one "x y z" a line, '#' comments) and
// Wavefront `.obj`: "v" lines joined by "l" polylines (one long line or one per edge), or a
// free-form curve ("cstype [rat] bspline|bezier", "deg", "curv", "parm u", "end", as DCC
// exporters write NURBS and Bezier curves) evaluated into a polyline; "o" picks an object.
#pragma once

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "skelmorph/morph/axes.h"
#include "skelmorph/morph/curve.h"

namespace skelmorph::morph {

/// How near its first point the last point of a curve read from a file or a scene may lie
/// and still close the loop, relative to the diagonal of the curve's bounding box: a ring
/// computed in floating point (numpy's last point (1, -2.4e-16, 0)) is a closed curve.
inline constexpr double kClosureTolerance = 1e-9;

/// A curve of at least 4 points whose last point is within kClosureTolerance (relative) of
/// its first, but not equal to it, gets its last point set to the first, so that it reads
/// as the closed loop it was meant to be (morph::isClosed). Returns true when it moved it.
/// The curve readers and the scene's `points =` keys apply it.
bool snapClosure(std::vector<Vec3>& points);

/// Reads a polyline, format by extension (.xyz or .obj, case-insensitive). Throws
/// io::InputError when the file cannot be read or is not a regular file, ParseError naming
/// file:line for a malformed line, InvalidCurve for fewer than 2 points or non-finite coordinates.
/// `object` names an OBJ object ("o NAME"); "" the unnamed one (the lines before the first
/// 'o', or an 'o' without a name: the one of them that holds a curve; refused, naming the
/// file, when none does; a file without 'o' lines is all one unnamed object); none given:
/// the file's only object with a curve (a file with several is refused, naming them). A
/// closed OBJ polyline (its 'l' edges form one loop) comes back with its first point repeated
/// at the end (morph::isClosed); an edge given twice or joining a vertex to itself is refused
/// with its line. A UTF-8 byte order mark at the start is skipped. A last point within
/// round-off of the first closes the curve (snapClosure), in .xyz and .obj alike.
std::vector<Vec3> readPolyline(const std::string& path,
                               const std::optional<std::string>& object = std::nullopt);

/// The same from a stream; `name` is used in messages, `obj` picks the format.
std::vector<Vec3> readXyz(std::istream& in, const std::string& name);
/// Free-form curves are evaluated at 16 parameter values per non-empty knot span (B-spline,
/// de Boor, weights from "v x y z w" when rational) or per segment (Bezier, de Casteljau),
/// span ends included and repeated points dropped. Surfaces (`surf` ... `end`, with their
/// `parm`, `trim`, `hole`, `scrv`, `sp`), trimming curves (`curv2` ... `end`) and `con` are
/// stepped over like faces: they are not curves, and never block reading another object.
/// Other unsupported statements (`bmat`, `step`, other curve types) throw ParseError naming
/// the line, never a silent misreading.
std::vector<Vec3> readObj(std::istream& in, const std::string& name,
                          const std::optional<std::string>& object = std::nullopt);

/// Writes a polyline, format by extension (.xyz or .obj), each coordinate in the shortest
/// form that reads back to the same double. The write is atomic (temporary file in the
/// same folder, then rename); on failure no file is left and io::OutputError names the path.
/// A closed curve (isClosed) is written to OBJ as a loop: its vertices once, the last 'l'
/// edge back to vertex 1; to .xyz with its first point repeated, as it is read. The points
/// are written in the files' axes `up` (axes.h): the writers are where the axis is applied.
void writePolyline(const std::string& path, const std::vector<Vec3>& points, UpAxis up = UpAxis::Z);

}  // namespace skelmorph::morph