// What `skelmorph check --json` prints of a scene (docs/farm.md): its frames, output folder,
// every output's file-name pattern, the bytes a frame takes and each [[deform]]'s binding;
// one value for the command line and any other client (the farm script, the add-on).
#pragma once

#include <string>
#include <vector>

#include "skelmorph/scene/deform.h"
#include "skelmorph/scene/scene.h"
#include "skelmorph/skin/axial.h"

namespace skelmorph::scene {

/// A scene's summary. Paths and names are as the scene gives them (bytes, not checked UTF-8).
struct Summary {
  /// One file a frame writes: kind (kOutputKindNames), name, extension and its name pattern
  /// (framePattern: FOLDER/NAME.####.EXT).
  struct File {
    std::string kind, name, ext, pattern;
  };
  /// A [[deform]]'s mesh and what binding it found.
  struct Deform {
    std::string name, mesh;  ///< the table's name and its mesh file
    std::size_t faces = 0;   ///< the mesh's faces
    skin::AxialSummary binding;
  };
  std::string scene;  ///< the scene file's path as given
  int version = 1;    ///< the scene format's version
  double fps = 0;
  int first = 0, last = 0;   ///< the frame range, both included
  long long frames = 0;      ///< last - first + 1
  std::string folder;        ///< the [output] folder
  long long frameBytes = 0;  ///< bytes a frame takes while it is built (scene::frameBytes)
  std::vector<std::string> skeletons;
  std::vector<File> outputs;    ///< the files of one frame, in the order written
  std::vector<Deform> deforms;  ///< one per [[deform]], bound as a run binds it
};

/// The summary of `s` read from `path`, with `frameBytes` (scene::frameBytes) and `deforms`
/// (the prepared scene's bindings, one per [[deform]]; empty when the scene has none).
Summary summarize(const Scene& s, const std::string& path, double frameBytes,
                  const DeformBindings& deforms);

/// `summary` as the JSON object `check --json` prints: one field a line, numbers to 17
/// significant digits, strings by io::jsonString; "deforms" only when there are any.
std::string summaryJson(const Summary& summary);

}  // namespace skelmorph::scene
