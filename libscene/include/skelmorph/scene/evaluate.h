// A scene's skeletons on a frame: the key curves encoded once into timelines, then blended
// and placed in their parents' frames.
#pragma once

#include <vector>

#include "skelmorph/morph/curve.h"
#include "skelmorph/morph/timeline.h"
#include "skelmorph/scene/scene.h"

namespace skelmorph::scene {

/// The timeline of skeleton i (its keys encoded once). Throws SceneError naming it.
/// `interrupter` is polled while a loop's timeline is built (seconds for hundreds of points).
morph::Timeline buildTimeline(const Scene& s, std::size_t i,
                              const io::Interrupter* interrupter = nullptr);
/// One timeline per skeleton (keys encoded once). Throws SceneError naming the skeleton.
std::vector<morph::Timeline> buildTimelines(const Scene& s,
                                            const io::Interrupter* interrupter = nullptr);

/// The skeleton curves of every skeleton at `frame` (hierarchy applied: a child lives in its
/// parent's frame at its attachment point), in scene order.
std::vector<morph::Curve> evaluate(const Scene& s, const std::vector<morph::Timeline>& timelines,
                                   double frame);

/// The skeleton curves a convolution skin blends, with its radius field.
std::vector<vdb::ConvolutionCurve> convolutionCurves(const Convolution& c,
                                                     const std::vector<morph::Curve>& curves);

}  // namespace skelmorph::scene