#include "skelmorph/scene/outputs.h"

#include <algorithm>
#include <filesystem>
#include <optional>

#include "frame_skins.h"
#include "skelmorph/morph/curve_io.h"
#include "skelmorph/scene/evaluate.h"
#include "skelmorph/scene/record.h"
#include "skelmorph/skin/mesh_io.h"
#include "skelmorph/vdb/vdb_io.h"
#include "skelmorph/vdb/velocity.h"

namespace skelmorph::scene {

namespace fs = std::filesystem;

namespace {

// The skeleton curves of convolution `c` at frame f with their velocities: the central
// difference at +-half a frame, in world units per second at the scene's fps.
std::vector<vdb::MovingCurve> motionOf(const Scene& s, const Convolution& c,
                                       const std::vector<morph::Curve>& curves,
                                       const std::vector<morph::Curve>& before,
                                       const std::vector<morph::Curve>& after) {
  std::vector<vdb::MovingCurve> moving;
  for (int i : c.skeletons)
    moving.push_back(
        {curves[i].points, vdb::centralDifference(before[i].points, after[i].points, s.fps)});
  return moving;
}

// writeFrame, its commits and records handed to `batch` when there is one.
void writeFrameTo(const Scene& s, const std::vector<morph::Timeline>& timelines, int f,
                  const std::string& dir, bool skipExisting, const preview::Camera* camera,
                  io::Interrupter* interrupter, io::CommitQueue::Batch* batch,
                  const std::shared_ptr<FrameStats>& shared) {
  FrameStats& stats = *shared;
  using Kind = Output::Kind;
  if (s.preview.enabled && !camera)
    throw SceneError("writeFrame: the scene's preview is enabled but no camera given");
  std::optional<io::DeferCommits> defer;
  if (batch) defer.emplace(*batch);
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
    return;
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
        morph::writePolyline(o.path, k.curves[o.index].points, s.up);
        break;
      case Kind::TubeMesh:
        skin::writeMesh(o.path, k.tubes[o.index], interrupter, s.up, s.precision);
        break;
      case Kind::ConvolutionVdb: {
        if (before.empty()) {
          before = evaluate(s, timelines, f - 0.5);
          after = evaluate(s, timelines, f + 0.5);
        }
        vdb::VelocityOptions vo;
        vo.name = s.velocity;
        vo.frame = f;
        vo.interrupter = interrupter;
        vdb::writeConvolution(o.path, k.grids[o.index],
                              motionOf(s, s.convolutions[o.index], k.curves, before, after), vo,
                              s.up, interrupter);
        break;
      }
      case Kind::ConvolutionMesh:
        skin::writeMesh(
            o.path,
            vdb::meshLevelSet(*k.grids[o.index].surface, s.convolutions[o.index].adaptivity),
            interrupter, s.up, s.precision);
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
    // The record after the file (a crash between leaves the file stale), once it is in place.
    // The job holds the stats: it may run after a failed frame's thread has gone on.
    auto record = [shared, path = o.path, hash = hashes[n]] {
      writeRecord(path, hash);
      shared->bytes += fs::file_size(path);
    };
    if (batch)
      batch->then(record);
    else
      record();
    ++stats.written;
  }
}

}  // namespace

FrameStats writeFrame(const Scene& s, const std::vector<morph::Timeline>& timelines, int f,
                      const std::string& dir, bool skipExisting, const preview::Camera* camera,
                      io::Interrupter* interrupter) {
  auto stats = std::make_shared<FrameStats>();
  writeFrameTo(s, timelines, f, dir, skipExisting, camera, interrupter, nullptr, stats);
  return *stats;
}

void writeFrame(const Scene& s, const std::vector<morph::Timeline>& timelines, int f,
                const std::string& dir, bool skipExisting, const preview::Camera* camera,
                io::Interrupter* interrupter, io::CommitQueue::Batch& batch,
                const std::shared_ptr<FrameStats>& stats) {
  writeFrameTo(s, timelines, f, dir, skipExisting, camera, interrupter, &batch, stats);
}

}  // namespace skelmorph::scene