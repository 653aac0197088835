// Scene files (TOML, version 1): skeletons with key curves on a timeline, their skins and
// outputs. Format reference: docs/scene-format.md. What a scene makes of a frame:
// scene/evaluate.h (curves, and a frame in memory), scene/frame_files.h (the files of a
// frame), scene/outputs.h (writing them), scene/run.h (the run), scene/budget.h,
// scene/preview.h.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "skelmorph/io/format.h"
#include "skelmorph/io/names.h"
#include "skelmorph/morph/axes.h"
#include "skelmorph/morph/error.h"
#include "skelmorph/morph/timeline.h"
#include "skelmorph/preview/render.h"
#include "skelmorph/skin/axial.h"
#include "skelmorph/skin/mesh_io.h"
#include "skelmorph/skin/tube.h"
#include "skelmorph/skin/user_mesh.h"
#include "skelmorph/vdb/convolution.h"

namespace skelmorph::scene {

/// A scene that cannot be used; the message starts with "file:line:column: " when a place
/// in the file is at fault (line() and column() are then > 0, 1-based).
class SceneError : public morph::Error {
 public:
  explicit SceneError(const std::string& what) : morph::Error(what) {}
  SceneError(const std::string& file, int line, int column, const std::string& what)
      : morph::Error(file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " +
                     what),
        line_(line),
        column_(column) {}
  int line() const { return line_; }
  int column() const { return column_; }

