// The files of one frame: ONE list (frameOutputs) that drives writing (scene/outputs.h),
// `--skip-existing` and the records (scene/record.h), so that no output can be written
// without being checked, or the reverse.
#pragma once

#include <string>
#include <vector>

#include "skelmorph/io/names.h"
#include "skelmorph/scene/scene.h"

namespace skelmorph::scene {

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
    DeformMesh,       ///< deforms[index]'s mesh, in its file's format (skin::writeUserMesh)
  };
  Kind kind;
  int index = 0;          ///< into the scene's skeletons, tubes, convolutions or deforms
  std::string path;       ///< dir/NAME.####.EXT
  std::string name, ext;  ///< NAME and EXT of the path
};
inline constexpr io::NameTable<Output::Kind, 8> kOutputKindNames{
    {{Output::Kind::Curve, "curve"},
     {Output::Kind::TubeMesh, "tube"},
     {Output::Kind::ConvolutionVdb, "vdb"},
     {Output::Kind::ConvolutionMesh, "convolution_mesh"},
     {Output::Kind::PreviewExr, "preview_exr"},
     {Output::Kind::PreviewPasses, "preview_passes"},
     {Output::Kind::PreviewPng, "preview_png"},
     {Output::Kind::DeformMesh, "deform"}}};

/// `dir/NAME.####.EXT`: the pattern of an output's frame files, as DCC tools write it.
std::string framePattern(const std::string& dir, const std::string& name, const std::string& ext);

/// Every file one frame writes, in the order it writes them: curves, tubes, each
/// convolution's VDB then mesh, the deformed meshes, then the preview (only when
/// s.preview.enabled). Positions, normals, velocities and VDB transforms follow s.up. The
/// per-sequence point caches are scene/caches.h, written once every frame is.
std::vector<Output> frameOutputs(const Scene& s, const std::string& dir, int frame);

}  // namespace skelmorph::scene
