#include "skelmorph/scene/evaluate.h"

#include "skelmorph/morph/resample.h"

namespace skelmorph::scene {

namespace {

// The key of skeleton `sk` whose curve the timeline refuses (as resampled to the skeleton's
// samples: a closed line doubling back resamples onto itself), by its place in the scene;
// returns when every key is a valid curve.
void requireValidKeys(const Scene& s, const Skeleton& sk) {
  for (std::size_t k = 0; k < sk.keys.size(); ++k) {
    const Key& key = sk.keys[k];
    std::string what = "skeleton '" + sk.name + "' key " + std::to_string(k);
    try {
      if (sk.options.samples >= 2) {
        what += " resampled to " + std::to_string(sk.options.samples) +
                " points (samples = " + std::to_string(sk.options.samples) + ")";
        morph::validatePolyline(morph::resampleArcLength(key.points, sk.options.samples),
                                what.c_str());
      } else {
        morph::validatePolyline(key.points, what.c_str());
      }
    } catch (const morph::InvalidCurve& e) {
      if (key.line > 0) throw SceneError(s.path, key.line, key.column, e.what());
      throw SceneError(s.path + ": " + e.what());
    }
  }
}

}  // namespace

morph::Timeline buildTimeline(const Scene& s, std::size_t i) {
  const Skeleton& sk = s.skeletons[i];
  std::vector<morph::Key> keys;
  std::vector<double> times;
  for (const Key& k : sk.keys) {
    keys.push_back({k.points, k.twist});
    times.push_back(k.frame);
  }
  if (keys.size() == 1) {  // one key: the same curve on every frame
    keys.push_back(keys[0]);
    times.push_back(times[0] + 1);
  }
  try {
    return morph::Timeline(keys, times, sk.options);
  } catch (const morph::Error& e) {
    requireValidKeys(s, sk);  // a key's curve: named by its line and column
    throw SceneError(s.path + ": skeleton '" + sk.name + "': " + e.what());
  }
}

std::vector<morph::Timeline> buildTimelines(const Scene& s) {
  std::vector<morph::Timeline> out;
  for (std::size_t i = 0; i < s.skeletons.size(); ++i)
    out.push_back(buildTimeline(s, i));
  return out;
}

std::vector<morph::Curve> evaluate(const Scene& s, const std::vector<morph::Timeline>& timelines,
                                   double frame) {
  std::vector<morph::Curve> curves(s.skeletons.size());
  for (std::size_t i = 0; i < s.skeletons.size(); ++i) {
    timelines[i].evaluate(frame, curves[i]);
    const int parent = s.skeletons[i].parent;
    if (parent < 0) continue;
    morph::Vec3 P = curves[parent].points.front();
    morph::Quat R = curves[parent].frames.front();
    morph::frameAt(curves[parent], s.skeletons[i].attachAt, P, R);
    for (morph::Vec3& p : curves[i].points)
      p = P + R * p;
    for (morph::Quat& q : curves[i].frames)
      q = (R * q).normalized();
  }
  return curves;
}

std::vector<vdb::ConvolutionCurve> convolutionCurves(const Convolution& c,
                                                     const std::vector<morph::Curve>& curves) {
  std::vector<vdb::ConvolutionCurve> cc;
  for (int i : c.skeletons)
    cc.push_back({curves[i].points, c.radius, 1.0});
  return cc;
}

}  // namespace skelmorph::scene