#include "frame_skins.h"

#include <cmath>

#include "skelmorph/io/text.h"
#include "skelmorph/scene/clearance.h"
#include "skelmorph/scene/evaluate.h"
#include "skelmorph/scene/run.h"
#include "skelmorph/skin/tube.h"

namespace skelmorph::scene {
namespace detail {

FrameSkins buildSkins(const Scene& s, const Timelines& timelines, double f,
                      io::Interrupter* interrupter, const DeformBindings* deforms) {
  FrameSkins k;
  k.curves = evaluate(s, timelines, f);
  for (const Tube& t : s.tubes) {
    io::checkInterrupt(interrupter);
    skin::TubeOptions o = t.options;
    bool tight = false;
    o.onTightBend = [&](const skin::TightBend&) { tight = true; };
    o.interrupter = interrupter;
    k.tubes.push_back(skin::buildTube(k.curves[t.skeleton], o));
    k.tight.push_back(tight);
  }
  for (const Convolution& c : s.convolutions) {
    io::checkInterrupt(interrupter);
    vdb::ConvolutionOptions o = c.options;
    o.frame = static_cast<int>(std::floor(f));  // metadata: a sub-frame's whole frame
    o.interrupter = interrupter;
    k.grids.push_back(vdb::convolve(convolutionCurves(c, k.curves), o));
  }
  if (!s.deforms.empty()) {
    DeformBindings bound;
    if (!deforms) bound = bindDeforms(s, timelines, interrupter);
    const DeformBindings& b = deforms ? *deforms : bound;
    for (std::size_t i = 0; i < s.deforms.size(); ++i) {
      io::checkInterrupt(interrupter);
      const Deform& d = s.deforms[i];
      k.deformed.push_back(deformMesh(s, d, *b[i], k.curves[d.skeleton], interrupter));
    }
  }
  return k;
}

preview::Image renderSkins(const Scene& s, const FrameSkins& k, const preview::Camera& camera,
                           const preview::RenderOptions& options) {
  preview::Renderer r;
  for (const skin::Mesh& m : k.tubes)
    r.addMesh(m);
  for (const auto& g : k.grids)
    r.addLevelSet(g.surface);
  for (const DeformedMesh& m : k.deformed)
    r.addMesh(triangulated(m));
  preview::Image img = r.render(camera, options);
  if (s.preview.curves)
    for (const morph::Curve& c : k.curves)
      preview::drawCurve(img, camera, options, c.points, Eigen::Vector3f(0.6f, 0.05f, 0.02f));
  return img;
}

}  // namespace detail

PreparedScene prepare(const Scene& s, const io::Interrupter* interrupter) {
  PreparedScene p{s, buildTimelines(s, interrupter), {}, {}};
  p.choices = avoidSelfIntersections(p.scene, p.timelines, interrupter);
  p.deforms = bindDeforms(p.scene, p.timelines);  // with the choices made: the frames' curves
  return p;
}

void requireFrame(const Scene& s, double frame) {
  if (std::isfinite(frame) && frame >= s.first && frame <= s.last) return;
  const std::string name = "frame " + io::exact(frame);
  const std::string range = "the scene's frames " + std::to_string(s.first) + "-" +
                            std::to_string(s.last) + " ([timeline] frames of " + s.path + ")";
  const std::string reason = std::isfinite(frame) ? name + " is outside " + range
                                                  : name +
                                                        " is not a frame: expected a number "
                                                        "within " +
                                                        range;
  throw FrameSelectionError(FrameSelectionError::Option::Frames, reason, reason);
}

FrameResult evaluateFrame(const PreparedScene& p, double frame, io::Interrupter* interrupter) {
  const Scene& s = p.scene;
  requireFrame(s, frame);
  detail::FrameSkins k = detail::buildSkins(s, p.timelines, frame, interrupter, &p.deforms);
  FrameResult r;
  r.frame = frame;
  for (std::size_t i = 0; i < s.skeletons.size(); ++i)
    r.curves.emplace(s.skeletons[i].name, std::move(k.curves[i]));
  for (std::size_t t = 0; t < s.tubes.size(); ++t) {
    r.tubes.emplace(s.tubes[t].name, std::move(k.tubes[t]));
    if (k.tight[t]) r.tightTubes.push_back(s.tubes[t].name);
  }
  for (std::size_t c = 0; c < s.convolutions.size(); ++c) {
    const Convolution& conv = s.convolutions[c];
    if (conv.mesh) {
      io::checkInterrupt(interrupter);
      r.convolutionMeshes.emplace(conv.name,
                                  vdb::meshLevelSet(*k.grids[c].surface, conv.adaptivity));
    }
    r.grids.emplace(conv.name, std::move(k.grids[c]));
  }
  for (std::size_t d = 0; d < s.deforms.size(); ++d)
    r.deforms.emplace(s.deforms[d].name, std::move(k.deformed[d]));
  return r;
}

FrameResult evaluateFrame(const Scene& s, double frame, io::Interrupter* interrupter) {
  requireFrame(s, frame);  // before the scene is prepared
  return evaluateFrame(prepare(s), frame, interrupter);
}

}  // namespace skelmorph::scene