// The files of one frame: ONE list (frameOutputs) that drives both writing and
// `--skip-existing`, so that no output can be written without being checked, or the reverse.
#pragma once

#include <string>
#include <vector>

#include "io/interrupter.h"
#include "io/names.h"
#include "morph/timeline.h"
#include "preview/render.h"
#include "scene/scene.h"

namespace scene {

/// `dir/NAME.####.EXT` for a frame (4-digit padding, more digits when needed, a sign for
/// negative frames), the convention Blender and Houdini detect.
std::string frameName(const std::string& dir, const std::string& name, int frame,
                      const std::string& ext);

/// What one output file of a frame holds.
struct Output {
  enum class Kind {
    Curve,            ///< skeletons[index]'s curve (.obj or .xyz)
    TubeMesh,         ///< tubes[index]
    ConvolutionVdb,   ///< convolutions[index]'s grids 'surface', 'density' and velocity
    ConvolutionMesh,  ///< convolutions[index]'s level set meshed (no UVs)
    PreviewExr,       ///< the frame rendered: plain RGBA
    PreviewPasses,    ///< its depth and normals: NAME.passes.####.exr (ViewLayer.Depth, .Normal)
    PreviewPng,       ///< the same, 8-bit sRGB
  };
  Kind kind;
  int index = 0;          ///< into the scene's skeletons, tubes or convolutions
  std::string path;       ///< dir/NAME.####.EXT
  std::string name, ext;  ///< NAME and EXT of the path
};
inline constexpr io::NameTable<Output::Kind, 7> kOutputKindNames{
    {{Output::Kind::Curve, "curve"},
     {Output::Kind::TubeMesh, "tube"},
     {Output::Kind::ConvolutionVdb, "vdb"},
     {Output::Kind::ConvolutionMesh, "convolution_mesh"},
     {Output::Kind::PreviewExr, "preview_exr"},
     {Output::Kind::PreviewPasses, "preview_passes"},
     {Output::Kind::PreviewPng, "preview_png"}}};

/// `dir/NAME.####.EXT`: the pattern of an output's frame files, as DCC tools write it.
std::string framePattern(const std::string& dir, const std::string& name, const std::string& ext);

/// Every file one frame writes, in the order it writes them: curves, tubes, each
/// convolution's VDB then mesh, then the preview (only when s.preview.enabled). Positions,
/// normals, velocities and VDB transforms follow s.up. The per-sequence point caches are
/// scene/caches.h, written once every frame is.
std::vector<Output> frameOutputs(const Scene& s, const std::string& dir, int frame);

struct FrameStats {
  std::size_t written = 0, kept = 0, bytes = 0;
  std::size_t stale = 0;        ///< with skipExisting: files there but made otherwise (rewritten)
  std::vector<int> tightTubes;  ///< indices of tubes that fold in a tight bend on this frame
};

/// Computes and writes every output of frameOutputs() atomically, each followed by its
/// record (scene/record.h); with `skipExisting` the files whose record matches the scene are
/// kept (and nothing is computed when all are), the stale ones are rewritten. `camera` is needed
/// when the scene's preview is enabled. Thread-safe: frames run in parallel. `interrupter`
/// is polled between the steps and inside the long ones (io::Interrupted: no file of this
/// frame is left half written; the files already renamed into place are complete).
FrameStats writeFrame(const Scene& s, const std::vector<morph::Timeline>& timelines, int frame,
                      const std::string& dir, bool skipExisting,
                      const preview::Camera* camera = nullptr,
                      io::Interrupter* interrupter = nullptr);

}  // namespace scene
