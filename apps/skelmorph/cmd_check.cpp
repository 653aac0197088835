// skelmorph check SCENE: validate a scene and say what a run would write.
#include <iostream>

#include "app.h"
#include "scene/budget.h"
#include "scene/evaluate.h"
#include "scene/outputs.h"

namespace app {

void addCheckCommand(CLI::App& root) {
  auto path = std::make_shared<std::string>();
  CLI::App* cmd = root.add_subcommand("check", "Validate a scene and print what a run would write");
  cmd->add_option("SCENE", *path, "scene file (.toml)")->required();
  cmd->footer("Example:\n  skelmorph check scenes/fig5.toml\n");
  cmd->callback([path]() {
    const scene::Scene s = scene::load(*path);
    // Encodes every key: bad curves fail here, before any run.
    const std::vector<morph::Timeline> timelines = scene::buildTimelines(s);
    std::cout << *path << ": valid, version 1\n"
              << "frames " << s.first << "-" << s.last << " at " << s.fps << " fps ("
              << (s.last - s.first + 1) << " frames), output folder " << s.folder << "\n";
    for (const auto& sk : s.skeletons) {
      std::cout << "skeleton " << sk.name << ": " << sk.keys.size() << " key(s) at frames";
      for (const auto& k : sk.keys)
        std::cout << " " << k.frame;
      std::cout << ", " << scene::pointCount(sk) << " points, method "
                << (sk.options.blend.method == morph::Method::Q ? "q" : "a")
                << (sk.parent >= 0 ? ", child of " + s.skeletons[sk.parent].name : "") << "\n";
    }
    for (const auto& t : s.tubes)
      std::cout << "tube " << t.name << " on " << s.skeletons[t.skeleton].name << ": "
                << t.options.profile.size() << " sides\n";
    for (const auto& c : s.convolutions)
      std::cout << "convolution " << c.name << ": " << c.skeletons.size() << " skeleton(s), voxel "
                << c.options.voxelSize << "\n";
    const std::size_t perFrame = scene::frameOutputs(s, s.folder, s.first).size();
    std::cout << "a run writes " << perFrame << " file(s) a frame, "
              << perFrame * std::size_t(s.last - s.first + 1) << " in all, named NAME.####.EXT\n"
              << "a frame takes about " << gib(scene::frameBytes(s, timelines))
              << " of memory while it is built\n";
  });
}

}  // namespace app
