#include "skelmorph/scene/outputs.h"

#include <algorithm>
#include <filesystem>
#include <optional>

#include "frame_skins.h"
#include "skelmorph/morph/curve_io.h"
#include "skelmorph/scene/evaluate.h"
#include "skelmorph/scene/record.h"
#include "skelmorph/skin/mesh_io.h"
#include "skelmorph/skin/user_mesh.h"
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

}  // namespace

// What a frame's files are made of, computed and not yet written (computeFrame, writeFiles).
struct ComputedFrame {
  const Scene* scene = nullptr;
  int frame = 0;
  std::vector<Output> outputs;
  std::vector<bool> keep;           // per output: its record matches, the file stays
  std::vector<std::string> hashes;  // per output: what makes it (its record)
  detail::FrameSkins skins;
  std::vector<morph::Curve> before, after;        // at f -+ 1/2, for the velocity grids
  std::vector<std::optional<skin::Mesh>> meshes;  // per output: a convolution's mesh
  preview::Image image;                           // rendered once, for the EXRs and the PNG
};

std::shared_ptr<ComputedFrame> computeFrame(const Scene& s, const Timelines& timelines, int f,
                                            const std::string& dir, bool skipExisting,
                                            const preview::Camera* camera,
                                            io::Interrupter* interrupter, FrameStats& stats,
                                            const DeformBindings* deforms) {
  using Kind = Output::Kind;
  if (s.preview.enabled && !camera)
    throw SceneError("writeFrame: the scene's preview is enabled but no camera given");
  auto c = std::make_shared<ComputedFrame>();
  c->scene = &s;
  c->frame = f;
  c->outputs = frameOutputs(s, dir, f);
  const std::vector<Output>& outputs = c->outputs;
  c->keep.assign(outputs.size(), false);
  // What makes each file (scene/record.h): a file is kept only when its record matches.
  const RecordHasher hasher(s);
  c->hashes.resize(outputs.size());
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    c->hashes[k] = hasher.hash(outputs[k], f);
    if (!skipExisting) continue;
    const RecordState state = recordState(outputs[k].path, c->hashes[k]);
    c->keep[k] = state == RecordState::Current;
    if (state == RecordState::Stale) ++stats.stale;
  }
  if (std::all_of(c->keep.begin(), c->keep.end(), [](bool b) { return b; })) {
    stats.kept = outputs.size();
    return nullptr;
  }
  c->skins = detail::buildSkins(s, timelines, f, interrupter, deforms);
  const detail::FrameSkins& k = c->skins;
  for (std::size_t t = 0; t < s.tubes.size(); ++t)
    if (k.tight[t]) stats.tightTubes.push_back(int(t));
  c->meshes.resize(outputs.size());
  bool rendered = false;
  for (std::size_t n = 0; n < outputs.size(); ++n) {
    const Output& o = outputs[n];
    if (c->keep[n]) continue;
    io::checkInterrupt(interrupter);
    switch (o.kind) {
      case Kind::ConvolutionVdb:
        if (c->before.empty()) {
          c->before = evaluate(s, timelines, f - 0.5);
          c->after = evaluate(s, timelines, f + 0.5);
        }
        break;
      case Kind::ConvolutionMesh:
        c->meshes[n] =
            vdb::meshLevelSet(*k.grids[o.index].surface, s.convolutions[o.index].adaptivity);
        break;
      case Kind::PreviewExr:
      case Kind::PreviewPasses:
      case Kind::PreviewPng:
        if (!rendered) {
          preview::RenderOptions ro = s.preview.render;
          ro.interrupter = interrupter;
          c->image = detail::renderSkins(s, k, *camera, ro);
        }
        rendered = true;
        break;
      default:
        break;
    }
  }
  return c;
}

void writeFiles(const ComputedFrame& c, io::Interrupter* interrupter, io::CommitQueue::Batch* batch,
                const std::shared_ptr<FrameStats>& shared) {
  using Kind = Output::Kind;
  const Scene& s = *c.scene;
  const detail::FrameSkins& k = c.skins;
  FrameStats& stats = *shared;
  std::optional<io::DeferCommits> defer;
  if (batch) defer.emplace(*batch);
  for (std::size_t n = 0; n < c.outputs.size(); ++n) {
    const Output& o = c.outputs[n];
    if (c.keep[n]) {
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
        vdb::VelocityOptions vo;
        vo.name = s.velocity;
        vo.frame = c.frame;
        vo.interrupter = interrupter;
        vdb::writeConvolution(o.path, k.grids[o.index],
                              motionOf(s, s.convolutions[o.index], k.curves, c.before, c.after), vo,
                              s.up, interrupter);
        break;
      }
      case Kind::ConvolutionMesh:
        skin::writeMesh(o.path, *c.meshes[n], interrupter, s.up, s.precision);
        break;
      case Kind::PreviewExr:
        preview::writeExr(o.path, c.image);
        break;
      case Kind::PreviewPasses:
        preview::writeExrPasses(o.path, c.image);
        break;
      case Kind::PreviewPng:
        preview::writePng(o.path, c.image);
        break;
      case Kind::DeformMesh: {
        const DeformedMesh& m = k.deformed[o.index];
        // The input's format: its template; another (`formats`): made anew (user_mesh.h).
        skin::writeUserMeshAs(*m.mesh, m.positions, m.normals.empty() ? nullptr : &m.normals,
                              o.path, s.up, s.precision, interrupter);
        break;
      }
    }
    // The record after the file (a crash between leaves the file stale), once it is in place.
    // The job holds the stats: it may run after a failed frame's thread has gone on.
    auto record = [shared, path = o.path, hash = c.hashes[n]] {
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

FrameStats writeFrame(const Scene& s, const Timelines& timelines, int f, const std::string& dir,
                      bool skipExisting, const preview::Camera* camera,
                      io::Interrupter* interrupter, const DeformBindings* deforms) {
  auto stats = std::make_shared<FrameStats>();
  if (const auto c =
          computeFrame(s, timelines, f, dir, skipExisting, camera, interrupter, *stats, deforms))
    writeFiles(*c, interrupter, nullptr, stats);
  return *stats;
}

}  // namespace skelmorph::scene