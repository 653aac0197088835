#include "scene/outputs.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "frame_skins.h"
#include "morph/curve_io.h"
#include "skin/mesh_io.h"
#include "vdb/vdb_io.h"

namespace scene {

namespace fs = std::filesystem;

std::string frameName(const std::string& dir, const std::string& name, int frame,
                      const std::string& ext) {
  char buf[32];
  std::snprintf(buf, sizeof buf, ".%04d.", frame);
  return (fs::path(dir) / (name + buf + ext)).string();
}

std::vector<Output> frameOutputs(const Scene& s, const std::string& dir, int f) {
  using Kind = Output::Kind;
  std::vector<Output> out;
  if (s.curveFormat != "none")
    for (std::size_t i = 0; i < s.skeletons.size(); ++i)
      if (s.skeletons[i].writeCurve)
        out.push_back({Kind::Curve, int(i), frameName(dir, s.skeletons[i].name, f, s.curveFormat)});
  for (std::size_t i = 0; i < s.tubes.size(); ++i)
    out.push_back({Kind::TubeMesh, int(i), frameName(dir, s.tubes[i].name, f, s.meshFormat)});
  for (std::size_t i = 0; i < s.convolutions.size(); ++i) {
    const Convolution& c = s.convolutions[i];
    if (s.vdb) out.push_back({Kind::ConvolutionVdb, int(i), frameName(dir, c.name, f, "vdb")});
    if (c.mesh)
      out.push_back({Kind::ConvolutionMesh, int(i), frameName(dir, c.name, f, s.meshFormat)});
  }
  if (s.preview.enabled) {
    out.push_back({Kind::PreviewExr, 0, frameName(dir, s.preview.name, f, "exr")});
    out.push_back({Kind::PreviewPng, 0, frameName(dir, s.preview.name, f, "png")});
  }
  return out;
}

FrameStats writeFrame(const Scene& s, const std::vector<morph::Timeline>& timelines, int f,
                      const std::string& dir, bool skipExisting, const preview::Camera* camera,
                      io::Interrupter* interrupter) {
  using Kind = Output::Kind;
  if (s.preview.enabled && !camera)
    throw morph::InvalidArgument("writeFrame: the scene's preview is enabled but no camera given");
  FrameStats stats;
  const std::vector<Output> outputs = frameOutputs(s, dir, f);
  std::vector<bool> keep(outputs.size(), false);
  if (skipExisting)
    for (std::size_t k = 0; k < outputs.size(); ++k)
      keep[k] = fs::exists(outputs[k].path);
  if (std::all_of(keep.begin(), keep.end(), [](bool b) { return b; })) {
    stats.kept = outputs.size();
    return stats;
  }
  const detail::FrameSkins k = detail::buildSkins(s, timelines, f, interrupter);
  for (std::size_t t = 0; t < s.tubes.size(); ++t)
    if (k.tight[t]) stats.tightTubes.push_back(int(t));
  preview::Image image;  // rendered once, for the EXR and the PNG
  bool rendered = false;
  for (std::size_t n = 0; n < outputs.size(); ++n) {
    const Output& o = outputs[n];
    if (keep[n]) {
      ++stats.kept;
      continue;
    }
    io::checkInterrupt(interrupter);
    switch (o.kind) {
      case Kind::Curve:
        morph::writePolyline(o.path, k.curves[o.index].points);
        break;
      case Kind::TubeMesh:
        skin::writeMesh(o.path, k.tubes[o.index]);
        break;
      case Kind::ConvolutionVdb:
        vdb::writeVdb(o.path, {k.grids[o.index].surface, k.grids[o.index].density});
        break;
      case Kind::ConvolutionMesh:
        skin::writeMesh(o.path, vdb::meshLevelSet(*k.grids[o.index].surface,
                                                  s.convolutions[o.index].adaptivity));
        break;
      case Kind::PreviewExr:
      case Kind::PreviewPng:
        if (!rendered) image = detail::renderSkins(s, k, *camera, s.preview.render);
        rendered = true;
        if (o.kind == Kind::PreviewExr)
          preview::writeExr(o.path, image);
        else
          preview::writePng(o.path, image);
        break;
    }
    ++stats.written;
    stats.bytes += fs::file_size(o.path);
  }
  return stats;
}

}  // namespace scene
