// Preview renders of a frame's skins: ray casting of OpenVDB level sets
// (tools::LevelSetRayIntersector) and of triangle meshes (a bounding volume hierarchy),
// shaded with a key and a fill light, written as OpenEXR and PNG.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include <openvdb/openvdb.h>

#include "skelmorph/io/interrupter.h"
#include "skelmorph/preview/error.h"
#include "skelmorph/skin/mesh.h"

namespace skelmorph::preview {

using skin::Mesh;
using skin::Vec3;

struct Camera {
  Vec3 position{6, -8, 5};  ///< world units
  Vec3 target{0, 0, 0};     ///< looked-at point
  Vec3 up{0, 0, 1};         ///< world up
  double fov = 35;          ///< vertical field of view, degrees (perspective)
  bool orthographic = false;
  double height = 4;  ///< orthographic view height, world units
};

/// A camera that frames a bounding box (min, max corners, world units) from a three-quarter
/// view above it, the whole box in view; the same box gives the same camera, so a sequence
/// framed on the bounds of all its frames does not jitter.
Camera frameBounds(const Vec3& lo, const Vec3& hi, double fovDegrees = 35,
                   double aspect = 16.0 / 9);

/// The largest image: a side of kMaxSide pixels, and kMaxPixels in all (8192^2: the float
/// buffers, the EXR or PNG encoding and the sheet take about 40 bytes a pixel, 2.7 GB; 16384^2
/// ran out of memory after 17 s). Renderer::render and scenes refuse more.
inline constexpr int kMaxSide = 16384;
inline constexpr double kMaxPixels = 8192.0 * 8192.0;

struct RenderOptions {
  int width = 640, height = 360;              ///< pixels
  int samples = 1;                            ///< rays per pixel (stratified, fixed pattern)
  Eigen::Vector3f color{0.8f, 0.78f, 0.74f};  ///< surface albedo
  /// Told the fraction of tiles done and polled per tile (io::Interrupted).
  io::Interrupter* interrupter = nullptr;
};

/// A rendered frame: linear RGBA (alpha 0 where no surface), depth Z (distance from the camera
/// along the ray, world units, +infinity where empty) and world normals; row 0 is the top.
struct Image {
  int width = 0, height = 0;
  std::vector<std::array<float, 4>> rgba;
  std::vector<float> z;
  std::vector<Eigen::Vector3f> normal;
  std::array<float, 4>& at(int x, int y) { return rgba[std::size_t(y) * width + x]; }
};

/// Renders meshes and level-set grids (nearest hit wins), tiles in parallel with TBB.
class Renderer {
 public:
  Renderer();
  ~Renderer();
  void addMesh(const Mesh& mesh);
  void addLevelSet(openvdb::FloatGrid::ConstPtr grid);
  Image render(const Camera& camera, const RenderOptions& options) const;
  /// Projects a world point to pixel coordinates (x right, y down) and its depth.
  static bool project(const Camera& camera, const RenderOptions& options, const Vec3& p, double& x,
                      double& y, double& depth);

 private:
  struct Bvh;
  std::unique_ptr<Bvh> bvh_;
  std::vector<openvdb::FloatGrid::ConstPtr> grids_;
};

/// Draws a polyline over an image (projected by the camera), with the given linear colour.
void drawCurve(Image& image, const Camera& camera, const RenderOptions& options,
               const std::vector<Vec3>& points, const Eigen::Vector3f& color);

/// Writes a plain RGBA image (channels R, G, B, A, half), the form Blender's image loader
/// and every viewer open as one image, atomically; throws io::OutputError naming the path.
void writeExr(const std::string& path, const Image& image);
/// The view layer of writeExrPasses, as Blender names its render passes.
inline constexpr const char* kPassLayer = "ViewLayer";
/// Writes depth and normals as a multilayer EXR named the way Blender writes render passes:
/// `ViewLayer.Depth.Z` (float, distance along the ray, world units, +inf where empty) and
/// `ViewLayer.Normal.X/Y/Z` (half, world normals); Blender's compositor Image node shows the
/// sockets Depth and Normal, Nuke the layers ViewLayer.Depth and ViewLayer.Normal.
void writeExrPasses(const std::string& path, const Image& image);
/// Writes 8-bit sRGB RGBA PNG (libpng), atomically.
void writePng(const std::string& path, const Image& image);
/// Reads an 8-bit PNG's size (for tests and tools).
void readPngSize(const std::string& path, int& width, int& height);

/// A grid of tiles (row-major, `columns` wide) with each tile's label drawn in its corner
/// (digits only, a built-in 3x5 pixel font scaled by 2).
Image contactSheet(const std::vector<Image>& tiles, const std::vector<int>& labels, int columns);

}  // namespace skelmorph::preview