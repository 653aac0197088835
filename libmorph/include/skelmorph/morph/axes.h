// The up axis of written files. skelmorph computes in Z-up world coordinates (scenes, keys,
// previews); files for Y-up tools (Houdini, Maya, Blender's OBJ defaults) are written with
// every position, normal and velocity turned by the same rotation, -90 degrees about x.
#pragma once

#include <Eigen/Geometry>

#include "skelmorph/io/names.h"
#include "skelmorph/morph/curve.h"

namespace skelmorph::morph {

enum class UpAxis {
  Z,  ///< as computed: z up, y forward
  Y,  ///< (x, y, z) -> (x, z, -y): y up, z towards the viewer
};

inline constexpr io::NameTable<UpAxis, 2> kUpAxisNames{{{UpAxis::Z, "z"}, {UpAxis::Y, "y"}}};

/// The rotation from skelmorph's Z-up world to the files' axes (identity for Z), rows are the
/// file's x, y, z axes in world coordinates.
inline Eigen::Matrix3d upAxisRotation(UpAxis up) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
  if (up == UpAxis::Y) A << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  return A;
}

/// A point or a vector (a velocity, a normal: the rotation keeps lengths) in the files' axes.
inline Vec3 toUpAxis(const Vec3& p, UpAxis up) {
  return up == UpAxis::Z ? p : Vec3(p.x(), p.z(), -p.y());
}

/// Every point of a polyline in the files' axes.
inline std::vector<Vec3> toUpAxis(std::vector<Vec3> points, UpAxis up) {
  if (up != UpAxis::Z)
    for (Vec3& p : points)
      p = toUpAxis(p, up);
  return points;
}

}  // namespace skelmorph::morph