// Records of what made each output (scene/record.h): the hash of an output changes with
// what its bytes depend on and with nothing else, and recordState() tells a file that is
// current from one that is missing or stale.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "skelmorph/scene/outputs.h"
#include "skelmorph/scene/record.h"
#include "skelmorph/scene/scene.h"

using namespace skelmorph;

namespace fs = std::filesystem;

namespace {

// Two skeletons (a child on "arm"), a tube on each, a convolution of "arm".
std::string sceneText(const std::map<std::string, std::string>& edits = {}) {
  auto get = [&](const std::string& k, const std::string& v) {
    const auto it = edits.find(k);
    return it == edits.end() ? v : it->second;
  };
  return "version = 1\n[timeline]\nframes = " + get("frames", "[1, 5]") +
         "\nfps = " + get("fps", "24") + "\n[output]\nfolder = " + get("folder", "\"out\"") +
         "\nmeshes = " + get("meshes", "\"obj\"") + "\n" +
         "[[skeleton]]\nname = \"arm\"\nsamples = " + get("samples", "12") +
         "\n  [[skeleton.key]]\n  frame = 1\n  line = { from = [0, 0, 0], to = " +
         get("to", "[0, 0, 2]") +
         " }\n  [[skeleton.key]]\n  frame = 5\n  arc = { radius = 1.0, angle = 2.0 }\n"
         "[[skeleton]]\nname = \"hand\"\nparent = \"arm\"\nat = " +
         get("at", "1.0") +
         "\n  [[skeleton.key]]\n  frame = 1\n  line = { from = [0, 0, 0], to = [0.5, 0, 0], "
         "samples = 5 }\n"
         "[[tube]]\nname = \"arm_tube\"\nskeleton = \"arm\"\nradius = " +
         get("radius", "0.1") +
         "\n[[tube]]\nname = \"hand_tube\"\nskeleton = \"hand\"\nradius = 0.05\n"
         "[[convolution]]\nname = \"blob\"\nskeletons = [\"arm\"]\nradius = 0.2\nvoxel = " +
         get("voxel", "0.1") + "\n";
}

// The hash of every output of frame 3, by file name.
std::map<std::string, std::string> hashes(const std::map<std::string, std::string>& edits = {},
                                          int frame = 3) {
  const scene::Scene s = scene::parse(sceneText(edits), "s.toml", ".");
  const scene::RecordHasher h(s);
  std::map<std::string, std::string> out;
  for (const scene::Output& o : scene::frameOutputs(s, "dir", frame))
    out[fs::path(o.path).filename().string()] = h.hash(o, frame);
  return out;
}

// The files (named as in the base scene) whose hash differs in the edited one; outputs are
// compared in frameOutputs() order, since an edit may change the extensions.
std::set<std::string> changed(const std::map<std::string, std::string>& edits) {
  auto ordered = [](const std::map<std::string, std::string>& e) {
    const scene::Scene s = scene::parse(sceneText(e), "s.toml", ".");
    const scene::RecordHasher h(s);
    std::vector<std::pair<std::string, std::string>> out;
    for (const scene::Output& o : scene::frameOutputs(s, "dir", 3))
      out.emplace_back(fs::path(o.path).filename().string(), h.hash(o, 3));
    return out;
  };
  const auto a = ordered({}), b = ordered(edits);
  std::set<std::string> out;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i)
    if (a[i].second != b[i].second) out.insert(a[i].first);
  return out;
}

}  // namespace

TEST(Record, HashFollowsWhatTheFileDependsOn) {
  const std::set<std::string> all = {"arm.0003.obj",       "hand.0003.obj", "arm_tube.0003.obj",
                                     "hand_tube.0003.obj", "blob.0003.vdb", "blob.0003.obj"};
  ASSERT_EQ(hashes().size(), all.size());
  EXPECT_EQ(hashes(), hashes()) << "the hash is deterministic";
  EXPECT_EQ(hashes().at("arm.0003.obj").size(), 32u);
  // Not in the hash: the output folder, the frame range (no preview), the scene's path.
  EXPECT_TRUE(changed({{"folder", "\"elsewhere\""}}).empty());
  EXPECT_TRUE(changed({{"frames", "[1, 9]"}}).empty());
  // A tube's radius: that tube alone.
  EXPECT_EQ(changed({{"radius", "0.2"}}), (std::set<std::string>{"arm_tube.0003.obj"}));
  // The voxel size: the convolution's two files.
  EXPECT_EQ(changed({{"voxel", "0.09"}}),
            (std::set<std::string>{"blob.0003.vdb", "blob.0003.obj"}));
  // The fps: the VDB alone (its velocity grid is per second).
  EXPECT_EQ(changed({{"fps", "30"}}), (std::set<std::string>{"blob.0003.vdb"}));
  // The mesh format: every mesh, not the curves or the VDB.
  EXPECT_EQ(changed({{"meshes", "\"ply\""}}),
            (std::set<std::string>{"arm_tube.0003.obj", "hand_tube.0003.obj", "blob.0003.obj"}));
  // Where the child sits on its parent: the child and its tube.
  EXPECT_EQ(changed({{"at", "0.5"}}),
            (std::set<std::string>{"hand.0003.obj", "hand_tube.0003.obj"}));
  // The parent's key points or its samples: everything (the child hangs on the parent).
  EXPECT_EQ(changed({{"to", "[0, 0, 2.5]"}}), all);
  EXPECT_EQ(changed({{"samples", "13"}}), all);
  // Another frame: another hash.
  EXPECT_NE(hashes({}, 3).at("arm.0003.obj"), hashes({}, 4).at("arm.0004.obj"));
}

TEST(Record, StateOfAFile) {
  std::string t = (fs::temp_directory_path() / "skelmorph-record.XXXXXX").string();
  const fs::path dir = ::mkdtemp(t.data());
  const std::string file = (dir / "a.0001.obj").string();
  EXPECT_EQ(scene::recordPath(file), (dir / ".skelmorph" / "a.0001.obj.record").string());
  EXPECT_EQ(scene::recordState(file, "h1"), scene::RecordState::Missing);
  std::ofstream(file) << "v 0 0 0\n";
  EXPECT_EQ(scene::recordState(file, "h1"), scene::RecordState::Stale) << "no record";
  scene::writeRecord(file, "h1");
  EXPECT_EQ(scene::recordState(file, "h1"), scene::RecordState::Current);
  EXPECT_EQ(scene::recordState(file, "h2"), scene::RecordState::Stale) << "another hash";
  std::ofstream(file, std::ios::app) << "v 1 0 0\n";
  EXPECT_EQ(scene::recordState(file, "h1"), scene::RecordState::Stale) << "another size";
  scene::writeRecord(file, "h1");
  EXPECT_EQ(scene::recordState(file, "h1"), scene::RecordState::Current);
  std::ofstream(scene::recordPath(file))
      << "skelmorph record 1\nversion 0.0.0-other\nhash h1\nsize 16\n";
  EXPECT_EQ(scene::recordState(file, "h1"), scene::RecordState::Stale) << "another version";
  std::ofstream(scene::recordPath(file)) << "garbage";
  EXPECT_EQ(scene::recordState(file, "h1"), scene::RecordState::Stale);
  fs::remove_all(dir);
}
