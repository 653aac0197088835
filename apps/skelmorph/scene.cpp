#include "scene.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <toml++/toml.h>

#include "morph/curve_io.h"
#include "morph/resample.h"
#include "morph/rotation.h"
#include "morph/shapes.h"
#include "skin/mesh_io.h"

namespace scene {
namespace {

namespace fs = std::filesystem;
using morph::Vec3;

class Parser {
 public:
  Parser(std::string file, std::string baseDir, const Limits& limits)
      : file_(std::move(file)), base_(std::move(baseDir)), limits_(limits) {}

  [[noreturn]] void fail(const toml::source_region& r, const std::string& msg) const {
    throw SceneError(file_ + ":" + std::to_string(r.begin.line) + ":" +
                     std::to_string(r.begin.column) + ": " + msg);
  }

  // Unknown keys are errors, with the nearest known key suggested.
  void checkKeys(const toml::table& t, const std::vector<std::string>& allowed,
                 const std::string& what) const {
    for (auto&& [k, v] : t) {
      const std::string key(k.str());
      if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
      std::string best;
      std::size_t bestD = 4;
      for (const std::string& a : allowed) {
        const std::size_t d = distance(key, a);
        if (d < bestD) bestD = d, best = a;
      }
      fail(k.source(), "unknown key '" + key + "' in " + what +
                           (best.empty() ? "" : " (did you mean '" + best + "'?)"));
    }
  }

  const toml::node& require(const toml::table& t, const char* key, const std::string& what) const {
    const toml::node* n = t.get(key);
    if (!n) fail(t.source(), what + " needs '" + key + "'");
    return *n;
  }

  double number(const toml::node& n, const std::string& what) const {
    std::optional<double> v;
    if (n.is_integer()) v = double(*n.value<int64_t>());
    if (n.is_floating_point()) v = *n.value<double>();
    if (!v) fail(n.source(), what + " must be a number");
    if (!std::isfinite(*v)) fail(n.source(), what + " must be finite");
    return *v;
  }
  double number(const toml::node& n, const std::string& what, double lo, double hi,
                bool openLo = false) const {
    const double v = number(n, what);
    if (v < lo || v > hi || (openLo && v == lo)) {
      std::ostringstream os;
      os << what << " is " << v << "; expected " << (openLo ? "> " : ">= ") << lo;
      if (hi < 1e300) os << " and <= " << hi;
      fail(n.source(), os.str());
    }
    return v;
  }
  int integer(const toml::node& n, const std::string& what, long lo, long hi) const {
    if (!n.is_integer()) fail(n.source(), what + " must be a whole number");
    const long v = long(*n.value<int64_t>());
    if (v < lo || v > hi)
      fail(n.source(), what + " is " + std::to_string(v) + "; expected " + std::to_string(lo) +
                           " to " + std::to_string(hi));
    return int(v);
  }
  bool boolean(const toml::node& n, const std::string& what) const {
    if (!n.is_boolean()) fail(n.source(), what + " must be true or false");
    return *n.value<bool>();
  }
  std::string text(const toml::node& n, const std::string& what) const {
    if (!n.is_string()) fail(n.source(), what + " must be a string");
    return *n.value<std::string>();
  }
  std::string choice(const toml::node& n, const std::string& what,
                     const std::vector<std::string>& options) const {
    const std::string v = text(n, what);
    if (std::find(options.begin(), options.end(), v) != options.end()) return v;
    std::string list;
    for (const auto& o : options)
      list += (list.empty() ? "" : ", ") + ("'" + o + "'");
    fail(n.source(), what + " is '" + v + "'; expected one of " + list);
  }
  Vec3 vec3(const toml::node& n, const std::string& what) const {
    const toml::array* a = n.as_array();
    if (!a || a->size() != 3) fail(n.source(), what + " must be [x, y, z]");
    return Vec3(number((*a)[0], what), number((*a)[1], what), number((*a)[2], what));
  }
  std::vector<Vec3> points(const toml::node& n, const std::string& what) const {
    const toml::array* a = n.as_array();
    if (!a) fail(n.source(), what + " must be an array of [x, y, z]");
    std::vector<Vec3> out;
    for (std::size_t i = 0; i < a->size(); ++i)
      out.push_back(vec3((*a)[i], what + " point " + std::to_string(i)));
    return out;
  }
  // A number (constant) or {positions = [...], values = [...], interp = "linear"|"smooth"}.
  morph::ScalarField field(const toml::node& n, const std::string& what, double minValue,
                           bool openMin) const {
    if (n.is_number())
      return morph::ScalarField::constant(number(n, what, minValue, 1e308, openMin));
    const toml::table* t = n.as_table();
    if (!t) fail(n.source(), what + " must be a number or {positions = [...], values = [...]}");
    checkKeys(*t, {"positions", "values", "interp"}, what);
    morph::ScalarField f;
    const toml::array* pos = require(*t, "positions", what).as_array();
    const toml::array* val = require(*t, "values", what).as_array();
    if (!pos || !val) fail(t->source(), what + ": positions and values must be arrays");
    if (pos->size() != val->size() || pos->empty())
      fail(t->source(), what + ": " + std::to_string(pos->size()) + " positions and " +
                            std::to_string(val->size()) + " values; expected as many, at least 1");
    for (std::size_t k = 0; k < pos->size(); ++k) {
      f.position.push_back(number((*pos)[k], what + " position", 0.0, 1.0));
      if (k > 0 && !(f.position[k] > f.position[k - 1]))
        fail((*pos)[k].source(), what + ": positions must increase");
      f.value.push_back(number((*val)[k], what + " value", minValue, 1e308, openMin));
    }
    if (const toml::node* i = t->get("interp"))
      f.interp = choice(*i, what + " interp", {"linear", "smooth"}) == "smooth"
                     ? morph::ScalarField::Interp::Smooth
                     : morph::ScalarField::Interp::Linear;
    return f;
  }

