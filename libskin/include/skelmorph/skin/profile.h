// Closed 2D cross-sections swept along a skeleton curve by skin::buildTube.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "skelmorph/io/names.h"

namespace skelmorph::skin {

using Vec2 = Eigen::Vector2d;

/// The profiles a scene or the command line names.
enum class ProfileShape {
  Circle,  ///< Profile::circle(sides)
  Square,  ///< Profile::square(), the paper's figures
};
inline constexpr io::NameTable<ProfileShape, 2> kProfileShapeNames{
    {{ProfileShape::Circle, "circle"}, {ProfileShape::Square, "square"}}};

/// The most points a profile may have: polygons, files and `--sides` (the simplicity check
/// and the cap's ear clipping are near-linear in practice, but a tube of more sides than
/// this is past any use).
inline constexpr int kMaxProfilePoints = 100'000;

/// The sides of the default circle profile (TubeOptions' profile, `--sides`, a scene's and
/// the module's `sides`).
inline constexpr int kDefaultSides = 16;

/// A simple closed polygon in the (y, z) plane of a frame, counter-clockwise seen from the
/// tangent (+x), at unit scale: the tube radius multiplies it. The polygon is not repeated
/// at its end (the last point joins the first).
class Profile {
 public:
  /// A regular polygon with `sides` >= 3 vertices on the unit circle, the first on +y.
  static Profile circle(int sides);
  /// The square of the paper's figures: corners (+-1, +-1) / sqrt(2), on the unit circle,
  /// sides along the frame axes.
  static Profile square();
  /// The named shape; `sides` is used by the circle only.
  static Profile named(ProfileShape shape, int sides);
  /// Any simple polygon, in either orientation (made counter-clockwise), turned by
  /// `rotation` radians about the tangent. Throws InvalidProfile for fewer than 3 or more
  /// than kMaxProfilePoints points, non-finite or repeated points, zero area or crossing
  /// edges (found through a uniform grid of the edges, not by testing all pairs).
  static Profile polygon(std::vector<Vec2> points, double rotation = 0.0);
  /// Reads "y z" lines ('#' comments, an optional UTF-8 byte order mark) from a text file;
  /// errors name file:line, and a file of more than kMaxProfilePoints points is refused at
  /// the line that crosses the limit.
  static Profile fromFile(const std::string& path, double rotation = 0.0);

  const std::vector<Vec2>& points() const { return points_; }
  int size() const { return static_cast<int>(points_.size()); }
  /// Outward unit normal at each vertex (the average of its two edges' normals).
  const std::vector<Vec2>& normals() const { return normals_; }
  /// Cumulative perimeter at each vertex, normalised to [0, 1); the seam is at vertex 0.
  const std::vector<double>& perimeterFraction() const { return u_; }
  double perimeter() const { return perimeter_; }
  /// Largest distance of a vertex from the frame's origin (unit scale).
  double extent() const { return extent_; }
  /// Area enclosed (unit scale, > 0).
  double area() const { return area_; }
  /// True when every vertex sees the origin: a centre fan triangulates the cap.
  bool starShapedAboutOrigin() const { return star_; }

 private:
  explicit Profile(std::vector<Vec2> points);
  std::vector<Vec2> points_, normals_;
  std::vector<double> u_;
  double perimeter_ = 0, extent_ = 0, area_ = 0;
  bool star_ = false;
};

/// A tube's cross-section as the command line (`--profile`, `--sides`, `--rotation`), the
/// Python module (`profile=`, `sides=`) and a scene's [[tube]] (`profile`, `sides`,
/// `rotation`) name it; resolveProfile makes it a Profile, the one rule for all three.
struct ProfileChoice {
  /// "circle" or "square" (kProfileShapeNames); any other name is a profile file's path
  /// (Profile::fromFile). Unused when `polygon` is given.
  std::string name{io::nameOf(kProfileShapeNames, ProfileShape::Circle)};
  /// A polygon's (y, z) points (unit scale), when given: used instead of `name`.
  std::optional<std::vector<Vec2>> polygon;
  int sides = kDefaultSides;  ///< the circle's sides, in [3, kMaxProfilePoints]
  double rotation = 0.0;      ///< radians about the tangent, counter-clockwise seen from +x
};

/// The profile `choice` names, turned by its rotation: Profile::polygon(polygon, rotation)
/// for a polygon; the named shape (a circle of `sides`, the square, made a polygon when
/// turned); else Profile::fromFile(name, rotation). Throws InvalidOptions "sides must be in
/// [3, 100000], got N" (checked first, whatever the profile), InvalidProfile for a polygon or
/// file that is no simple polygon, io::InputError for a file that cannot be read.
Profile resolveProfile(const ProfileChoice& choice);

/// Triangulates a simple counter-clockwise polygon by ear clipping: size() - 2 triangles of
/// vertex indices, each counter-clockwise.
std::vector<std::array<int, 3>> triangulatePolygon(const std::vector<Vec2>& points);

}  // namespace skelmorph::skin