// A frame's outputs: frameOutputs() lists exactly what writeFrame() writes, --skip-existing
// keeps what exists and rewrites only what is missing, byte for byte, and the memory budget
// follows the sizes the skins have.
#include <gtest/gtest.h>

#include "scene_texts.h"
#include "temp_files.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <set>

#include "skelmorph/scene/budget.h"
#include "skelmorph/scene/evaluate.h"
#include "skelmorph/scene/outputs.h"
#include "skelmorph/scene/preview.h"
#include "skelmorph/scene/scene.h"
#include "skelmorph/skin/tube.h"

using namespace skelmorph;
using fixtures::kArmTube;
using fixtures::kBlob;
using fixtures::kLegTube;
using fixtures::sceneText;
using fixtures::slurp;
using fixtures::TempDir;

namespace fs = std::filesystem;

namespace {

// Counts the calls: zero calls means the frame computed nothing.
struct CountingInterrupter : io::Interrupter {
  mutable std::atomic<int> polls{0};
  bool stopRequested() const override {
    ++polls;
    return false;
  }
};

}  // namespace

TEST(FrameOutputs, ListExactlyWhatWriteFrameWrites) {
  struct Case {
    std::string name, output, skins;
    std::vector<std::string> files;  // what the scene format says frame 3 writes, in order
  };
  const std::vector<Case> cases = {
      {"curves and tubes",
       "curves = \"obj\"\nmeshes = \"ply\"",
       std::string(kArmTube) + kLegTube,
       {"arm.0003.obj", "arm_tube.0003.ply", "leg_tube.0003.ply"}},
      {"xyz curves, convolution with mesh",
       "curves = \"xyz\"",
       kBlob,
       {"arm.0003.xyz", "blob.0003.vdb", "blob.0003.obj"}},
      {"convolution without mesh",
       "meshes = \"stl\"",
       std::string(kArmTube) + kBlob + "mesh = false\n",
       {"arm.0003.obj", "arm_tube.0003.stl", "blob.0003.vdb"}},
      {"convolution mesh only",
       "vdb = false\nmeshes = \"off\"",
       kBlob,
       {"arm.0003.obj", "blob.0003.off"}},
      {"curves none", "curves = \"none\"", kArmTube, {"arm_tube.0003.obj"}},
      {"preview",
       "curves = \"none\"",
       std::string(kArmTube) +
           "[preview]\nenabled = true\nname = \"pv\"\nwidth = 32\nheight = 24\n",
       {"arm_tube.0003.obj", "pv.0003.exr", "pv.passes.0003.exr", "pv.0003.png"}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const scene::Scene s = scene::parse(sceneText(c.output, c.skins), "s.toml", ".");
    const scene::Timelines timelines = scene::buildTimelines(s);
    TempDir dir{"outputs"};
    const std::vector<scene::Output> outputs = scene::frameOutputs(s, dir.path.string(), 3);
    std::vector<std::string> listed;
    for (const scene::Output& o : outputs) {
      EXPECT_EQ(fs::path(o.path).parent_path(), dir.path);
      listed.push_back(fs::path(o.path).filename().string());
    }
    EXPECT_EQ(listed, c.files);

    std::optional<preview::Camera> camera;
    if (s.preview.enabled) camera = scene::previewCamera(s, timelines);
    const scene::FrameStats stats =
        scene::writeFrame(s, timelines, 3, dir.path.string(), false, camera ? &*camera : nullptr);
    std::vector<std::string> sorted = c.files;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(dir.outputNames(), sorted)
        << "the folder holds exactly the listed files, no temporary";
    EXPECT_EQ(stats.written, outputs.size());
    EXPECT_EQ(stats.kept, 0u);
    std::size_t bytes = 0;
    for (const scene::Output& o : outputs) {
      EXPECT_GT(fs::file_size(o.path), 0u) << o.path;
      bytes += fs::file_size(o.path);
    }
    EXPECT_EQ(stats.bytes, bytes);
  }
}

TEST(FrameOutputs, SkipExistingRewritesOnlyWhatIsMissing) {
  const scene::Scene s =
      scene::parse(sceneText("curves = \"obj\"", std::string(kArmTube) + kBlob), "s.toml", ".");
  const scene::Timelines timelines = scene::buildTimelines(s);
  TempDir dir{"outputs"};
  const std::string d = dir.path.string();
  const std::vector<scene::Output> outputs = scene::frameOutputs(s, d, 4);
  ASSERT_EQ(outputs.size(), 4u);  // curve, tube, VDB, convolution mesh
  ASSERT_EQ(scene::writeFrame(s, timelines, 4, d, false).written, outputs.size());
  std::map<std::string, std::string> first;
  for (const scene::Output& o : outputs)
    first[o.path] = slurp(o.path);

  // Everything there: nothing computed (the interrupter is never polled), nothing touched.
  const fs::file_time_type old =
      fs::last_write_time(outputs[0].path) - std::chrono::hours(24 * 400);
  for (const scene::Output& o : outputs)
    fs::last_write_time(o.path, old);
  {
    CountingInterrupter counter;
    const scene::FrameStats stats = scene::writeFrame(s, timelines, 4, d, true, nullptr, &counter);
    EXPECT_EQ(stats.kept, outputs.size());
    EXPECT_EQ(stats.written, 0u);
    EXPECT_EQ(stats.bytes, 0u);
    EXPECT_EQ(counter.polls.load(), 0) << "a frame whose files all exist computed something";
    for (const scene::Output& o : outputs)
      EXPECT_EQ(fs::last_write_time(o.path), old) << o.path;
  }
  // One missing, each in turn: only it is rewritten, byte for byte as the first run wrote it.
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    SCOPED_TRACE(outputs[k].path);
    fs::remove(outputs[k].path);
    CountingInterrupter counter;
    const scene::FrameStats stats = scene::writeFrame(s, timelines, 4, d, true, nullptr, &counter);
    EXPECT_EQ(stats.written, 1u);
    EXPECT_EQ(stats.kept, outputs.size() - 1);
    EXPECT_EQ(stats.bytes, first[outputs[k].path].size());
    EXPECT_GT(counter.polls.load(), 0);
    EXPECT_EQ(slurp(outputs[k].path), first[outputs[k].path]);
    for (std::size_t j = 0; j < outputs.size(); ++j) {
      if (j == k) continue;
      EXPECT_EQ(fs::last_write_time(outputs[j].path), old) << outputs[j].path << " was rewritten";
      EXPECT_EQ(slurp(outputs[j].path), first[outputs[j].path]);
    }
    fs::last_write_time(outputs[k].path, old);
    EXPECT_EQ(dir.outputNames().size(), outputs.size());
  }
}