  // Counts `count` more key points against Limits::keyPoints, before they are made.
  void claimKeyPoints(long long count, const toml::node& n, const std::string& what) const {
    keyPoints_ += count;
    if (keyPoints_ > limits_.keyPoints)
      fail(n.source(), what + " brings the scene's keys to " + std::to_string(keyPoints_) +
                           " points; the largest scene accepted has " +
                           std::to_string(limits_.keyPoints) + " key points in all");
  }

  std::vector<Vec3> keyCurve(const toml::table& k, const std::string& what) const {
    static const std::vector<std::string> sources{"points", "file",   "line",  "arc",
                                                  "helix",  "spiral", "spline"};
    const toml::node* src = nullptr;
    std::string kind;
    for (const std::string& s : sources)
      if (const toml::node* n = k.get(s)) {
        if (src)
          fail(n->source(), what + " has both '" + kind + "' and '" + s + "'; give one curve");
        src = n, kind = s;
      }
    if (!src)
      fail(k.source(), what + " needs a curve: points, file, line, arc, helix, spiral or spline");
    std::vector<Vec3> pts;
    const std::string w = what + " " + kind;
    auto samples = [&](const toml::table& t) {
      const toml::node* n = t.get("samples");
      const int count = n ? integer(*n, w + " samples", 2, morph::kMaxCurvePoints) : 40;
      claimKeyPoints(count, n ? *n : *src, w);
      return count;
    };
    try {
      if (kind == "points") {
        pts = points(*src, w);
        claimKeyPoints(static_cast<long long>(pts.size()), *src, w);
      } else if (kind == "file") {
        const fs::path p = fs::path(base_) / text(*src, w);
        try {
          pts = morph::readPolyline(p.string());
        } catch (const morph::Error& e) {
          fail(src->source(), e.what());
        }
        claimKeyPoints(static_cast<long long>(pts.size()), *src, w);
      } else {
        const toml::table* t = src->as_table();
        if (!t) fail(src->source(), w + " must be a table, e.g. { radius = 1, ... }");
        if (kind == "line") {
          checkKeys(*t, {"from", "to", "samples"}, w);
          pts = morph::lineCurve(vec3(require(*t, "from", w), w + " from"),
                                 vec3(require(*t, "to", w), w + " to"), samples(*t));
        } else if (kind == "arc") {
          checkKeys(*t, {"radius", "angle", "samples"}, w);
          pts = morph::arcCurve(number(require(*t, "radius", w), w + " radius", 0, 1e308, true),
                                number(require(*t, "angle", w), w + " angle", 0, 1e308, true),
                                samples(*t));
        } else if (kind == "helix") {
          checkKeys(*t, {"radius", "pitch", "turns", "samples"}, w);
          pts = morph::helixCurve(number(require(*t, "radius", w), w + " radius", 0, 1e308, true),
                                  number(require(*t, "pitch", w), w + " pitch"),
                                  number(require(*t, "turns", w), w + " turns", 0, 1e308, true),
                                  samples(*t));
        } else if (kind == "spiral") {
          checkKeys(*t, {"r0", "r1", "height", "turns", "samples"}, w);
          pts = morph::spiralCurve(number(require(*t, "r0", w), w + " r0", 0, 1e308),
                                   number(require(*t, "r1", w), w + " r1", 0, 1e308),
                                   number(require(*t, "height", w), w + " height"),
                                   number(require(*t, "turns", w), w + " turns", 0, 1e308, true),
                                   samples(*t));
        } else {  // spline through control points
          checkKeys(*t, {"points", "samples"}, w);
          pts = morph::resampleArcLength(points(require(*t, "points", w), w + " points"),
                                         samples(*t));
        }
      }
      morph::validatePolyline(pts, w.c_str());
    } catch (const SceneError&) {
      throw;
    } catch (const morph::Error& e) {
      fail(src->source(), e.what());
    }
    return pts;
  }

