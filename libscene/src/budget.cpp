#include "scene/budget.h"

#include <algorithm>

#include "scene/evaluate.h"
#include "skin/tube.h"
#include "vdb/convolution.h"

namespace scene {

double frameBytes(const Scene& s, const std::vector<morph::Timeline>& timelines) {
  // Measured peaks (docs/reliability.md): an evaluated curve point with its frame and
  // scratch, a tube triangle built and written, a pixel of the preview, and what a small
  // frame takes besides (grids' trees, encoders: the creature scene's frame, 15 MB).
  constexpr double kCurvePoint = 100, kTubeTriangle = 41, kPixel = 64;
  constexpr double kFrame = 16 << 20;
  std::vector<double> frames{double(s.first), double(s.last)};
  for (const Skeleton& sk : s.skeletons)
    for (const Key& k : sk.keys)
      if (k.frame > s.first && k.frame < s.last) frames.push_back(k.frame);
  std::sort(frames.begin(), frames.end());
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  double most = 0;
  for (double f : frames) {
    const std::vector<morph::Curve> curves = evaluate(s, timelines, f);
    double bytes = kFrame;
    for (const morph::Curve& c : curves)
      bytes += kCurvePoint * double(c.points.size());
    for (const Tube& t : s.tubes)
      bytes += kTubeTriangle *
               double(skin::tubeSize(curves[t.skeleton].points.size(), t.options).triangles);
    for (const Convolution& c : s.convolutions)
      bytes += vdb::kBytesPerEstimatedVoxel *
               vdb::estimateActiveVoxels(convolutionCurves(c, curves), c.options);
    if (s.preview.enabled)
      bytes += kPixel * double(s.preview.render.width) * double(s.preview.render.height);
    most = std::max(most, bytes);
  }
  return most;
}

}  // namespace scene
