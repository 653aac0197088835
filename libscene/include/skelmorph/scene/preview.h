// Previews of a scene's sequence: one camera fixed for all frames, a frame's render, the
// contact sheet and the figure of the paper's kind.
#pragma once

#include <string>
#include <vector>

#include "skelmorph/preview/render.h"
#include "skelmorph/scene/evaluate.h"
#include "skelmorph/scene/scene.h"

namespace skelmorph::scene {

/// The preview camera: the scene's, or one framed on the bounds of every frame's curves
/// (widened by the largest skin radius), fixed for the whole sequence.
preview::Camera previewCamera(const Scene& s, const Timelines& timelines);

/// Renders one frame's skins (tubes, convolution surfaces) and, if asked, its curves.
preview::Image renderFrame(const Scene& s, const Timelines& timelines, int frame,
                           const preview::Camera& camera, const preview::RenderOptions& options);

/// The contact sheet (`preview.sheet` evenly spaced frames, quarter size, numbered) and the
/// figure (`preview.figure` curves from dark blue to yellow), written into `dir`.
std::size_t writeSheets(const Scene& s, const Timelines& timelines, const std::string& dir,
                        const preview::Camera& camera);

}  // namespace skelmorph::scene