  Scene parse(const std::string& textIn) const {
    toml::table root;
    try {
      root = toml::parse(textIn, file_);
    } catch (const toml::parse_error& e) {
      fail(e.source(), std::string(e.description()));
    }
    Scene s;
    s.path = file_;
    checkKeys(root, {"version", "timeline", "output", "skeleton", "tube", "convolution", "preview"},
              "the scene");
    const int version = integer(require(root, "version", "the scene"), "version", 1, 1000);
    if (version != 1)
      fail(root.get("version")->source(), "version " + std::to_string(version) +
                                              " is not supported; this skelmorph reads version 1");
    if (const toml::node* n = root.get("timeline")) {
      const toml::table* t = n->as_table();
      if (!t) fail(n->source(), "[timeline] must be a table");
      checkKeys(*t, {"fps", "frames"}, "[timeline]");
      if (const toml::node* f = t->get("fps")) s.fps = number(*f, "fps", 0, 1e6, true);
      if (const toml::node* f = t->get("frames")) {
        const toml::array* a = f->as_array();
        if (!a || a->size() != 2) fail(f->source(), "frames must be [first, last]");
        s.first = integer((*a)[0], "first frame", -1000000, 1000000);
        s.last = integer((*a)[1], "last frame", -1000000, 1000000);
        if (s.last < s.first) fail(f->source(), "frames: the last frame is before the first");
      }
    }
    if (const toml::node* n = root.get("output")) {
      const toml::table* t = n->as_table();
      if (!t) fail(n->source(), "[output] must be a table");
      checkKeys(*t, {"folder", "curves", "meshes", "vdb"}, "[output]");
      if (const toml::node* f = t->get("folder")) s.folder = text(*f, "folder");
      if (const toml::node* f = t->get("curves"))
        s.curveFormat = choice(*f, "curves", {"obj", "xyz", "none"});
      if (const toml::node* f = t->get("meshes"))
        s.meshFormat = choice(*f, "meshes", {"obj", "ply", "off", "stl"});
      if (const toml::node* f = t->get("vdb")) s.vdb = boolean(*f, "vdb");
    }
    std::map<std::string, int> names;  // every output name, unique
    auto claim = [&](const toml::node& n, const std::string& name) {
      if (name.empty() || name.find_first_not_of(
                              "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-") !=
                              std::string::npos)
        fail(n.source(), "name '" + name + "' must be letters, digits, '_' or '-'");
      if (!names.emplace(name, 0).second) fail(n.source(), "name '" + name + "' is used twice");
    };
    std::vector<std::string> parentNames;
    std::vector<const toml::node*> parentNodes;
    if (const toml::node* n = root.get("skeleton")) {
      const toml::array* arr = n->as_array();
      if (!arr) fail(n->source(), "skeleton must be an array of tables: [[skeleton]]");
      for (const toml::node& item : *arr) {
        const toml::table* t = item.as_table();
        if (!t) fail(item.source(), "each [[skeleton]] must be a table");
        checkKeys(*t,
                  {"name", "samples", "method", "frame", "roll", "interpolation", "twist_mode",
                   "speed", "parent", "at", "write_curve", "key"},
                  "[[skeleton]]");
        Skeleton sk;
        const toml::node& nameNode = require(*t, "name", "[[skeleton]]");
        sk.name = text(nameNode, "name");
        claim(nameNode, sk.name);
        const std::string w = "skeleton '" + sk.name + "'";
        morph::TimelineOptions& o = sk.options;
        if (const toml::node* f = t->get("samples"))
          o.samples = integer(*f, w + " samples", 2, morph::kMaxCurvePoints);
        if (const toml::node* f = t->get("method"))
          o.blend.method =
              choice(*f, w + " method", {"q", "a"}) == "a" ? morph::Method::A : morph::Method::Q;
        if (const toml::node* f = t->get("frame"))
          o.blend.frame = choice(*f, w + " frame", {"rpaf", "frenet"}) == "frenet"
                              ? morph::FrameType::Frenet
                              : morph::FrameType::Rpaf;
        if (const toml::node* f = t->get("roll"))
          o.blend.roll = choice(*f, w + " roll", {"frenet", "minimal"}) == "minimal"
                             ? morph::Roll::Minimal
                             : morph::Roll::Frenet;
        if (const toml::node* f = t->get("interpolation"))
          o.interp = choice(*f, w + " interpolation", {"linear", "smooth"}) == "smooth"
                         ? morph::TimelineOptions::Interp::Smooth
                         : morph::TimelineOptions::Interp::Linear;
        if (const toml::node* f = t->get("twist_mode"))
          o.blend.twistMode = choice(*f, w + " twist_mode", {"separate", "global"}) == "global"
                                  ? morph::TwistMode::Global
                                  : morph::TwistMode::Separate;
        if (const toml::node* f = t->get("speed")) {
          o.blend.speed = field(*f, w + " speed", 0.0, true);
          if (o.interp == morph::TimelineOptions::Interp::Smooth)
            fail(f->source(), w + ": a speed field needs interpolation = \"linear\"");
        }
        if (const toml::node* f = t->get("write_curve"))
          sk.writeCurve = boolean(*f, w + " write_curve");
        if (const toml::node* f = t->get("at")) sk.attachAt = number(*f, w + " at", 0.0, 1.0);
        parentNames.push_back(t->get("parent") ? text(*t->get("parent"), w + " parent") : "");
        parentNodes.push_back(t->get("parent"));
        const toml::array* keys = require(*t, "key", w).as_array();
        if (!keys || keys->empty()) fail(t->source(), w + " needs at least one [[skeleton.key]]");
        for (std::size_t i = 0; i < keys->size(); ++i) {
          const toml::table* kt = (*keys)[i].as_table();
          const std::string kw = w + " key " + std::to_string(i);
          if (!kt) fail((*keys)[i].source(), kw + " must be a table");
          checkKeys(
              *kt, {"frame", "twist", "points", "file", "line", "arc", "helix", "spiral", "spline"},
              kw);
          Key key;
          const toml::node& fn = require(*kt, "frame", kw);
          key.frame = number(fn, kw + " frame");
          if (!sk.keys.empty() && !(key.frame > sk.keys.back().frame))
            fail(fn.source(),
                 kw + " is at frame " + std::to_string(key.frame) + "; key frames must increase");
          if (o.samples != 0) claimKeyPoints(o.samples, *kt, kw + " resampled");
          key.points = keyCurve(*kt, kw);
          if (const toml::node* tw = kt->get("twist"))
            key.twist = field(*tw, kw + " twist", -1e308, false);
          if (o.samples == 0 && !sk.keys.empty() && key.points.size() != sk.keys[0].points.size())
            fail(kt->source(), kw + " has " + std::to_string(key.points.size()) +
                                   " points, key 0 has " +
                                   std::to_string(sk.keys[0].points.size()) +
                                   "; set samples to resample the keys");
          sk.keys.push_back(std::move(key));
        }
        s.skeletons.push_back(std::move(sk));
      }
    }
    if (s.skeletons.empty())
      fail(root.source(), "the scene defines no [[skeleton]]; there is nothing to animate");
    // The skeleton named by the string at `n` (as it stands now in s.skeletons).
    auto findSkeleton = [&](const toml::node& n, const std::string& what) {
      const std::string name = text(n, what);
      for (std::size_t i = 0; i < s.skeletons.size(); ++i)
        if (s.skeletons[i].name == name) return int(i);
      fail(n.source(), what + " names skeleton '" + name + "', which the scene does not define");
    };
    for (std::size_t i = 0; i < s.skeletons.size(); ++i)
      if (!parentNames[i].empty())
        s.skeletons[i].parent =
            findSkeleton(*parentNodes[i], "skeleton '" + s.skeletons[i].name + "' parent");
    // Parents before children; a cycle is an error.
    std::vector<int> order, state(s.skeletons.size(), 0);
    std::function<void(int)> visit = [&](int i) {
      if (state[i] == 2) return;
      if (state[i] == 1)
        fail(parentNodes[i]->source(),
             "skeleton '" + s.skeletons[i].name + "' is its own ancestor");
      state[i] = 1;
      if (s.skeletons[i].parent >= 0) visit(s.skeletons[i].parent);
      state[i] = 2;
      order.push_back(i);
    };
    for (std::size_t i = 0; i < s.skeletons.size(); ++i)
      visit(int(i));
    std::vector<int> newIndex(s.skeletons.size());
    for (std::size_t k = 0; k < order.size(); ++k)
      newIndex[order[k]] = int(k);
    std::vector<Skeleton> sorted;
    for (int i : order) {
      sorted.push_back(s.skeletons[i]);
      if (sorted.back().parent >= 0) sorted.back().parent = newIndex[sorted.back().parent];
    }
    s.skeletons = std::move(sorted);
    double tubeTriangles = 0;
    if (const toml::node* n = root.get("tube")) {
      const toml::array* arr = n->as_array();
      if (!arr) fail(n->source(), "tube must be an array of tables: [[tube]]");
      for (const toml::node& item : *arr) {
        const toml::table* t = item.as_table();
        if (!t) fail(item.source(), "each [[tube]] must be a table");
        checkKeys(*t,
                  {"name", "skeleton", "radius", "sides", "profile", "rotation", "caps",
                   "cap_rings", "uv", "limit_radius"},
                  "[[tube]]");
        Tube tube;
        const toml::node& nameNode = require(*t, "name", "[[tube]]");
        tube.name = text(nameNode, "name");
        claim(nameNode, tube.name);
        const std::string w = "tube '" + tube.name + "'";
        tube.skeleton = findSkeleton(require(*t, "skeleton", w), w + " skeleton");
        skin::TubeOptions& o = tube.options;
        o.radius = field(require(*t, "radius", w), w + " radius", 0.0, true);
        const int sides = t->get("sides") ? integer(*t->get("sides"), w + " sides", 3, 100000) : 16;
        const double rotation =
            t->get("rotation") ? number(*t->get("rotation"), w + " rotation") : 0.0;
        try {
          o.profile = skin::Profile::circle(sides);
          if (const toml::node* p = t->get("profile")) {
            if (p->is_string()) {
              const std::string kind = choice(*p, w + " profile", {"circle", "square"});
              if (kind == "square") o.profile = skin::Profile::square();
            } else if (const toml::array* a = p->as_array()) {
              std::vector<skin::Vec2> poly;
              for (const toml::node& q : *a) {
                const toml::array* yz = q.as_array();
                if (!yz || yz->size() != 2) fail(q.source(), w + " profile points must be [y, z]");
                poly.push_back(
                    skin::Vec2(number((*yz)[0], w + " profile"), number((*yz)[1], w + " profile")));
              }
              o.profile = skin::Profile::polygon(poly);
            } else {
              fail(p->source(), w + " profile must be \"circle\", \"square\" or [[y, z], ...]");
            }
          }
          if (rotation != 0) o.profile = skin::Profile::polygon(o.profile.points(), rotation);
        } catch (const SceneError&) {
          throw;
        } catch (const morph::Error& e) {
          fail(t->source(), w + ": " + e.what());
        }
        if (const toml::node* f = t->get("caps")) {
          const std::string c = choice(*f, w + " caps", {"none", "flat", "round"});
          o.caps = c == "none"   ? skin::Caps::None
                   : c == "flat" ? skin::Caps::Flat
                                 : skin::Caps::Round;
        }
        if (const toml::node* f = t->get("cap_rings"))
          o.capRings = integer(*f, w + " cap_rings", 1, 10000);
        if (const toml::node* f = t->get("uv"))
          o.uvUnits = choice(*f, w + " uv", {"world", "normalized"}) == "world"
                          ? skin::UvUnits::World
                          : skin::UvUnits::Normalized;
        if (const toml::node* f = t->get("limit_radius"))
          o.limitRadius = boolean(*f, w + " limit_radius");
        // The tubes of a frame are built together: their triangles count against one limit.
        tubeTriangles +=
            double(skin::tubeSize(pointCount(s.skeletons[tube.skeleton]), o).triangles);
        if (tubeTriangles > limits_.frameTriangles)
          fail(nameNode.source(),
               w + " brings the tubes of a frame to " +
                   std::to_string(static_cast<long long>(tubeTriangles)) +
                   " triangles; the limit is " +
                   std::to_string(static_cast<long long>(limits_.frameTriangles)) +
                   ": fewer sides or fewer samples");
        o.maxTriangles = limits_.frameTriangles;
        s.tubes.push_back(std::move(tube));
      }
    }
    if (const toml::node* n = root.get("convolution")) {
      const toml::array* arr = n->as_array();
      if (!arr) fail(n->source(), "convolution must be an array of tables: [[convolution]]");
      for (const toml::node& item : *arr) {
        const toml::table* t = item.as_table();
        if (!t) fail(item.source(), "each [[convolution]] must be a table");
        checkKeys(*t, {"name", "skeletons", "radius", "voxel", "lambda", "adaptivity", "mesh"},
                  "[[convolution]]");
        Convolution c;
        const toml::node& nameNode = require(*t, "name", "[[convolution]]");
        c.name = text(nameNode, "name");
        claim(nameNode, c.name);
        const std::string w = "convolution '" + c.name + "'";
        const toml::array* sks = require(*t, "skeletons", w).as_array();
        if (!sks || sks->empty())
          fail(t->source(), w + " skeletons must be a non-empty array of names");
        for (const toml::node& q : *sks)
          c.skeletons.push_back(findSkeleton(q, w + " skeletons"));
        c.radius = field(require(*t, "radius", w), w + " radius", 0.0, true);
        c.options.voxelSize = number(require(*t, "voxel", w), w + " voxel", 0.0, 1e308, true);
        if (const toml::node* f = t->get("lambda"))
          c.options.lambda = number(*f, w + " lambda", 1.0, 100.0, true);
        if (const toml::node* f = t->get("adaptivity"))
          c.adaptivity = number(*f, w + " adaptivity", 0.0, 1.0);
        if (const toml::node* f = t->get("mesh")) c.mesh = boolean(*f, w + " mesh");
        s.convolutions.push_back(std::move(c));
      }
    }
    if (const toml::node* n = root.get("preview")) {
      const toml::table* t = n->as_table();
      if (!t) fail(n->source(), "[preview] must be a table");
      checkKeys(
          *t,
          {"enabled", "name", "width", "height", "samples", "curves", "camera", "sheet", "figure"},
          "[preview]");
      Preview& p = s.preview;
      if (const toml::node* f = t->get("enabled")) p.enabled = boolean(*f, "preview enabled");
      if (const toml::node* f = t->get("name")) {
        p.name = text(*f, "preview name");
        claim(*f, p.name);
      } else {
        claim(*n, p.name);
      }
      if (const toml::node* f = t->get("width"))
        p.render.width = integer(*f, "preview width", 1, 16384);
      if (const toml::node* f = t->get("height"))
        p.render.height = integer(*f, "preview height", 1, 16384);
      if (const toml::node* f = t->get("samples"))
        p.render.samples = integer(*f, "preview samples", 1, 1024);
      if (const toml::node* f = t->get("curves")) p.curves = boolean(*f, "preview curves");
      if (const toml::node* f = t->get("sheet")) p.sheet = integer(*f, "preview sheet", 0, 1000);
      if (const toml::node* f = t->get("figure")) p.figure = integer(*f, "preview figure", 0, 1000);
      if (const toml::node* f = t->get("camera")) {
        const toml::table* ct = f->as_table();
        if (!ct) fail(f->source(), "preview camera must be a table");
        checkKeys(*ct, {"position", "target", "up", "fov", "orthographic", "height"},
                  "preview camera");
        skin::Camera c;
        c.position = vec3(require(*ct, "position", "preview camera"), "camera position");
        c.target = vec3(require(*ct, "target", "preview camera"), "camera target");
        if ((c.position - c.target).norm() == 0)
          fail(ct->source(), "camera position and target coincide");
        if (const toml::node* g = ct->get("up")) c.up = vec3(*g, "camera up");
        if (const toml::node* g = ct->get("fov")) c.fov = number(*g, "camera fov", 0, 179, true);
        if (const toml::node* g = ct->get("orthographic"))
          c.orthographic = boolean(*g, "camera orthographic");
        if (const toml::node* g = ct->get("height"))
          c.height = number(*g, "camera height", 0, 1e308, true);
        p.camera = c;
      }
    }
    return s;
  }

