// Everything a frame's skins are made of, built once for writing and rendering.
#pragma once

#include <vector>

#include "skelmorph/io/interrupter.h"
#include "skelmorph/preview/render.h"
#include "skelmorph/scene/deform.h"
#include "skelmorph/scene/evaluate.h"
#include "skelmorph/scene/scene.h"
#include "skelmorph/skin/mesh.h"
#include "skelmorph/vdb/convolution.h"

namespace skelmorph::scene::detail {

struct FrameSkins {
  std::vector<morph::Curve> curves;
  std::vector<skin::Mesh> tubes;
  std::vector<bool> tight;  ///< per tube: it folds in a tight bend
  std::vector<vdb::ConvolutionGrids> grids;
  std::vector<DeformedMesh> deformed;  ///< per [[deform]]
};

/// The skins at `frame` (whole, or between two: a sub-frame). `deforms`: the scene's bindings
/// (scene::prepare); nullptr: bound for this frame alone.
FrameSkins buildSkins(const Scene& s, const Timelines& timelines, double frame,
                      io::Interrupter* interrupter = nullptr,
                      const DeformBindings* deforms = nullptr);

preview::Image renderSkins(const Scene& s, const FrameSkins& k, const preview::Camera& camera,
                           const preview::RenderOptions& options);

}  // namespace skelmorph::scene::detail
