#include "skelmorph/scene/preview.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "frame_skins.h"
#include "skelmorph/scene/evaluate.h"

namespace skelmorph::scene {

namespace fs = std::filesystem;

preview::Image renderFrame(const Scene& s, const Timelines& timelines, int frame,
                           const preview::Camera& camera, const preview::RenderOptions& options) {
  return detail::renderSkins(s, detail::buildSkins(s, timelines, frame), camera, options);
}

preview::Camera previewCamera(const Scene& s, const Timelines& timelines) {
  if (s.preview.camera) return *s.preview.camera;
  morph::Vec3 lo = morph::Vec3::Constant(INFINITY), hi = morph::Vec3::Constant(-INFINITY);
  for (int f = s.first; f <= s.last; ++f)
    for (const morph::Curve& c : evaluate(s, timelines, f))
      for (const morph::Vec3& p : c.points)
        lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  double margin = 0;
  for (const Tube& t : s.tubes)
    for (double v : t.options.radius.value)
      margin = std::max(margin, v * t.options.profile.extent());
  for (const Convolution& c : s.convolutions)
    for (double v : c.radius.value)
      margin = std::max(margin, v * c.options.lambda);
  if (!lo.allFinite()) lo = hi = morph::Vec3::Zero();
  return preview::frameBounds(lo - morph::Vec3::Constant(margin),
                              hi + morph::Vec3::Constant(margin), 35,
                              double(s.preview.render.width) / s.preview.render.height);
}

std::size_t writeSheets(const Scene& s, const Timelines& timelines, const std::string& dir,
                        const preview::Camera& camera) {
  std::size_t files = 0;
  const int frames = s.last - s.first + 1;
  if (s.preview.sheet > 0) {
    const int n = std::min(s.preview.sheet, frames);
    preview::RenderOptions tile = s.preview.render;
    tile.width = std::max(1, tile.width / 4);
    tile.height = std::max(1, tile.height / 4);
    std::vector<preview::Image> tiles(n);
    std::vector<int> labels(n);
    for (int k = 0; k < n; ++k) {
      labels[k] = n == 1 ? s.first : s.first + int(std::lround(double(k) * (frames - 1) / (n - 1)));
      tiles[k] = renderFrame(s, timelines, labels[k], camera, tile);
    }
    const int columns = int(std::ceil(std::sqrt(double(n))));
    preview::writePng((fs::path(dir) / (s.preview.name + ".sheet.png")).string(),
                      preview::contactSheet(tiles, labels, columns));
    ++files;
  }
  if (s.preview.figure > 0) {
    // The paper's figures: the curves of several times, dark blue (first) to yellow (last).
    preview::Image img;
    img.width = s.preview.render.width;
    img.height = s.preview.render.height;
    img.rgba.assign(std::size_t(img.width) * img.height, {1, 1, 1, 1});
    img.z.assign(img.rgba.size(), INFINITY);
    img.normal.assign(img.rgba.size(), Eigen::Vector3f::Zero());
    const int n = std::min(s.preview.figure, frames);
    for (int k = 0; k < n; ++k) {
      const double u = n == 1 ? 0.0 : double(k) / (n - 1);
      const int f = s.first + int(std::lround(u * (frames - 1)));
      const Eigen::Vector3f color = (1 - float(u)) * Eigen::Vector3f(0.02f, 0.04f, 0.35f) +
                                    float(u) * Eigen::Vector3f(0.95f, 0.8f, 0.05f);
      for (const morph::Curve& c : evaluate(s, timelines, f))
        preview::drawCurve(img, camera, s.preview.render, c.points, color);
    }
    preview::writePng((fs::path(dir) / (s.preview.name + ".figure.png")).string(), img);
    ++files;
  }
  return files;
}

}  // namespace skelmorph::scene