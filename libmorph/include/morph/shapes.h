// Generators of sampled curves: the paper's examples and the shared test shapes.
#pragma once

#include <vector>

#include "morph/curve.h"

namespace morph {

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

}  // namespace morph
