// The files of one frame: ONE list (frameOutputs) that drives both writing and
// `--skip-existing`, so that no output can be written without being checked, or the reverse.
#pragma once

#include <string>
#include <vector>

#include "io/interrupter.h"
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
    ConvolutionVdb,   ///< convolutions[index]'s grids 'surface' and 'density'
    ConvolutionMesh,  ///< convolutions[index]'s level set meshed
    PreviewExr,       ///< the frame rendered (RGBA, Z, N)
    PreviewPng,       ///< the same, 8-bit sRGB
  };
  Kind kind;
  int index = 0;     ///< into the scene's skeletons, tubes or convolutions
  std::string path;  ///< dir/NAME.####.EXT
};

/// Every file one frame writes, in the order it writes them: curves, tubes, each
/// convolution's VDB then mesh, then the preview (only when s.preview.enabled).
std::vector<Output> frameOutputs(const Scene& s, const std::string& dir, int frame);

struct FrameStats {
  std::size_t written = 0, kept = 0, bytes = 0;
  std::vector<int> tightTubes;  ///< indices of tubes that fold in a tight bend on this frame
};

/// Computes and writes every output of frameOutputs() atomically; with `skipExisting` the
/// files that exist are kept (and nothing is computed when all exist). `camera` is needed
/// when the scene's preview is enabled. Thread-safe: frames run in parallel. `interrupter`
/// is polled between the steps and inside the long ones (io::Interrupted: no file of this
/// frame is left half written; the files already renamed into place are complete).
FrameStats writeFrame(const Scene& s, const std::vector<morph::Timeline>& timelines, int frame,
                      const std::string& dir, bool skipExisting,
                      const preview::Camera* camera = nullptr,
                      io::Interrupter* interrupter = nullptr);

}  // namespace scene
