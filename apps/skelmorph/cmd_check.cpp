// skelmorph check SCENE [--json]: validate a scene and say what a run would write.
#include <iostream>

#include "app.h"
#include "skelmorph/scene/budget.h"
#include "skelmorph/scene/clearance.h"
#include "skelmorph/scene/deform.h"
#include "skelmorph/scene/evaluate.h"
#include "skelmorph/scene/frame_files.h"
#include "skelmorph/scene/run.h"
#include "skelmorph/scene/summary.h"

namespace skelmorph::app {
namespace {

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
      std::cout << scene::summaryJson(scene::summarize(s, args->path, frameBytes, p.deforms));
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