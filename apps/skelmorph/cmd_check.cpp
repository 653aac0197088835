// skelmorph check SCENE [--json]: validate a scene and say what a run would write.
#include <cstdio>
#include <iostream>
#include <sstream>

#include "app.h"
#include "skelmorph/scene/budget.h"
#include "skelmorph/scene/clearance.h"
#include "skelmorph/scene/deform.h"
#include "skelmorph/scene/evaluate.h"
#include "skelmorph/scene/frame_files.h"
#include "skelmorph/scene/run.h"

namespace skelmorph::app {
namespace {

// The length of the well-formed UTF-8 sequence at text[i] (1 to 4), or 0 when the byte there
// starts none (a stray byte, an overlong form, a surrogate, past U+10FFFF).
std::size_t utf8Length(const std::string& text, std::size_t i) {
  const auto at = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char b = at(i);
  if (b < 0x80) return 1;
  const std::size_t n = b >= 0xc2 && b <= 0xdf   ? 2
                        : b >= 0xe0 && b <= 0xef ? 3
                        : b >= 0xf0 && b <= 0xf4 ? 4
                                                 : 0;
  if (n == 0 || i + n > text.size()) return 0;
  for (std::size_t k = 1; k < n; ++k)
    if ((at(i + k) & 0xc0) != 0x80) return 0;
  const unsigned char c = at(i + 1);
  if ((b == 0xe0 && c < 0xa0) || (b == 0xed && c >= 0xa0) || (b == 0xf0 && c < 0x90) ||
      (b == 0xf4 && c >= 0x90))
    return 0;
  return n;
}

// A JSON string literal (RFC 8259: quote, backslash and control characters escaped). A byte
// that is not part of well-formed UTF-8 (a path is bytes) is written \udcXX, the lone
// surrogate of Python's "surrogateescape": the output is always valid JSON, and
// os.fsencode(json.loads(...)) gives the path's bytes back.
std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (std::size_t i = 0; i < text.size();) {
    const char c = text[i];
    const auto u = static_cast<unsigned char>(c);
    const std::size_t n = utf8Length(text, i);
    char buf[8];
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20 || n == 0) {
      if (u < 0x20)
        std::snprintf(buf, sizeof buf, "\\u%04x", u);
      else
        std::snprintf(buf, sizeof buf, "\\udc%02x", u);
      out += buf;
    } else {
      out.append(text, i, n);
      i += n;
      continue;
    }
    ++i;
  }
  return out + "\"";
}

// A blend shape: its slider's keys and its mask, as the scene gives them.
void printShape(const scene::Shape& sh) {
  std::cout << "  shape " << sh.name << ": weight";
  if (sh.weightFrames.size() == 1) {
    std::cout << " " << sh.weightValues[0];
  } else {
    for (std::size_t k = 0; k < sh.weightFrames.size(); ++k)
      std::cout << (k ? ", " : " ") << sh.weightValues[k] << " at frame " << sh.weightFrames[k];
    std::cout << " (" << io::nameOf(morph::kFieldInterpNames, sh.weightInterp) << ")";
  }
  const morph::ScalarField& m = sh.mask;
  if (m.position.size() > 1 || m.value[0] != 1) {
    std::cout << ", mask";
    for (std::size_t k = 0; k < m.value.size(); ++k)
      std::cout << (k ? ", " : " ") << m.value[k] << " at u " << m.position[k];
  }
  std::cout << "\n";
}

// Each [[deform]]'s binding (scene::describeBinding).
void printDeforms(const scene::Scene& s, const scene::DeformBindings& b) {
  for (std::size_t i = 0; i < s.deforms.size(); ++i)
    for (const std::string& line : scene::describeBinding(s, s.deforms[i], *b[i]))
      std::cout << line << "\n";
}

// The same as JSON fields: the summary's counts and the first vertices of each kind.
void printDeformsJson(const scene::Scene& s, const scene::DeformBindings& b, std::ostream& o) {
  auto places = [&](const std::vector<skin::AxialPlace>& first) {
    o << "[";
    for (std::size_t k = 0; k < first.size(); ++k)
      o << (k ? ", " : "") << "{\"vertex\": " << first[k].vertex << ", \"arc\": " << first[k].arc
        << ", \"distance\": " << first[k].distance << ", \"other\": " << first[k].other << "}";
    o << "]";
  };
  o << ",\n  \"deforms\": [";
  for (std::size_t i = 0; i < s.deforms.size(); ++i) {
    const skin::AxialSummary& m = b[i]->binding.vertices().summary();
    o << (i ? "," : "") << "\n    {\"name\": " << quoted(s.deforms[i].name)
      << ", \"mesh\": " << quoted(s.deforms[i].meshPath) << ", \"vertices\": " << m.vertices
      << ", \"faces\": " << s.deforms[i].mesh->faceCount() << ", \"ambiguous\": " << m.ambiguous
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

// One JSON object a line of fields, for the farm script and other tools (docs/farm.md).
void printJson(const scene::Scene& s, const std::string& path, double frameBytes,
               const scene::DeformBindings& deforms) {
  std::ostringstream o;
  o.precision(17);
  o << "{\n  \"scene\": " << quoted(path) << ",\n  \"version\": 1,\n  \"fps\": " << s.fps
    << ",\n  \"first\": " << s.first << ",\n  \"last\": " << s.last
    << ",\n  \"frames\": " << (s.last - s.first + 1) << ",\n  \"folder\": " << quoted(s.folder)
    << ",\n  \"frame_bytes\": " << static_cast<long long>(frameBytes) << ",\n  \"skeletons\": [";
  for (std::size_t i = 0; i < s.skeletons.size(); ++i)
    o << (i ? ", " : "") << quoted(s.skeletons[i].name);
  o << "],\n  \"outputs\": [";
  const std::vector<scene::Output> outputs = scene::frameOutputs(s, s.folder, s.first);
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const scene::Output& out = outputs[i];
    o << (i ? "," : "")
      << "\n    {\"kind\": " << quoted(io::nameOf(scene::kOutputKindNames, out.kind))
      << ", \"name\": " << quoted(out.name) << ", \"ext\": " << quoted(out.ext)
      << ", \"pattern\": " << quoted(scene::framePattern(s.folder, out.name, out.ext)) << "}";
  }
  o << (outputs.empty() ? "" : "\n  ") << "]";
  if (!s.deforms.empty()) printDeformsJson(s, deforms, o);
  o << "\n}\n";
  std::cout << o.str();
}

}  // namespace