 private:
  int line_ = 0, column_ = 0;
};

struct Key {
  double frame = 0;
  std::vector<morph::Vec3> points;  ///< world units (the parent's local frame for children)
  morph::ScalarField twist;         ///< radians over normalised arc length
  bool closed = false;              ///< a loop (points.back() == points.front())
  int line = 0, column = 0;         ///< its [[skeleton.key]] table in the scene file (0: none)
};

/// What a run does about a skin passing through itself (scene/clearance.h): nothing, warn
/// (the default; `check` always reports), refuse the scene before writing, or pick the blend
/// choice (roll, twist mode, method) whose animation keeps clear.
enum class SelfIntersection { Ignore, Warn, Error, Avoid };
inline constexpr io::NameTable<SelfIntersection, 4> kSelfIntersectionNames{
    {{SelfIntersection::Ignore, "ignore"},
     {SelfIntersection::Warn, "warn"},
     {SelfIntersection::Error, "error"},
     {SelfIntersection::Avoid, "avoid"}}};

/// A blend shape of a skeleton ([[skeleton.shape]], docs/blend-shapes.md): a target curve
/// mixed into the skeleton's one key (the base, Blender's Basis) in intrinsic space, by a
/// weight animated over frames like a slider's keyframes, optionally masked along the curve.
struct Shape {
  std::string name;
  std::vector<morph::Vec3> points;  ///< resampled to the skeleton's samples
  morph::ScalarField twist;         ///< radians over normalised arc length
  /// The slider: values at frames (one: constant), between them linear or smooth (the
  /// fields' C1 monotone cubic), the end values held beyond.
  std::vector<double> weightFrames{0.0}, weightValues{0.0};
  morph::ScalarField::Interp weightInterp = morph::ScalarField::Interp::Linear;
  morph::ScalarField mask = morph::ScalarField::constant(1);  ///< along the arc length u
  int line = 0, column = 0;                                   ///< its table in the scene file
  /// The slider's value at `frame`.
  double weightAt(double frame) const;
};

struct Skeleton {
  std::string name;
  std::vector<Key> keys;
  std::vector<Shape> shapes;  ///< blend shapes (then exactly one key: the base)
  morph::TimelineOptions options;
  int parent = -1;      ///< index of the parent skeleton, -1 for none
  double attachAt = 0;  ///< normalised arc length on the parent
  bool writeCurve = true;
  SelfIntersection selfIntersection = SelfIntersection::Warn;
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
  vdb::ConvolutionOptions options;
  double adaptivity = 0;
  bool mesh = true;
};

/// An axial deformation ([[deform]], docs/deform.md, "In scenes"): the user's own mesh bound once
/// to a rest curve of a skeleton (skin::AxialBinding), following the skeleton's curve on every
/// frame; its files keep the input's topology, UVs and normals (skin::writeUserMesh).
struct Deform {
  std::string name;
  int skeleton = 0;
  std::string meshPath;               ///< the mesh file, resolved against the scene's folder
  std::optional<std::string> object;  ///< an OBJ object picked by name (none: the whole file)
  std::shared_ptr<const skin::UserMesh> mesh;  ///< read once, with the scene (world axes)
  std::string meshDigest;                      ///< 32 hex digits of the mesh file's bytes (records)
  std::uintmax_t meshBytes = 0;                ///< the mesh file's size (the memory budget)
  /// The rest: key `restKey` of the skeleton (its curve on that key's frame, as every frame's
  /// is computed), unless `restPoints` holds a curve file's points (`restFile`), resampled to
  /// the skeleton's samples.
  int restKey = 0;
  std::string restFile;
  std::vector<morph::Vec3> restPoints;
  skin::AxialOptions options;               ///< zone and falloff (world units)
  io::Format format = io::Format::Unknown;  ///< the mesh file's (its records hash it)
  /// The frame files' formats (kDeformFormatNames), in the order `formats` lists them; without
  /// `formats`, the one of `format` or, without it, the mesh file's own.
  std::vector<io::Format> frames;
  /// The point caches: without `formats` (listed false) a PC2, and an MDD with [output] mdd;
  /// with `formats`, those it lists (`formats = ["pc2"]`: the cache alone).
  bool listed = false, pc2 = true, mdd = false;
  int line = 0, column = 0;  ///< its table in the scene file
};

/// The names a [[deform]]'s `format` takes, the frame files' formats: those a user mesh is
/// written in (skin::kUserMeshFormats; skin::writeUserMeshAs writes any of them, whatever the
/// mesh file's own, but what skin::requireCarried refuses).
inline constexpr const auto& kDeformFormatNames = skin::kUserMeshFormats;
/// The point caches a [[deform]]'s `formats` names.
inline constexpr io::NameTable<io::Format, 2> kPointCacheNames{
    {{io::Format::Pc2, "pc2"}, {io::Format::Mdd, "mdd"}}};
/// The names a [[deform]]'s `formats` takes: the frame files' (kDeformFormatNames), then the
/// point caches' (kPointCacheNames).
inline constexpr auto kDeformOutputNames = [] {
  io::NameTable<io::Format, kDeformFormatNames.size() + kPointCacheNames.size()> t{};
  std::size_t k = 0;
  for (const auto& e : kDeformFormatNames)
    t[k++] = e;
  for (const auto& e : kPointCacheNames)
    t[k++] = e;
  return t;
}();

struct Preview {
  bool enabled = false;           ///< [preview] enabled; `run --preview` / `--no-preview` override
  std::string name = "preview";   ///< files NAME.####.exr / .png, NAME.sheet.png, NAME.figure.png
  preview::RenderOptions render;  ///< width, height, samples
  bool curves = true;             ///< draw the skeleton curves over the render
  std::optional<preview::Camera> camera;  ///< given, or framed on the whole sequence
  int sheet = 0;                          ///< frames in the contact sheet (0: none)
  int figure = 0;                         ///< curves of this many times in one image (0: none)
};

/// The names `[output] curves` and `meshes` take ("none": no curve files).
inline constexpr io::NameTable<io::Format, 3> kCurveFormatNames{
    {{io::Format::Obj, "obj"}, {io::Format::Xyz, "xyz"}, {io::Format::Unknown, "none"}}};
inline constexpr io::NameTable<io::Format, 4> kMeshFormatNames{{{io::Format::Obj, "obj"},
                                                                {io::Format::Ply, "ply"},
                                                                {io::Format::Off, "off"},
                                                                {io::Format::Stl, "stl"}}};

struct Scene {
  std::string path;  ///< for messages
  double fps = 24;
  int first = 1, last = 48;
  std::string folder = "out";       ///< output folder, relative to the working directory
  std::string curveFormat = "obj";  ///< "obj", "xyz" or "none"
  std::string meshFormat = "obj";   ///< "obj", "ply", "off" or "stl"
  bool vdb = true;
  morph::UpAxis up = morph::UpAxis::Z;  ///< [output] up_axis: every written file follows it
  bool mdd = false;                     ///< [output] mdd: also NAME.mdd beside each NAME.pc2
  skin::Precision precision = skin::Precision::Float;  ///< [output] precision: PLY positions
  std::string velocity = "velocity";  ///< [output] velocity: the .vdb's vec3s grid name
  std::vector<Skeleton> skeletons;    ///< in dependency order: parents before children
  std::vector<Tube> tubes;
  std::vector<Convolution> convolutions;
  std::vector<Deform> deforms;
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

/// The deepest parent chain a scene may have (ancestors of one skeleton).
inline constexpr std::size_t kMaxHierarchyDepth = 1000;

/// Parses and validates a scene. `name` is used in messages, `baseDir` resolves key files.
/// Throws SceneError naming file:line:column and what was expected.
Scene parse(const std::string& text, const std::string& name, const std::string& baseDir,
            const Limits& limits = {});
/// The largest scene file read (bytes); long curves belong in key files.
inline constexpr std::uintmax_t kMaxSceneBytes = std::uintmax_t(64) << 20;

/// Reads and parses a scene file.
Scene load(const std::string& path, const Limits& limits = {});

/// The embedded demo: scenes/fig5.toml as it stood at configure time, the paper's figure 5
/// (a segment becoming a spiral) with a tube and a convolution skin.
const char* demoScene();

}  // namespace skelmorph::scene