TEST(Budget, GrowsWithTheSkinsSizes) {
  auto bytesOf = [](const std::string& skins) {
    const scene::Scene s = scene::parse(sceneText("", skins), "s.toml", ".");
    return scene::frameBytes(s, scene::buildTimelines(s));
  };
  const double bare = bytesOf("");
  ASSERT_GT(bare, 0);

  // A convolution's grids cover a shell around the surface: voxels (and bytes) grow as the
  // area over the voxel size squared, so halving the voxel gives about 4 times as much.
  auto blob = [&](double voxel) {
    return bytesOf(
               "[[convolution]]\nname = \"blob\"\nskeletons = [\"arm\"]\nradius = 0.1\n"
               "voxel = " +
               std::to_string(voxel) + "\n") -
           bare;
  };
  const double coarse = blob(0.04), fine = blob(0.02), finer = blob(0.01);
  ASSERT_GT(coarse, 0);
  EXPECT_NEAR(fine / coarse, 4.0, 0.5);
  EXPECT_NEAR(finer / fine, 4.0, 0.5);

  // A tube's bytes follow its triangles (skin::tubeSize): open tubes of M sides have
  // 2 M (n - 1) of them, so the tube part doubles with the sides.
  auto tube = [&](int sides) {
    return bytesOf(
               "[[tube]]\nname = \"t\"\nskeleton = \"arm\"\nradius = 0.05\ncaps = \"none\"\n"
               "sides = " +
               std::to_string(sides) + "\n") -
           bare;
  };
  const double t8 = tube(8), t16 = tube(16), t64 = tube(64);
  ASSERT_GT(t8, 0);
  skin::TubeOptions o;
  o.caps = skin::Caps::None;
  o.profile = skin::Profile::circle(8);
  const double tri8 = double(skin::tubeSize(20, o).triangles);
  o.profile = skin::Profile::circle(64);
  const double tri64 = double(skin::tubeSize(20, o).triangles);
  EXPECT_EQ(tri8, 2.0 * 8 * 19);
  EXPECT_NEAR(t16 / t8, 2.0, 0.2);
  EXPECT_NEAR(t64 / t8, tri64 / tri8, 0.1 * tri64 / tri8);
}

// Frame numbers keep 4 digits after a sign, so -1 sorts and pads like its
// neighbours ("s.-0001.obj", not "s.-001.obj").
TEST(SceneOutputs, NegativeFramesKeepFourDigits) {
  EXPECT_EQ(scene::frameName("d", "s", -1, "obj"), "d/s.-0001.obj");
  EXPECT_EQ(scene::frameName("d", "s", -12345, "obj"), "d/s.-12345.obj");
  EXPECT_EQ(scene::frameName("d", "s", 0, "obj"), "d/s.0000.obj");
  EXPECT_EQ(scene::frameName("d", "s", 7, "obj"), "d/s.0007.obj");
}
