// Fuzz target: the scene parser and validator on arbitrary bytes, then, for a scene it
// accepts, the timelines and the skeleton curves of the first and last frames. Anything but
// a morph::Error (SceneError and the library's errors derive from it) is a bug, and so are a
// curve that is not finite and two outputs of a frame with the same file name.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "skelmorph/io/error.h"
#include "skelmorph/morph/error.h"
#include "skelmorph/scene/evaluate.h"
#include "skelmorph/scene/outputs.h"

using namespace skelmorph;

#ifndef SKELMORPH_FUZZ_DATA
#define SKELMORPH_FUZZ_DATA "."
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    // Small scenes only: the limits themselves are tested apart, and a fuzzer's inputs should
    // run in milliseconds.
    scene::Limits limits;
    limits.keyPoints = 100000;
    const scene::Scene s = scene::parse(text, "fuzz.toml", SKELMORPH_FUZZ_DATA, limits);
    // Loops of several keys blend through a continuation over t (many closures each,
    // morph::closeChain, halving its steps through the closure's folds): under the sanitizers
    // and the fuzzer's coverage ring_trefoil.toml of scenes/ takes 48 s to prepare, and 8 s
    // at 12 points, past or near the 20 s timeout (0.5 s in a release build). They are parsed
    // and validated here, not blended; the closure is tested apart (Closure.*, also in the
    // sanitizer build).
    for (const scene::Skeleton& sk : s.skeletons)
      if (sk.options.blend.closed && sk.keys.size() > 1) return 0;
    const scene::Timelines timelines = scene::buildTimelines(s);
    for (int frame : {s.first, s.last}) {
      for (const morph::Curve& c : scene::evaluate(s, timelines, frame))
        for (const morph::Vec3& p : c.points)
          if (!p.allFinite()) std::abort();
      std::vector<std::string> files;
      for (const scene::Output& o : scene::frameOutputs(s, "out", frame))
        files.push_back(o.path);
      std::sort(files.begin(), files.end());
      if (std::adjacent_find(files.begin(), files.end()) != files.end()) std::abort();
    }
  } catch (const io::InputError&) {  // bad input, said so: fine
  }
  return 0;
}
