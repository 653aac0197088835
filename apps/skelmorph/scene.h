// Scene files (TOML, version 1): skeletons with key curves on a timeline, their skins and
// outputs. Format reference: docs/scene-format.md.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "morph/error.h"
#include "morph/timeline.h"
#include "skin/convolution.h"
#include "skin/render.h"
#include "skin/tube.h"

namespace scene {

/// A scene that cannot be used; the message starts with "file:line:column: ".
class SceneError : public morph::Error {
 public:
  explicit SceneError(const std::string& what) : morph::Error(what) {}
};

struct Key {
  double frame = 0;
  std::vector<morph::Vec3> points;  ///< world units (the parent's local frame for children)
  morph::ScalarField twist;         ///< radians over normalised arc length
};

struct Skeleton {
  std::string name;
  std::vector<Key> keys;
  morph::TimelineOptions options;
  int parent = -1;      ///< index of the parent skeleton, -1 for none
  double attachAt = 0;  ///< normalised arc length on the parent
  bool writeCurve = true;
};

/// The point count of the skeleton's curve on every frame: `samples`, or key 0's count.
inline std::size_t pointCount(const Skeleton& sk) {
  return sk.options.samples ? std::size_t(sk.options.samples) : sk.keys[0].points.size();
}

struct Tube {
  std::string name;
  int skeleton = 0;
  skin::TubeOptions options;
};

struct Convolution {
  std::string name;
  std::vector<int> skeletons;
  morph::ScalarField radius;
  skin::ConvolutionOptions options;
  double adaptivity = 0;
  bool mesh = true;
};

struct Preview {
  bool enabled = false;          ///< [preview] enabled; `run --preview` / `--no-preview` override
  std::string name = "preview";  ///< files NAME.####.exr / .png, NAME.sheet.png, NAME.figure.png
  skin::RenderOptions render;    ///< width, height, samples
  bool curves = true;            ///< draw the skeleton curves over the render
  std::optional<skin::Camera> camera;  ///< given, or framed on the whole sequence
  int sheet = 0;                       ///< frames in the contact sheet (0: none)
  int figure = 0;                      ///< curves of this many times in one image (0: none)
};

struct Scene {
  std::string path;  ///< for messages
  double fps = 24;
  int first = 1, last = 48;
  std::string folder = "out";       ///< output folder, relative to the working directory
  std::string curveFormat = "obj";  ///< "obj", "xyz" or "none"
  std::string meshFormat = "obj";   ///< "obj", "ply", "off" or "stl"
  bool vdb = true;
  std::vector<Skeleton> skeletons;  ///< in dependency order: parents before children
  std::vector<Tube> tubes;
  std::vector<Convolution> convolutions;
  Preview preview;
};

/// What a scene may ask for, checked while it is read, before anything that large is made.
struct Limits {
  /// Points of every key curve of the scene (as given or generated, and again once resampled
  /// to `samples`). A run peaks at about 190 bytes a key point: 5e7 is about 9.5 GiB.
  long long keyPoints = 50'000'000;
  /// Triangles of all the tubes of one frame (skin::TubeOptions::maxTriangles, about 8 GiB).
  double frameTriangles = 2e8;
};

/// Parses and validates a scene. `name` is used in messages, `baseDir` resolves key files.
/// Throws SceneError naming file:line:column and what was expected.
Scene parse(const std::string& text, const std::string& name, const std::string& baseDir,
            const Limits& limits = {});
/// The largest scene file read (bytes); long curves belong in key files.
inline constexpr std::uintmax_t kMaxSceneBytes = std::uintmax_t(64) << 20;

/// Reads and parses a scene file.
Scene load(const std::string& path, const Limits& limits = {});

/// The embedded demo: the paper's figure 5 (a segment becoming a spiral) with a tube and a
/// convolution skin.
const char* demoScene();

/// The skeleton curves of every skeleton at `frame` (hierarchy applied), in scene order.
std::vector<morph::Curve> evaluate(const Scene& s, const std::vector<morph::Timeline>& timelines,
                                   double frame);
/// One timeline per skeleton (keys encoded once).
std::vector<morph::Timeline> buildTimelines(const Scene& s);

/// `dir/NAME.####.EXT` for a frame.
std::string frameName(const std::string& dir, const std::string& name, int frame,
                      const std::string& ext);
/// The files one frame writes, in a fixed order.
std::vector<std::string> frameFiles(const Scene& s, const std::string& dir, int frame);

struct FrameStats {
  std::size_t written = 0, kept = 0, bytes = 0;
  std::vector<int> tightTubes;  ///< indices of tubes that fold in a tight bend on this frame
};
/// Computes and writes every output of one frame (atomically); with `skipExisting` the files
/// that exist are kept. Thread-safe: frames run in parallel.
/// With `camera`, the preview of the frame is rendered and written too.
FrameStats writeFrame(const Scene& s, const std::vector<morph::Timeline>& timelines, int frame,
                      const std::string& dir, bool skipExisting,
                      const skin::Camera* camera = nullptr);

/// About how many bytes one frame takes while it is built and written: its curves, tubes,
/// convolution grids and meshes and preview, the largest over the key frames. `run` keeps
/// no more frames in flight than the machine's memory holds.
double frameBytes(const Scene& s, const std::vector<morph::Timeline>& timelines);

/// The preview camera: the scene's, or one framed on the bounds of every frame's curves
/// (widened by the largest skin radius), fixed for the whole sequence.
skin::Camera previewCamera(const Scene& s, const std::vector<morph::Timeline>& timelines);

/// Renders one frame's skins (tubes, convolution surfaces) and, if asked, its curves.
skin::Image renderFrame(const Scene& s, const std::vector<morph::Timeline>& timelines, int frame,
                        const skin::Camera& camera, const skin::RenderOptions& options);

/// The contact sheet (`preview.sheet` evenly spaced frames, quarter size, numbered) and the
/// figure (`preview.figure` curves from dark blue to yellow), written into `dir`.
std::size_t writeSheets(const Scene& s, const std::vector<morph::Timeline>& timelines,
                        const std::string& dir, const skin::Camera& camera);

}  // namespace scene
