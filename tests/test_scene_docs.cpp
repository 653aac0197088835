// docs/scene-format.md states every default; they must be the Options structs' defaults
// (the parser has none of its own), so the tables are read and compared here.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "skelmorph/morph/blend.h"
#include "skelmorph/morph/shapes.h"
#include "skelmorph/scene/scene.h"
#include "skelmorph/skin/tube.h"

using namespace skelmorph;

namespace {

using Table = std::map<std::string, std::vector<std::string>>;  // key -> cells after it

// The tables of docs/scene-format.md by section heading ("[timeline]", "[[tube]]", ...).
std::map<std::string, Table> readTables() {
  std::ifstream in(SKELMORPH_DOCS "/scene-format.md");
  EXPECT_TRUE(in) << SKELMORPH_DOCS "/scene-format.md";
  std::map<std::string, Table> out;
  std::string line, section;
  while (std::getline(in, line)) {
    if (line.rfind("#", 0) == 0) {
      const std::size_t a = line.find('`'), b = line.rfind('`');
      section = a != std::string::npos && b > a ? line.substr(a + 1, b - a - 1) : "";
      continue;
    }
    if (section.empty() || line.rfind("| `", 0) != 0) continue;
    std::vector<std::string> cells;
    std::stringstream ss(line.substr(1));
    for (std::string c; std::getline(ss, c, '|');) {
      const std::size_t a = c.find_first_not_of(' '), b = c.find_last_not_of(' ');
      cells.push_back(a == std::string::npos ? "" : c.substr(a, b - a + 1));
    }
    // "`key`" or "`width`, `height`": one entry per key.
    std::string keys = cells[0];
    cells.erase(cells.begin());
    for (std::size_t p = keys.find('`'); p != std::string::npos; p = keys.find('`', p)) {
      const std::size_t q = keys.find('`', p + 1);
      out[section][keys.substr(p + 1, q - p - 1)] = cells;
      p = q + 1;
    }
  }
  return out;
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}
std::string quote(const std::string& s) {
  return "\"" + s + "\"";
}
std::string boolean(bool b) {
  return b ? "true" : "false";
}

}  // namespace

TEST(SceneDocs, DefaultsAreTheOptionsStructs) {
  const std::map<std::string, Table> t = readTables();
  auto def = [&](const std::string& section, const std::string& key) {
    const auto s = t.find(section);
    if (s == t.end() || !s->second.count(key) || s->second.at(key).size() < 2) {
      ADD_FAILURE() << "docs/scene-format.md has no default for " << section << " " << key;
      return std::string();
    }
    return s->second.at(key)[1];  // type | default | meaning
  };
  const scene::Scene scene;
  EXPECT_EQ(def("[timeline]", "fps"), num(scene.fps));
  EXPECT_EQ(def("[timeline]", "frames"), "[" + num(scene.first) + ", " + num(scene.last) + "]");
  EXPECT_EQ(def("[output]", "folder"), quote(scene.folder));
  EXPECT_EQ(def("[output]", "curves"), quote(scene.curveFormat));
  EXPECT_EQ(def("[output]", "meshes"), quote(scene.meshFormat));
  EXPECT_EQ(def("[output]", "vdb"), boolean(scene.vdb));
  EXPECT_EQ(def("[output]", "precision"),
            quote(io::nameOf(skin::kPrecisionNames, scene.precision)));

  const morph::TimelineOptions timeline;
  const morph::BlendOptions& blend = timeline.blend;
  EXPECT_EQ(def("[[skeleton]]", "method"), quote(io::nameOf(morph::kMethodNames, blend.method)));
  EXPECT_EQ(def("[[skeleton]]", "frame"), quote(io::nameOf(morph::kFrameTypeNames, blend.frame)));
  EXPECT_EQ(def("[[skeleton]]", "roll"), quote(io::nameOf(morph::kRollNames, blend.roll)));
  EXPECT_EQ(def("[[skeleton]]", "interpolation"),
            quote(io::nameOf(morph::kTimelineInterpNames, timeline.interp)));
  EXPECT_EQ(def("[[skeleton]]", "twist_mode"),
            quote(io::nameOf(morph::kTwistModeNames, blend.twistMode)));
  const scene::Skeleton skeleton;
  EXPECT_EQ(def("[[skeleton]]", "at"), num(skeleton.attachAt));
  EXPECT_EQ(def("[[skeleton]]", "write_curve"), boolean(skeleton.writeCurve));
  EXPECT_EQ(def("[[skeleton]]", "self_intersection"),
            quote(io::nameOf(scene::kSelfIntersectionNames, skeleton.selfIntersection)));
  // The generated keys: "{ from, to, samples = 40 }" in the type column.
  for (const char* kind : {"line", "arc", "helix", "spiral", "spline"}) {
    const auto& keyTable = t.at("[[skeleton.key]]");
    ASSERT_TRUE(keyTable.count(kind)) << kind;
    EXPECT_NE(keyTable.at(kind)[0].find("samples = " + num(morph::kGeneratorSamples)),
              std::string::npos)
        << kind << ": " << keyTable.at(kind)[0];
  }

  const scene::Preview preview;
  EXPECT_EQ(def("[preview]", "enabled"), boolean(preview.enabled));
  EXPECT_EQ(def("[preview]", "name"), quote(preview.name));
  EXPECT_EQ(def("[preview]", "width"),
            num(preview.render.width) + ", " + num(preview.render.height));
  EXPECT_EQ(def("[preview]", "samples"), num(preview.render.samples));
  EXPECT_EQ(def("[preview]", "curves"), boolean(preview.curves));
  EXPECT_EQ(def("[preview]", "sheet"), num(preview.sheet));
  EXPECT_EQ(def("[preview]", "figure"), num(preview.figure));

  const skin::TubeOptions tube;
  EXPECT_EQ(def("[[tube]]", "sides"), num(tube.profile.size()));
  EXPECT_EQ(def("[[tube]]", "profile"),
            quote(io::nameOf(skin::kProfileShapeNames, skin::ProfileShape::Circle)));
  EXPECT_EQ(def("[[tube]]", "caps"), quote(io::nameOf(skin::kCapsNames, tube.caps)));
  EXPECT_EQ(def("[[tube]]", "cap_rings"), num(tube.capRings));
  EXPECT_EQ(def("[[tube]]", "uv"), quote(io::nameOf(skin::kUvUnitsNames, tube.uvUnits)));
  EXPECT_EQ(def("[[tube]]", "limit_radius"), boolean(tube.limitRadius));

  const scene::Convolution convolution;
  EXPECT_EQ(def("[[convolution]]", "lambda"), num(convolution.options.lambda));
  EXPECT_EQ(def("[[convolution]]", "adaptivity"), num(convolution.adaptivity));
  EXPECT_EQ(def("[[convolution]]", "mesh"), boolean(convolution.mesh));

  const scene::Deform deform;
  EXPECT_EQ(def("[[deform]]", "rest"), num(deform.restKey));
  EXPECT_EQ(def("[[deform]]", "falloff"), num(deform.options.falloff));
  EXPECT_TRUE(std::isinf(deform.options.zone));
  EXPECT_EQ(def("[[deform]]", "zone"), "infinite");
}
