// Generators of sampled curves: the paper's examples and the shared test shapes.
#pragma once

#include <vector>

#include "skelmorph/morph/curve.h"

namespace skelmorph::morph {

/// Points of a generated key curve when a scene does not say (`samples` of line, arc, ...).
inline constexpr int kGeneratorSamples = 40;

/// `count` points evenly spaced on the segment from a to b (world units).
std::vector<Vec3> lineCurve(const Vec3& a, const Vec3& b, int count);
/// Planar circular arc of `radius` in the xy plane, from angle 0 to `angle` radians.
std::vector<Vec3> arcCurve(double radius, double angle, int count);
/// Helix about z: radius, pitch (rise per turn), number of turns.
std::vector<Vec3> helixCurve(double radius, double pitch, double turns, int count);
/// Conical spiral about z: radius shrinking from r0 to r1 over `turns`, rising `height`.
std::vector<Vec3> spiralCurve(double r0, double r1, double height, double turns, int count);

/// Closed curves: `count` distinct points and the first repeated at the end (isClosed).
/// A circle of `radius` in the xy plane, from +x counter-clockwise.
std::vector<Vec3> ringCurve(double radius, int count);
/// The trefoil knot (sin u + 2 sin 2u, cos u - 2 cos 2u, -sin 3u) scaled to reach `radius`.
std::vector<Vec3> trefoilCurve(double radius, int count);
/// A figure-eight (lemniscate of Gerono) of half-width `radius` in xy, lifted by
/// `lift` cos u in z so that its two passes through the middle are 2 lift apart.
std::vector<Vec3> figureEightCurve(double radius, double lift, int count);

}  // namespace skelmorph::morph