 private:
  static std::size_t distance(const std::string& a, const std::string& b) {
    std::vector<std::size_t> d(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j)
      d[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
      std::size_t prev = d[0];
      d[0] = i;
      for (std::size_t j = 1; j <= b.size(); ++j) {
        const std::size_t cur = d[j];
        d[j] = std::min({d[j] + 1, d[j - 1] + 1, prev + (a[i - 1] != b[j - 1])});
        prev = cur;
      }
    }
    return d[b.size()];
  }

  std::string file_, base_;
  Limits limits_;
  mutable long long keyPoints_ = 0;  // key points made so far
};

// The point and frame at normalised arc length u of a curve with frames.
void frameAt(const morph::Curve& c, double u, Vec3& P, morph::Quat& R) {
  const double L = morph::polylineLength(c.points), target = std::clamp(u, 0.0, 1.0) * L;
  double s = 0;
  for (std::size_t i = 0; i + 1 < c.points.size(); ++i) {
    const double l = (c.points[i + 1] - c.points[i]).norm();
    if (s + l >= target || i + 2 == c.points.size()) {
      const double f = l > 0 ? std::clamp((target - s) / l, 0.0, 1.0) : 0.0;
      P = (1 - f) * c.points[i] + f * c.points[i + 1];
      R = c.frames[i];
      return;
    }
    s += l;
  }
}

[[noreturn]] void tooLarge(const std::string& name, std::uintmax_t bytes) {
  throw SceneError(name + ": the scene is " + std::to_string(bytes >> 20) +
                   " MiB; the largest accepted is " + std::to_string(kMaxSceneBytes >> 20) +
                   " MiB (put long curves in key files: file = \"key.xyz\")");
}

}  // namespace

Scene parse(const std::string& text, const std::string& name, const std::string& baseDir,
            const Limits& limits) {
  if (text.size() > kMaxSceneBytes) tooLarge(name, text.size());
  return Parser(name, baseDir, limits).parse(text);
}

Scene load(const std::string& path, const Limits& limits) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw SceneError(path + ": is a directory, not a scene file");
  const std::uintmax_t bytes = fs::file_size(path, ec);
  if (!ec && bytes > kMaxSceneBytes) tooLarge(path, bytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path + ": cannot open the scene for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw SceneError(path + ": read error");
  return parse(ss.str(), path, std::filesystem::path(path).parent_path().string(), limits);
}

std::vector<morph::Timeline> buildTimelines(const Scene& s) {
  std::vector<morph::Timeline> out;
  for (const Skeleton& sk : s.skeletons) {
    std::vector<morph::Key> keys;
    std::vector<double> times;
    for (const Key& k : sk.keys) {
      keys.push_back({k.points, k.twist});
      times.push_back(k.frame);
    }
    if (keys.size() == 1) {  // one key: the same curve on every frame
      keys.push_back(keys[0]);
      times.push_back(times[0] + 1);
    }
    try {
      out.emplace_back(keys, times, sk.options);
    } catch (const morph::Error& e) {
      throw SceneError(s.path + ": skeleton '" + sk.name + "': " + e.what());
    }
  }
  return out;
}

std::vector<morph::Curve> evaluate(const Scene& s, const std::vector<morph::Timeline>& timelines,
                                   double frame) {
  std::vector<morph::Curve> curves(s.skeletons.size());
  for (std::size_t i = 0; i < s.skeletons.size(); ++i) {
    timelines[i].evaluate(frame, curves[i]);
    const int parent = s.skeletons[i].parent;
    if (parent < 0) continue;
    // A child lives in the parent's frame at its attachment point.
    Vec3 P = curves[parent].points.front();
    morph::Quat R = curves[parent].frames.front();
    frameAt(curves[parent], s.skeletons[i].attachAt, P, R);
    for (Vec3& p : curves[i].points)
      p = P + R * p;
    for (morph::Quat& q : curves[i].frames)
      q = (R * q).normalized();
  }
  return curves;
}

std::string frameName(const std::string& dir, const std::string& name, int frame,
                      const std::string& ext) {
  char buf[32];
  std::snprintf(buf, sizeof buf, ".%04d.", frame);
  return (fs::path(dir) / (name + buf + ext)).string();
}

std::vector<std::string> frameFiles(const Scene& s, const std::string& dir, int f) {
  std::vector<std::string> out;
  if (s.curveFormat != "none")
    for (const auto& sk : s.skeletons)
      if (sk.writeCurve) out.push_back(frameName(dir, sk.name, f, s.curveFormat));
  for (const auto& t : s.tubes)
    out.push_back(frameName(dir, t.name, f, s.meshFormat));
  for (const auto& c : s.convolutions) {
    if (s.vdb) out.push_back(frameName(dir, c.name, f, "vdb"));
    if (c.mesh) out.push_back(frameName(dir, c.name, f, s.meshFormat));
  }
  if (s.preview.enabled) {
    out.push_back(frameName(dir, s.preview.name, f, "exr"));
    out.push_back(frameName(dir, s.preview.name, f, "png"));
  }
  return out;
}

namespace {

// The skeleton curves a convolution skin blends, with its radius field.
std::vector<skin::ConvolutionCurve> convolutionCurves(const Convolution& c,
                                                      const std::vector<morph::Curve>& curves) {
  std::vector<skin::ConvolutionCurve> cc;
  for (int i : c.skeletons)
    cc.push_back({curves[i].points, c.radius, 1.0});
  return cc;
}

// Everything a frame's skins are made of, built once for writing and rendering.
struct FrameSkins {
  std::vector<morph::Curve> curves;
  std::vector<skin::Mesh> tubes;
  std::vector<bool> tight;
  std::vector<skin::ConvolutionGrids> grids;
};

FrameSkins buildSkins(const Scene& s, const std::vector<morph::Timeline>& timelines, int f) {
  FrameSkins k;
  k.curves = evaluate(s, timelines, f);
  for (const Tube& t : s.tubes) {
    skin::TubeOptions o = t.options;
    bool tight = false;
    o.onTightBend = [&](const skin::TightBend&) { tight = true; };
    k.tubes.push_back(skin::buildTube(k.curves[t.skeleton], o));
    k.tight.push_back(tight);
  }
  for (const Convolution& c : s.convolutions) {
    const std::vector<skin::ConvolutionCurve> cc = convolutionCurves(c, k.curves);
    skin::ConvolutionOptions o = c.options;
    o.frame = f;
    k.grids.push_back(skin::convolve(cc, o));
  }
  return k;
}

skin::Image renderSkins(const Scene& s, const FrameSkins& k, const skin::Camera& camera,
                        const skin::RenderOptions& options) {
  skin::Renderer r;
  for (const skin::Mesh& m : k.tubes)
    r.addMesh(m);
  for (const auto& g : k.grids)
    r.addLevelSet(g.surface);
  skin::Image img = r.render(camera, options);
  if (s.preview.curves)
    for (const morph::Curve& c : k.curves)
      skin::drawCurve(img, camera, options, c.points, Eigen::Vector3f(0.6f, 0.05f, 0.02f));
  return img;
}

}  // namespace

double frameBytes(const Scene& s, const std::vector<morph::Timeline>& timelines) {
  // Measured peaks (docs/reliability.md): an evaluated curve point with its frame and
  // scratch, a tube triangle built and written, a pixel of the preview, and what a small
  // frame takes besides (grids' trees, encoders: the creature scene's frame, 15 MB).
  constexpr double kCurvePoint = 100, kTubeTriangle = 41, kPixel = 64;
  constexpr double kFrame = 16 << 20;
  std::vector<double> frames{double(s.first), double(s.last)};
  for (const Skeleton& sk : s.skeletons)
    for (const Key& k : sk.keys)
      if (k.frame > s.first && k.frame < s.last) frames.push_back(k.frame);
  std::sort(frames.begin(), frames.end());
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  double most = 0;
  for (double f : frames) {
    const std::vector<morph::Curve> curves = evaluate(s, timelines, f);
    double bytes = kFrame;
    for (const morph::Curve& c : curves)
      bytes += kCurvePoint * double(c.points.size());
    for (const Tube& t : s.tubes)
      bytes += kTubeTriangle *
               double(skin::tubeSize(curves[t.skeleton].points.size(), t.options).triangles);
    for (const Convolution& c : s.convolutions)
      bytes += skin::kBytesPerEstimatedVoxel *
               skin::estimateActiveVoxels(convolutionCurves(c, curves), c.options);
    if (s.preview.enabled)
      bytes += kPixel * double(s.preview.render.width) * double(s.preview.render.height);
    most = std::max(most, bytes);
  }
  return most;
}

skin::Image renderFrame(const Scene& s, const std::vector<morph::Timeline>& timelines, int frame,
                        const skin::Camera& camera, const skin::RenderOptions& options) {
  return renderSkins(s, buildSkins(s, timelines, frame), camera, options);
}

skin::Camera previewCamera(const Scene& s, const std::vector<morph::Timeline>& timelines) {
  if (s.preview.camera) return *s.preview.camera;
  Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
  for (int f = s.first; f <= s.last; ++f)
    for (const morph::Curve& c : evaluate(s, timelines, f))
      for (const Vec3& p : c.points)
        lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  double margin = 0;
  for (const Tube& t : s.tubes)
    for (double v : t.options.radius.value)
      margin = std::max(margin, v * t.options.profile.extent());
  for (const Convolution& c : s.convolutions)
    for (double v : c.radius.value)
      margin = std::max(margin, v * c.options.lambda);
  if (!lo.allFinite()) lo = hi = Vec3::Zero();
  return skin::frameBounds(lo - Vec3::Constant(margin), hi + Vec3::Constant(margin), 35,
                           double(s.preview.render.width) / s.preview.render.height);
}

std::size_t writeSheets(const Scene& s, const std::vector<morph::Timeline>& timelines,
                        const std::string& dir, const skin::Camera& camera) {
  std::size_t files = 0;
  const int frames = s.last - s.first + 1;
  if (s.preview.sheet > 0) {
    const int n = std::min(s.preview.sheet, frames);
    skin::RenderOptions tile = s.preview.render;
    tile.width = std::max(1, tile.width / 4);
    tile.height = std::max(1, tile.height / 4);
    std::vector<skin::Image> tiles(n);
    std::vector<int> labels(n);
    for (int k = 0; k < n; ++k) {
      labels[k] = n == 1 ? s.first : s.first + int(std::lround(double(k) * (frames - 1) / (n - 1)));
      tiles[k] = renderFrame(s, timelines, labels[k], camera, tile);
    }
    const int columns = int(std::ceil(std::sqrt(double(n))));
    skin::writePng((fs::path(dir) / (s.preview.name + ".sheet.png")).string(),
                   skin::contactSheet(tiles, labels, columns));
    ++files;
  }
  if (s.preview.figure > 0) {
    // The paper's figures: the curves of several times, dark blue (first) to yellow (last).
    skin::Image img;
    img.width = s.preview.render.width;
    img.height = s.preview.render.height;
    img.rgba.assign(std::size_t(img.width) * img.height, {1, 1, 1, 1});
    img.z.assign(img.rgba.size(), INFINITY);
    img.normal.assign(img.rgba.size(), Eigen::Vector3f::Zero());
    const int n = std::min(s.preview.figure, frames);
    for (int k = 0; k < n; ++k) {
      const double u = n == 1 ? 0.0 : double(k) / (n - 1);
      const int f = s.first + int(std::lround(u * (frames - 1)));
      const Eigen::Vector3f color = (1 - float(u)) * Eigen::Vector3f(0.02f, 0.04f, 0.35f) +
                                    float(u) * Eigen::Vector3f(0.95f, 0.8f, 0.05f);
      for (const morph::Curve& c : evaluate(s, timelines, f))
        skin::drawCurve(img, camera, s.preview.render, c.points, color);
    }
    skin::writePng((fs::path(dir) / (s.preview.name + ".figure.png")).string(), img);
    ++files;
  }
  return files;
}

FrameStats writeFrame(const Scene& s, const std::vector<morph::Timeline>& timelines, int f,
                      const std::string& dir, bool skipExisting, const skin::Camera* camera) {
  FrameStats stats;
  if (skipExisting) {
    const std::vector<std::string> files = frameFiles(s, dir, f);
    if (std::all_of(files.begin(), files.end(),
                    [](const std::string& p) { return fs::exists(p); })) {
      stats.kept = files.size();
      return stats;
    }
  }
  auto write = [&](const std::string& path, auto&& writer) {
    if (skipExisting && fs::exists(path)) {
      ++stats.kept;
      return;
    }
    writer(path);
    ++stats.written;
    stats.bytes += fs::file_size(path);
  };
  const FrameSkins k = buildSkins(s, timelines, f);
  if (s.curveFormat != "none")
    for (std::size_t i = 0; i < s.skeletons.size(); ++i)
      if (s.skeletons[i].writeCurve)
        write(frameName(dir, s.skeletons[i].name, f, s.curveFormat),
              [&](const std::string& p) { morph::writePolyline(p, k.curves[i].points); });
  for (std::size_t t = 0; t < s.tubes.size(); ++t) {
    write(frameName(dir, s.tubes[t].name, f, s.meshFormat),
          [&](const std::string& p) { skin::writeMesh(p, k.tubes[t]); });
    if (k.tight[t]) stats.tightTubes.push_back(int(t));
  }
  for (std::size_t c = 0; c < s.convolutions.size(); ++c) {
    const Convolution& cv = s.convolutions[c];
    if (s.vdb)
      write(frameName(dir, cv.name, f, "vdb"), [&](const std::string& p) {
        skin::writeVdb(p, {k.grids[c].surface, k.grids[c].density});
      });
    if (cv.mesh)
      write(frameName(dir, cv.name, f, s.meshFormat), [&](const std::string& p) {
        skin::writeMesh(p, skin::meshLevelSet(*k.grids[c].surface, cv.adaptivity));
      });
  }
  if (camera && s.preview.enabled) {
    const skin::Image img = renderSkins(s, k, *camera, s.preview.render);
    write(frameName(dir, s.preview.name, f, "exr"),
          [&](const std::string& p) { skin::writeExr(p, img); });
    write(frameName(dir, s.preview.name, f, "png"),
          [&](const std::string& p) { skin::writePng(p, img); });
  }
  return stats;
}

const char* demoScene() {
  return R"(# The embedded demo: figure 5 of Lazarus 1995, a segment becoming a spiral (method Q),
# with a tube and a convolution skin.
version = 1

[timeline]
fps = 24
frames = [1, 48]

[output]
folder = "out"
curves = "obj"
meshes = "obj"
vdb = true

[[skeleton]]
name = "fig5"
samples = 40
method = "q"

  [[skeleton.key]]
  frame = 1
  line = { from = [0, 0, 0], to = [0, 0, 6] }

  [[skeleton.key]]
  frame = 48
  spiral = { r0 = 2.0, r1 = 0.4, height = 1.5, turns = 2.5 }

[[tube]]
name = "fig5_tube"
skeleton = "fig5"
radius = 0.12
sides = 16
caps = "round"

[[convolution]]
name = "fig5_blob"
skeletons = ["fig5"]
radius = 0.2
voxel = 0.04
)";
}

}  // namespace scene
