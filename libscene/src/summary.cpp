// A scene's summary for `check --json` (summary.h).
#include "skelmorph/scene/summary.h"

#include <sstream>

#include "skelmorph/io/names.h"
#include "skelmorph/io/text.h"
#include "skelmorph/scene/frame_files.h"

namespace skelmorph::scene {
namespace {

using io::jsonString;

// The deforms as JSON fields: the binding's counts and the first vertices of each kind.
void deformsJson(const std::vector<Summary::Deform>& deforms, std::ostream& o) {
  auto places = [&](const std::vector<skin::AxialPlace>& first) {
    o << "[";
    for (std::size_t k = 0; k < first.size(); ++k)
      o << (k ? ", " : "") << "{\"vertex\": " << first[k].vertex << ", \"arc\": " << first[k].arc
        << ", \"distance\": " << first[k].distance << ", \"other\": " << first[k].other << "}";
    o << "]";
  };
  o << ",\n  \"deforms\": [";
  for (std::size_t i = 0; i < deforms.size(); ++i) {
    const skin::AxialSummary& m = deforms[i].binding;
    o << (i ? "," : "") << "\n    {\"name\": " << jsonString(deforms[i].name)
      << ", \"mesh\": " << jsonString(deforms[i].mesh) << ", \"vertices\": " << m.vertices
      << ", \"faces\": " << deforms[i].faces << ", \"ambiguous\": " << m.ambiguous
      << ", \"ambiguous_first\": ";
    places(m.ambiguousFirst);
    o << ", \"folded\": " << m.folded << ", \"folded_first\": ";
    places(m.foldedFirst);
    o << ", \"before_start\": " << m.beforeStart << ", \"after_end\": " << m.afterEnd
      << ", \"off_plane\": " << m.offPlane << ", \"still\": " << m.still
      << ", \"partial\": " << m.partial << ", \"max_distance\": " << m.maxDistance << "}";
  }
  o << "\n  ]";
}

}  // namespace

Summary summarize(const Scene& s, const std::string& path, double frameBytes,
                  const DeformBindings& deforms) {
  Summary out;
  out.scene = path;
  out.fps = s.fps;
  out.first = s.first;
  out.last = s.last;
  out.frames = static_cast<long long>(s.last) - s.first + 1;
  out.folder = s.folder;
  out.frameBytes = static_cast<long long>(frameBytes);
  for (const Skeleton& sk : s.skeletons)
    out.skeletons.push_back(sk.name);
  for (const Output& o : frameOutputs(s, s.folder, s.first))
    out.outputs.push_back({std::string(io::nameOf(kOutputKindNames, o.kind)), o.name, o.ext,
                           framePattern(s.folder, o.name, o.ext)});
  for (std::size_t i = 0; i < s.deforms.size() && i < deforms.size(); ++i)
    out.deforms.push_back({s.deforms[i].name, s.deforms[i].meshPath, s.deforms[i].mesh->faceCount(),
                           deforms[i]->binding.vertices().summary()});
  return out;
}

std::string summaryJson(const Summary& m) {
  std::ostringstream o;
  o.precision(17);
  o << "{\n  \"scene\": " << jsonString(m.scene) << ",\n  \"version\": " << m.version
    << ",\n  \"fps\": " << m.fps << ",\n  \"first\": " << m.first << ",\n  \"last\": " << m.last
    << ",\n  \"frames\": " << m.frames << ",\n  \"folder\": " << jsonString(m.folder)
    << ",\n  \"frame_bytes\": " << m.frameBytes << ",\n  \"skeletons\": [";
  for (std::size_t i = 0; i < m.skeletons.size(); ++i)
    o << (i ? ", " : "") << jsonString(m.skeletons[i]);
  o << "],\n  \"outputs\": [";
  for (std::size_t i = 0; i < m.outputs.size(); ++i) {
    const Summary::File& f = m.outputs[i];
    o << (i ? "," : "") << "\n    {\"kind\": " << jsonString(f.kind)
      << ", \"name\": " << jsonString(f.name) << ", \"ext\": " << jsonString(f.ext)
      << ", \"pattern\": " << jsonString(f.pattern) << "}";
  }
  o << (m.outputs.empty() ? "" : "\n  ") << "]";
  if (!m.deforms.empty()) deformsJson(m.deforms, o);
  o << "\n}\n";
  return o.str();
}

}  // namespace skelmorph::scene
