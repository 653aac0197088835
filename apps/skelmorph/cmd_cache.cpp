// skelmorph cache SCENE --out DIR: the point caches of a sequence from its frame files (after
// a farm's chunked runs; `run` over every frame writes them itself).
#include <iostream>

#include "app.h"
#include "scene_arg.h"
#include "skelmorph/scene/caches.h"

namespace skelmorph::app {

void addCacheCommand(CLI::App& root) {
  struct Args {
    std::string scene, out;
    bool mdd = false, quiet = false, skipExisting = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = root.add_subcommand(
      "cache",
      "Assemble each tube's point cache (NAME.pc2, NAME.mdd) from a sequence's frame files");
  cmd->add_option("SCENE", args->scene, "scene file (.toml) whose frames are written")->required();
  cmd->add_option("--out", args->out, "the folder of the frame files, where the caches go")
      ->default_str("the scene's [output] folder");
  cmd->add_flag("--mdd", args->mdd, "also write NAME.mdd (as [output] mdd = true)");
  cmd->add_flag("--skip-existing", args->skipExisting,
                "keep the caches whose records say they were made from the frame files there "
                "now (and the scene's frame range, format and fps)");
  cmd->add_flag("--quiet", args->quiet, "print nothing but errors");
  cmd->footer(
      "The caches follow the frame files (their axes, their vertex order): any frame file is\n"
      "the base mesh. Every frame file of the scene must be there and current (its record\n"
      "matches the scene). Each cache gets a record, as frame files do.\n"
      "Example:\n  skelmorph cache scenes/fig5.toml --out out\n");
  cmd->callback([args]() {
    scene::Scene s = loadSceneArg(args->scene);
    if (args->mdd) s.mdd = true;
    const std::string dir = args->out.empty() ? s.folder : args->out;
    const scene::CacheStats n = scene::writeCaches(s, dir, args->skipExisting, signalInterrupter());
    if (!args->quiet)
      std::cerr << "skelmorph: " << n.written << " point cache(s) of frames " << s.first << "-"
                << s.last << " written in " << dir << ", " << n.kept << " kept, " << n.stale
                << " stale rewritten\n";
  });
}

}  // namespace skelmorph::app