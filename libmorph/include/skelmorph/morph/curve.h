// Discrete skeleton curves: a polyline P_0..P_n with one frame on each edge.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace skelmorph::morph {

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;

/// A polyline with n + 1 points and n edges e_i = P_{i+1} - P_i. frames[i] is the
/// rotation R_i of edge i (world units; R_i's first column is the unit edge vector T_i).
/// frames may be empty for a bare polyline read from a file.
struct Curve {
  std::vector<Vec3> points;
  std::vector<Quat> frames;
};

/// The largest curve accepted, in points: files, resampling, scenes and the library refuse
/// more. A blend of two keys this size peaks at about 4.4 GiB (docs/reliability.md).
inline constexpr int kMaxCurvePoints = 10'000'000;

/// Throws InvalidCurve unless there are at least 2 and at most kMaxCurvePoints points, all
/// coordinates are finite and no edge is shorter than relTol times the curve's bounding-box
/// diagonal. The message names the offending point index (0-based); `what` prefixes it.
void validatePolyline(const std::vector<Vec3>& points, const char* what = "curve",
                      double relTol = 1e-12);

/// A closed loop: at least 3 distinct points and the last point equal to the first (how
/// files and scenes spell a closed curve: the first point repeated at the end).
inline bool isClosed(const std::vector<Vec3>& points) {
  return points.size() >= 4 && points.front() == points.back();
}

/// Sum of the edge lengths (world units).
double polylineLength(const std::vector<Vec3>& points);

/// Edge lengths |e_i|, i = 0..n-1.
std::vector<double> edgeLengths(const std::vector<Vec3>& points);

/// Turning angles alpha_i = angle(e_i, e_{i+1}) in radians, i = 0..n-2.
std::vector<double> turningAngles(const std::vector<Vec3>& points);

/// Signed dihedral angles between the planes (e_i, e_{i+1}) and (e_{i+1}, e_{i+2}), radians,
/// i = 0..n-3; 0 where a plane is undefined (collinear edges).
std::vector<double> dihedralAngles(const std::vector<Vec3>& points);

/// The point at normalised arc length u (clamped to [0, 1]) of a curve with frames, and the
/// frame R_i of the edge that holds it: where a child skeleton attaches to its parent.
void frameAt(const Curve& curve, double u, Vec3& point, Quat& frame);

}  // namespace skelmorph::morph