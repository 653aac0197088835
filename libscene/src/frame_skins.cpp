#include "frame_skins.h"

#include "scene/evaluate.h"
#include "skin/tube.h"

namespace scene::detail {

FrameSkins buildSkins(const Scene& s, const std::vector<morph::Timeline>& timelines, int f,
                      io::Interrupter* interrupter) {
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
    o.frame = f;
    o.interrupter = interrupter;
    k.grids.push_back(vdb::convolve(convolutionCurves(c, k.curves), o));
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
  preview::Image img = r.render(camera, options);
  if (s.preview.curves)
    for (const morph::Curve& c : k.curves)
      preview::drawCurve(img, camera, options, c.points, Eigen::Vector3f(0.6f, 0.05f, 0.02f));
  return img;
}

}  // namespace scene::detail
