#include "scene/outputs.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "frame_skins.h"
#include "morph/curve_io.h"
#include "scene/evaluate.h"
#include "scene/record.h"
#include "skin/mesh_io.h"
#include "vdb/vdb_io.h"
#include "vdb/velocity.h"

namespace scene {

namespace fs = std::filesystem;

std::string frameName(const std::string& dir, const std::string& name, int frame,
                      const std::string& ext) {
  char buf[32];
  // 4 digits after the sign: -1 is "-0001" (not "-001", one digit short of its neighbours)
  if (frame < 0)
    std::snprintf(buf, sizeof buf, ".-%04lld.", -static_cast<long long>(frame));
  else
    std::snprintf(buf, sizeof buf, ".%04d.", frame);
  return (fs::path(dir) / (name + buf + ext)).string();
}

std::string framePattern(const std::string& dir, const std::string& name, const std::string& ext) {
  return (fs::path(dir) / (name + ".####." + ext)).string();
}

std::vector<Output> frameOutputs(const Scene& s, const std::string& dir, int f) {
  using Kind = Output::Kind;
  std::vector<Output> out;
  auto add = [&](Kind kind, std::size_t index, const std::string& name, const std::string& ext) {
    out.push_back({kind, int(index), frameName(dir, name, f, ext), name, ext});
  };
  if (s.curveFormat != "none")
    for (std::size_t i = 0; i < s.skeletons.size(); ++i)
      if (s.skeletons[i].writeCurve) add(Kind::Curve, i, s.skeletons[i].name, s.curveFormat);
  for (std::size_t i = 0; i < s.tubes.size(); ++i)
    add(Kind::TubeMesh, i, s.tubes[i].name, s.meshFormat);
  for (std::size_t i = 0; i < s.convolutions.size(); ++i) {
    if (s.vdb) add(Kind::ConvolutionVdb, i, s.convolutions[i].name, "vdb");
    if (s.convolutions[i].mesh) add(Kind::ConvolutionMesh, i, s.convolutions[i].name, s.meshFormat);
  }
  if (s.preview.enabled) {
    add(Kind::PreviewExr, 0, s.preview.name, "exr");
    add(Kind::PreviewPasses, 0, s.preview.name + ".passes", "exr");
    add(Kind::PreviewPng, 0, s.preview.name, "png");
  }
  return out;
}

namespace {

// A mesh as written: in the files' axes.
skin::Mesh forFile(skin::Mesh m, morph::UpAxis up) {
  skin::toUpAxis(m, up);
  return m;
}

// The velocity grid of convolution `c` at frame f: the skeleton's central difference at
// +-half a frame, in world units per second at the scene's fps.
openvdb::Vec3SGrid::Ptr velocityOf(const Scene& s, const Convolution& c,
                                   const std::vector<morph::Curve>& curves,
                                   const std::vector<morph::Curve>& before,
                                   const std::vector<morph::Curve>& after,
                                   const openvdb::FloatGrid& density, int f,
                                   io::Interrupter* interrupter) {
  std::vector<vdb::MovingCurve> moving;
  for (int i : c.skeletons)
    moving.push_back(
        {curves[i].points, vdb::centralDifference(before[i].points, after[i].points, s.fps)});
  vdb::VelocityOptions o;
  o.name = s.velocity;
  o.up = s.up;
  o.frame = f;
  o.interrupter = interrupter;
  return vdb::velocityGrid(density, moving, o);
}

}  // namespace

FrameStats writeFrame(const Scene& s, const std::vector<morph::Timeline>& timelines, int f,
                      const std::string& dir, bool skipExisting, const preview::Camera* camera,
                      io::Interrupter* interrupter) {
  using Kind = Output::Kind;
  if (s.preview.enabled && !camera)
    throw morph::InvalidArgument("writeFrame: the scene's preview is enabled but no camera given");
  FrameStats stats;
  const std::vector<Output> outputs = frameOutputs(s, dir, f);
  std::vector<bool> keep(outputs.size(), false);
  // What makes each file (scene/record.h): a file is kept only when its record matches.
  const RecordHasher hasher(s);
  std::vector<std::string> hashes(outputs.size());
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    hashes[k] = hasher.hash(outputs[k], f);
    if (!skipExisting) continue;
    const RecordState state = recordState(outputs[k].path, hashes[k]);
    keep[k] = state == RecordState::Current;
    if (state == RecordState::Stale) ++stats.stale;
  }
  if (std::all_of(keep.begin(), keep.end(), [](bool b) { return b; })) {
    stats.kept = outputs.size();
    return stats;
  }
  const detail::FrameSkins k = detail::buildSkins(s, timelines, f, interrupter);
  for (std::size_t t = 0; t < s.tubes.size(); ++t)
    if (k.tight[t]) stats.tightTubes.push_back(int(t));
  std::vector<morph::Curve> before, after;  // at f -+ 1/2, for the velocity grids
  preview::Image image;                     // rendered once, for the EXRs and the PNG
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
        morph::writePolyline(o.path, morph::toUpAxis(k.curves[o.index].points, s.up));
        break;
      case Kind::TubeMesh:
        if (s.up == morph::UpAxis::Z)
          skin::writeMesh(o.path, k.tubes[o.index], interrupter);
        else
          skin::writeMesh(o.path, forFile(k.tubes[o.index], s.up), interrupter);
        break;
      case Kind::ConvolutionVdb: {
        if (before.empty()) {
          before = evaluate(s, timelines, f - 0.5);
          after = evaluate(s, timelines, f + 0.5);
        }
        const vdb::ConvolutionGrids& g = k.grids[o.index];
        const openvdb::GridBase::Ptr velocity = velocityOf(
            s, s.convolutions[o.index], k.curves, before, after, *g.density, f, interrupter);
        vdb::writeVdb(o.path,
                      {vdb::withUpAxis(g.surface, s.up), vdb::withUpAxis(g.density, s.up),
                       vdb::withUpAxis(velocity, s.up)},
                      interrupter);
        break;
      }
      case Kind::ConvolutionMesh:
        skin::writeMesh(o.path,
                        forFile(vdb::meshLevelSet(*k.grids[o.index].surface,
                                                  s.convolutions[o.index].adaptivity),
                                s.up),
                        interrupter);
        break;
      case Kind::PreviewExr:
      case Kind::PreviewPasses:
      case Kind::PreviewPng:
        if (!rendered) {
          preview::RenderOptions ro = s.preview.render;
          ro.interrupter = interrupter;
          image = detail::renderSkins(s, k, *camera, ro);
        }
        rendered = true;
        if (o.kind == Kind::PreviewExr)
          preview::writeExr(o.path, image);
        else if (o.kind == Kind::PreviewPasses)
          preview::writeExrPasses(o.path, image);
        else
          preview::writePng(o.path, image);
        break;
    }
    writeRecord(o.path, hashes[n]);  // after the file: a crash between leaves it stale
    ++stats.written;
    stats.bytes += fs::file_size(o.path);
  }
  return stats;
}

}  // namespace scene
