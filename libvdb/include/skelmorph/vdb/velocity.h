// The velocity grid of a convolution surface, for motion blur: a vec3s grid with the active
// voxels of `density`, each holding the velocity of the nearest point of the skeleton curves
// (world units per second), from the skeleton's own motion, not from differencing meshes.
// The skeleton velocity is a central difference of the timeline at +-half a frame,
//   v_i = (P_i(f + 1/2) - P_i(f - 1/2)) * fps,
// linear along each segment; a voxel takes the velocity of its nearest point on the curves
// (a convolution surface moves with the skeleton point it is closest to, exactly so for a
// rigid or translating tube).
#pragma once

#include <string>
#include <vector>

#include <openvdb/openvdb.h>

#include "skelmorph/io/interrupter.h"
#include "skelmorph/morph/axes.h"
#include "skelmorph/morph/curve.h"

namespace skelmorph::vdb {

/// A skeleton curve and the velocity of each of its points (world units per second).
struct MovingCurve {
  std::vector<morph::Vec3> points;
  std::vector<morph::Vec3> velocity;  ///< one per point
};

/// (after - before) * fps: the velocity of each point from the curve half a frame before and
/// half a frame after (same point counts), world units per second.
std::vector<morph::Vec3> centralDifference(const std::vector<morph::Vec3>& before,
                                           const std::vector<morph::Vec3>& after, double fps);

/// The names of a convolution's own grids (convolve names them; a .vdb holds both).
inline constexpr const char* kSurfaceGridName = "surface";
inline constexpr const char* kDensityGridName = "density";

/// The one rule of a velocity grid's name (scenes' [output] velocity, `convolve --velocity`,
/// the module's velocity=): one or more ASCII letters, digits and '_', other than
/// kSurfaceGridName and kDensityGridName (two grids of one name in a file: readers take the
/// first). Returns "" when `name` follows it, else the message "WHAT is 'NAME'; expected ..."
/// (control characters in NAME written as \xHH).
std::string velocityNameError(const std::string& name, const std::string& what);

/// Throws InvalidOptions with velocityNameError's message unless `name` follows the rule.
void requireVelocityName(const std::string& name, const std::string& what);

struct VelocityOptions {
  std::string name = "velocity";  ///< grid name: Blender's "velocity", Houdini's "vel"
  morph::UpAxis up =
      morph::UpAxis::Z;  ///< the files' axes of the values (writeConvolution sets it)
  int frame = 0;         ///< written as the grid's "frame" metadata
  io::Interrupter* interrupter = nullptr;
};

/// The velocity grid: the active voxels of `density`'s leaves (its band; the inside's tiles
/// are left inactive, zero), its transform, and at each active voxel the velocity of the nearest
/// point of `curves` (segments' velocities linear between their ends). Leaves in parallel (TBB).
/// No curves (nothing moves): a grid of its background, zero, everywhere, with no active voxel
/// and no leaf (readers take zero; a band of zeros took 12 bytes a voxel in the file).
/// Throws InvalidOptions when a curve's velocity count differs from its point count, or when
/// options.name breaks the name rule (requireVelocityName).
openvdb::Vec3SGrid::Ptr velocityGrid(const openvdb::FloatGrid& density,
                                     const std::vector<MovingCurve>& curves,
                                     const VelocityOptions& options = {});

/// A shallow copy of `grid` (the tree shared) whose transform maps into the files' axes.
openvdb::GridBase::Ptr withUpAxis(const openvdb::GridBase::Ptr& grid, morph::UpAxis up);

}  // namespace skelmorph::vdb