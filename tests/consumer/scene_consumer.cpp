// One frame of the embedded demo (scenes/fig5.toml) into a folder, through the scene library.
// Usage: scene_consumer DIR FRAME; prints every file the frame writes, one a line, and exits
// 1 when writeFrame wrote another number of files than frameOutputs lists.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>

#include <skelmorph/scene/evaluate.h>
#include <skelmorph/scene/outputs.h>
#include <skelmorph/scene/scene.h>

using namespace skelmorph;

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: scene_consumer DIR FRAME\n");
    return 2;
  }
  try {
    const std::string dir = argv[1];
    const int frame = std::atoi(argv[2]);
    const scene::Scene s = scene::parse(scene::demoScene(), "demo", ".");
    const scene::Timelines timelines = scene::buildTimelines(s);
    std::filesystem::create_directories(dir);
    const scene::FrameStats stats = scene::writeFrame(s, timelines, frame, dir, false);
    const std::vector<scene::Output> outputs = scene::frameOutputs(s, dir, frame);
    for (const scene::Output& o : outputs)
      std::printf("%s\n", o.path.c_str());
    if (stats.written != outputs.size()) {
      std::fprintf(stderr, "wrote %zu files of %zu\n", stats.written, outputs.size());
      return 1;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "scene_consumer: %s\n", e.what());
    return 1;
  }
  return 0;
}