void addCheckCommand(CLI::App& root) {
  struct Args {
    std::string path;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = root.add_subcommand("check", "Validate a scene and print what a run would write");
  cmd->add_option("SCENE", args->path, "scene file (.toml)")->required();
  cmd->add_flag("--json", args->json,
                "print a JSON summary instead: frame range, fps, folder, every output's name "
                "pattern, the bytes a frame takes");
  cmd->footer(
      "Example:\n  skelmorph check scenes/fig5.toml\n  skelmorph check scenes/fig5.toml --json\n");
  cmd->callback([args]() {
    scene::Scene s = scene::load(args->path);
    // Encodes every key: bad curves fail here, before any run.
    scene::Timelines timelines = scene::buildTimelines(s, signalInterrupter());
    const double frameBytes = scene::frameBytes(s, timelines);
    if (args->json) {
      // The deforms bound as a run binds them: after its "avoid" choices.
      const scene::PreparedScene p = s.deforms.empty() ? scene::PreparedScene{} : scene::prepare(s);
      printJson(s, args->path, frameBytes, p.deforms);
      return;
    }
    // What run would choose for skeletons that avoid self-intersection, then every frame's
    // contacts (a run warns of them, or refuses the scene for "error").
    // A stop (Ctrl-C) ends the search within milliseconds: exit 130 or 143, nothing printed.
    const std::vector<std::string> avoided =
        scene::avoidSelfIntersections(s, timelines, signalInterrupter());
    const std::vector<scene::SkinContact> contacts =
        scene::rangeContacts(s, timelines, s.first, s.last, signalInterrupter());
    const scene::DeformBindings deforms = scene::bindDeforms(s, timelines);
    std::cout << args->path << ": valid, version 1\n"
              << "frames " << s.first << "-" << s.last << " at " << s.fps << " fps ("
              << (s.last - s.first + 1) << " frames), output folder " << s.folder << "\n";
    for (const auto& sk : s.skeletons) {
      std::cout << "skeleton " << sk.name << ": " << sk.keys.size() << " key(s) at frames";
      for (const auto& k : sk.keys)
        std::cout << " " << k.frame;
      std::cout << ", " << scene::pointCount(sk) << " points, method "
                << io::nameOf(morph::kMethodNames, sk.options.blend.method)
                << (sk.parent >= 0 ? ", child of " + s.skeletons[sk.parent].name : "") << "\n";
      for (const scene::Shape& sh : sk.shapes)
        printShape(sh);
    }
    for (const auto& t : s.tubes)
      std::cout << "tube " << t.name << " on " << s.skeletons[t.skeleton].name << ": "
                << t.options.profile.size() << " sides\n";
    for (const auto& c : s.convolutions)
      std::cout << "convolution " << c.name << ": " << c.skeletons.size() << " skeleton(s), voxel "
                << c.options.voxelSize << "\n";
    printDeforms(s, deforms);
    const std::size_t perFrame = scene::frameOutputs(s, s.folder, s.first).size();
    for (const std::string& line : avoided)
      std::cout << line << "\n";
    for (const scene::SkinContact& c : contacts)
      std::cout << "self-intersection: " << scene::describe(c)
                << (c.policy == scene::SelfIntersection::Error ? " [error: run refuses the scene]"
                                                               : "")
                << "\n";
    if (contacts.empty() && !(s.tubes.empty() && s.convolutions.empty()))
      std::cout << "no skin passes through itself on frames " << s.first << "-" << s.last << "\n";
    std::cout << "a run writes " << perFrame << " file(s) a frame, "
              << perFrame * std::size_t(s.last - s.first + 1) << " in all, named NAME.####.EXT\n"
              << "a frame takes about " << scene::describeBytes(frameBytes)
              << " of memory while it is built\n";
  });
}

}  // namespace skelmorph::app