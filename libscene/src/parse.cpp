#include "skelmorph/scene/scene.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <unordered_map>

#include <toml++/toml.h>

#include "skelmorph/io/input.h"
#include "skelmorph/io/names.h"
#include "skelmorph/morph/curve_io.h"
#include "skelmorph/morph/resample.h"
#include "skelmorph/morph/rotation.h"
#include "skelmorph/morph/shapes.h"
#include "skelmorph/scene/record.h"
#include "skelmorph/skin/error.h"
#include "skelmorph/vdb/velocity.h"

namespace skelmorph::scene {
namespace {

namespace fs = std::filesystem;
using morph::Vec3;

class Parser {
 public:
  Parser(std::string file, std::string baseDir, const Limits& limits)
      : file_(std::move(file)), base_(std::move(baseDir)), limits_(limits) {}

  [[noreturn]] void fail(const toml::source_region& r, const std::string& msg) const {
    throw SceneError(file_, int(r.begin.line), int(r.begin.column), msg);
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
  // One of the names of an enum's table (the same table as the command line's).
  template <class E, std::size_t N>
  E choice(const toml::node& n, const std::string& what, const io::NameTable<E, N>& table) const {
    const std::string v = text(n, what);
    if (const std::optional<E> e = io::valueOf(table, v)) return *e;
    fail(n.source(), what + " is '" + v + "'; expected one of " + quoted(table));
  }
  // A table's names: "'a', 'b', 'c'".
  template <class E, std::size_t N>
  static std::string quoted(const io::NameTable<E, N>& table) {
    std::string list;
    for (const auto& o : table)
      list += (list.empty() ? "" : ", ") + ("'" + std::string(o.name) + "'");
    return list;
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
      f.interp = choice(*i, what + " interp", morph::kFieldInterpNames);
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

  // A key curve made from parameters: its name in a key, the parameters it takes, the least
  // sample count (4 for a closed shape: 3 points and the first again), and how it is made from
  // the table (named `w` in messages) and the checked sample count.
  struct Generator {
    std::string name;
    std::vector<std::string> keys;
    int leastSamples;
    std::vector<Vec3> (*make)(const Parser& p, const toml::table& t, const std::string& w,
                              int samples);
  };

  static const std::vector<Generator>& generators() {
    static const std::vector<Generator> table{
        {"line",
         {"from", "to", "samples"},
         2,
         [](const Parser& p, const toml::table& t, const std::string& w, int n) {
           return morph::lineCurve(p.vec3(p.require(t, "from", w), w + " from"),
                                   p.vec3(p.require(t, "to", w), w + " to"), n);
         }},
        {"arc",
         {"radius", "angle", "samples"},
         2,
         [](const Parser& p, const toml::table& t, const std::string& w, int n) {
           return morph::arcCurve(p.positive(t, "radius", w), p.positive(t, "angle", w), n);
         }},
        {"helix",
         {"radius", "pitch", "turns", "samples"},
         2,
         [](const Parser& p, const toml::table& t, const std::string& w, int n) {
           return morph::helixCurve(p.positive(t, "radius", w),
                                    p.number(p.require(t, "pitch", w), w + " pitch"),
                                    p.positive(t, "turns", w), n);
         }},
        {"spiral",
         {"r0", "r1", "height", "turns", "samples"},
         2,
         [](const Parser& p, const toml::table& t, const std::string& w, int n) {
           return morph::spiralCurve(p.number(p.require(t, "r0", w), w + " r0", 0, 1e308),
                                     p.number(p.require(t, "r1", w), w + " r1", 0, 1e308),
                                     p.number(p.require(t, "height", w), w + " height"),
                                     p.positive(t, "turns", w), n);
         }},
        {"spline",
         {"points", "samples"},
         2,  // through control points
         [](const Parser& p, const toml::table& t, const std::string& w, int n) {
           return morph::resampleArcLength(p.points(p.require(t, "points", w), w + " points"), n);
         }},
        {"ring",
         {"radius", "samples"},
         4,
         [](const Parser& p, const toml::table& t, const std::string& w, int n) {
           return morph::ringCurve(p.positive(t, "radius", w), n - 1);
         }},
        {"trefoil",
         {"radius", "samples"},
         4,
         [](const Parser& p, const toml::table& t, const std::string& w, int n) {
           return morph::trefoilCurve(p.positive(t, "radius", w), n - 1);
         }},
        {"figure_eight",
         {"radius", "lift", "samples"},
         4,
         [](const Parser& p, const toml::table& t, const std::string& w, int n) {
           return morph::figureEightCurve(p.positive(t, "radius", w), p.positive(t, "lift", w),
                                          n - 1);
         }},
    };
    return table;
  }

  static const Generator& generator(const std::string& name) {
    for (const Generator& g : generators())
      if (g.name == name) return g;
    throw std::logic_error("no key curve generator '" + name + "'");
  }

  // A number > 0 under `key` of `t` (named `w` in messages).
  double positive(const toml::table& t, const char* key, const std::string& w) const {
    return number(require(t, key, w), w + " " + key, 0, 1e308, true);
  }

  std::vector<Vec3> keyCurve(const toml::table& k, const std::string& what) const {
    static const std::vector<std::string> sources = [] {
      std::vector<std::string> all{"points", "file"};
      for (const Generator& g : generators())
        all.push_back(g.name);
      return all;
    }();
    const toml::node* src = nullptr;
    std::string kind;
    for (const std::string& s : sources)
      if (const toml::node* n = k.get(s)) {
        if (src)
          fail(n->source(), what + " has both '" + kind + "' and '" + s + "'; give one curve");
        src = n, kind = s;
      }
    if (!src)
      fail(k.source(), what +
                           " needs a curve: points, file, line, arc, helix, spiral, spline, "
                           "ring, trefoil or figure_eight");
    if (const toml::node* o = k.get("object"); o && kind != "file")
      fail(o->source(),
           what + ": 'object' picks an object of an OBJ 'file'; this key has '" + kind + "'");
    std::vector<Vec3> pts;
    const std::string w = what + " " + kind;
    auto samples = [&](const toml::table& t, int least = 2) {  // least 4: a closed shape
      const toml::node* n = t.get("samples");
      const int count =
          n ? integer(*n, w + " samples", 2, morph::kMaxCurvePoints) : morph::kGeneratorSamples;
      if (count < least)
        fail(n->source(), w + " samples is " + std::to_string(count) +
                              "; a closed curve needs at least 4 (3 points and the first again)");
      claimKeyPoints(count, n ? *n : *src, w);
      return count;
    };
    try {
      if (kind == "points") {
        pts = points(*src, w);
        morph::snapClosure(pts);  // a last point within round-off of the first closes the loop
        claimKeyPoints(static_cast<long long>(pts.size()), *src, w);
      } else if (kind == "file") {
        const fs::path p = fs::path(base_) / text(*src, w);
        const toml::node* object = k.get("object");
        try {
          pts = morph::readPolyline(
              p.string(),
              object ? std::optional<std::string>(text(*object, w + " object")) : std::nullopt);
        } catch (const io::InputError& e) {
          fail(src->source(), e.what());
        }
        claimKeyPoints(static_cast<long long>(pts.size()), *src, w);
      } else {
        const toml::table* t = src->as_table();
        if (!t) fail(src->source(), w + " must be a table, e.g. { radius = 1, ... }");
        const Generator& g = generator(kind);
        checkKeys(*t, g.keys, w);
        pts = g.make(*this, *t, w, samples(*t, g.leastSamples));
      }
      morph::validatePolyline(pts, w.c_str());
    } catch (const SceneError&) {
      throw;
    } catch (const io::InputError& e) {
      fail(src->source(), e.what());
    }
    return pts;
  }

  // The scene: one function per TOML table, in the order of docs/scene-format.md.
  Scene parse(const std::string& textIn) {
    toml::table root;
    try {
      root = toml::parse(textIn, file_);
    } catch (const toml::parse_error& e) {
      fail(e.source(), std::string(e.description()));
    }
    Scene s;
    s.path = file_;
    checkKeys(
        root,
        {"version", "timeline", "output", "skeleton", "tube", "convolution", "deform", "preview"},
        "the scene");
    const int version = integer(require(root, "version", "the scene"), "version", 1, 1000);
    if (version != 1)
      fail(root.get("version")->source(), "version " + std::to_string(version) +
                                              " is not supported; this skelmorph reads version 1");
    if (const toml::node* n = root.get("timeline")) timeline(*n, s);
    if (const toml::node* n = root.get("output")) output(*n, s);
    if (const toml::node* n = root.get("skeleton")) skeletons(*n, s);
    if (s.skeletons.empty())
      fail(root.source(), "the scene defines no [[skeleton]]; there is nothing to animate");
    hierarchy(s);
    if (const toml::node* n = root.get("tube")) tubes(*n, s);
    if (const toml::node* n = root.get("convolution")) convolutions(*n, s);
    if (const toml::node* n = root.get("deform")) deforms(*n, s);
    if (const toml::node* n = root.get("preview")) preview(*n, s);
    return s;
  }

  // Names (outputs, shapes) are letters, digits, '_' and '-'; `what` names the name's owner.
  void requireName(const toml::node& n, const std::string& name, const std::string& what) const {
    if (name.empty() || name.find_first_not_of(
                            "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-") !=
                            std::string::npos)
      fail(n.source(), what + "name '" + name + "' must be letters, digits, '_' or '-'");
  }

  // Output names are valid names, unique across the scene.
  void claim(const toml::node& n, const std::string& name) {
    requireName(n, name, "");
    if (!names_.insert(name).second) fail(n.source(), "name '" + name + "' is used twice");
  }

  // The skeleton named by the string at `n` (an index into the sorted s.skeletons).
  int findSkeleton(const toml::node& n, const std::string& what) const {
    const std::string name = text(n, what);
    const auto it = skeletonIndex_.find(name);
    if (it == skeletonIndex_.end())
      fail(n.source(), what + " names skeleton '" + name + "', which the scene does not define");
    return it->second;
  }

  // Parents resolved by name (a map), then skeletons sorted parents before children (the
  // order of a depth-first walk up each chain, without recursion); a cycle or more than
  // kMaxHierarchyDepth ancestors is an error at the skeleton's 'parent'.
  void hierarchy(Scene& s) {
    const std::size_t n = s.skeletons.size();
    for (std::size_t i = 0; i < n; ++i)
      skeletonIndex_[s.skeletons[i].name] = int(i);
    for (std::size_t i = 0; i < n; ++i)
      if (!parentNames_[i].empty())
        s.skeletons[i].parent =
            findSkeleton(*parentNodes_[i], "skeleton '" + s.skeletons[i].name + "' parent");
    std::vector<int> order, state(n, 0), chain;  // state: 0 new, 1 on the chain, 2 placed
    for (std::size_t start = 0; start < n; ++start) {
      chain.clear();
      for (int i = int(start); i >= 0 && state[i] != 2; i = s.skeletons[i].parent) {
        if (state[i] == 1)
          fail(parentNodes_[i]->source(),
               "skeleton '" + s.skeletons[i].name + "' is its own ancestor");
        state[i] = 1;
        chain.push_back(i);
      }
      for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
        state[*it] = 2;
        order.push_back(*it);
      }
    }
    std::vector<std::size_t> depth(n, 0);  // ancestors; parents come first in `order`
    for (int i : order)
      if (const int p = s.skeletons[i].parent;
          p >= 0 && (depth[i] = depth[p] + 1) > kMaxHierarchyDepth)
        fail(parentNodes_[i]->source(), "skeleton '" + s.skeletons[i].name + "' has more than " +
                                            std::to_string(kMaxHierarchyDepth) +
                                            " ancestors; the deepest hierarchy accepted");
    std::vector<int> newIndex(n);
    for (std::size_t k = 0; k < order.size(); ++k)
      newIndex[order[k]] = int(k);
    std::vector<Skeleton> sorted;
    sorted.reserve(n);
    for (int i : order) {
      sorted.push_back(std::move(s.skeletons[i]));
      if (sorted.back().parent >= 0) sorted.back().parent = newIndex[sorted.back().parent];
    }
    s.skeletons = std::move(sorted);
    skeletonIndex_.clear();
    for (std::size_t i = 0; i < n; ++i)
      skeletonIndex_[s.skeletons[i].name] = int(i);
  }

  void timeline(const toml::node& n, Scene& s) const {
    const toml::table* t = n.as_table();
    if (!t) fail(n.source(), "[timeline] must be a table");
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

  void output(const toml::node& n, Scene& s) const {
    const toml::table* t = n.as_table();
    if (!t) fail(n.source(), "[output] must be a table");
    checkKeys(*t, {"folder", "curves", "meshes", "vdb", "up_axis", "mdd", "velocity", "precision"},
              "[output]");
    if (const toml::node* f = t->get("folder")) {
      s.folder = text(*f, "folder");
      if (s.folder.empty()) fail(f->source(), "folder is empty; give a folder (\".\" for here)");
    }
    if (const toml::node* f = t->get("curves"))
      s.curveFormat = io::nameOf(kCurveFormatNames, choice(*f, "curves", kCurveFormatNames));
    if (const toml::node* f = t->get("meshes"))
      s.meshFormat = io::nameOf(kMeshFormatNames, choice(*f, "meshes", kMeshFormatNames));
    if (const toml::node* f = t->get("vdb")) s.vdb = boolean(*f, "vdb");
    if (const toml::node* f = t->get("up_axis")) s.up = choice(*f, "up_axis", morph::kUpAxisNames);
    if (const toml::node* f = t->get("mdd")) s.mdd = boolean(*f, "mdd");
    if (const toml::node* f = t->get("precision"))
      s.precision = choice(*f, "precision", skin::kPrecisionNames);
    if (const toml::node* f = t->get("velocity")) {
      s.velocity = text(*f, "velocity");
      const std::string error = vdb::velocityNameError(s.velocity, "velocity");
      if (!error.empty()) fail(f->source(), error);
    }
  }

  void skeletons(const toml::node& n, Scene& s) {
    const toml::array* arr = n.as_array();
    if (!arr) fail(n.source(), "skeleton must be an array of tables: [[skeleton]]");
    for (const toml::node& item : *arr) {
      const toml::table* t = item.as_table();
      if (!t) fail(item.source(), "each [[skeleton]] must be a table");
      checkKeys(*t,
                {"name", "samples", "method", "frame", "roll", "interpolation", "twist_mode",
                 "speed", "parent", "at", "write_curve", "self_intersection", "key", "shape"},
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
        o.blend.method = choice(*f, w + " method", morph::kMethodNames);
      if (const toml::node* f = t->get("frame"))
        o.blend.frame = choice(*f, w + " frame", morph::kFrameTypeNames);
      if (const toml::node* f = t->get("roll"))
        o.blend.roll = choice(*f, w + " roll", morph::kRollNames);
      if (const toml::node* f = t->get("interpolation"))
        o.interp = choice(*f, w + " interpolation", morph::kTimelineInterpNames);
      if (const toml::node* f = t->get("twist_mode"))
        o.blend.twistMode = choice(*f, w + " twist_mode", morph::kTwistModeNames);
      if (const toml::node* f = t->get("speed")) {
        o.blend.speed = field(*f, w + " speed", 0.0, true);
        if (o.interp == morph::TimelineOptions::Interp::Smooth)
          fail(f->source(), w + ": a speed field needs interpolation = \"linear\"");
      }
      if (const toml::node* f = t->get("write_curve"))
        sk.writeCurve = boolean(*f, w + " write_curve");
      if (const toml::node* f = t->get("self_intersection"))
        sk.selfIntersection = choice(*f, w + " self_intersection", kSelfIntersectionNames);
      if (const toml::node* f = t->get("at")) sk.attachAt = number(*f, w + " at", 0.0, 1.0);
      parentNames_.push_back(t->get("parent") ? text(*t->get("parent"), w + " parent") : "");
      parentNodes_.push_back(t->get("parent"));
      const toml::array* keys = require(*t, "key", w).as_array();
      if (!keys || keys->empty()) fail(t->source(), w + " needs at least one [[skeleton.key]]");
      for (std::size_t i = 0; i < keys->size(); ++i) {
        const toml::table* kt = (*keys)[i].as_table();
        const std::string kw = w + " key " + std::to_string(i);
        if (!kt) fail((*keys)[i].source(), kw + " must be a table");
        checkKeys(*kt,
                  {"frame", "twist", "points", "file", "object", "line", "arc", "helix", "spiral",
                   "spline", "ring", "trefoil", "figure_eight", "closed"},
                  kw);
        Key key;
        key.line = int(kt->source().begin.line);
        key.column = int(kt->source().begin.column);
        const toml::node& fn = require(*kt, "frame", kw);
        key.frame = number(fn, kw + " frame");
        if (!sk.keys.empty() && !(key.frame > sk.keys.back().frame))
          fail(fn.source(),
               kw + " is at frame " + std::to_string(key.frame) + "; key frames must increase");
        if (o.samples != 0) claimKeyPoints(o.samples, *kt, kw + " resampled");
        key.points = keyCurve(*kt, kw);
        key.closed = closedCurve(*kt, kw, key.points);
        if (const toml::node* tw = kt->get("twist"))
          key.twist = field(*tw, kw + " twist", -1e308, false);
        if (o.samples == 0 && !sk.keys.empty() && key.points.size() != sk.keys[0].points.size())
          fail(kt->source(), kw + " has " + std::to_string(key.points.size()) +
                                 " points, key 0 has " + std::to_string(sk.keys[0].points.size()) +
                                 "; set samples to resample the keys");
        sk.keys.push_back(std::move(key));
      }
      // A loop when every key is: its in-betweens are closed (morph::closeChain) and its tubes
      // close on themselves; with open keys among them the blend is open.
      o.blend.closed =
          std::all_of(sk.keys.begin(), sk.keys.end(), [](const Key& k) { return k.closed; });
      if (const toml::node* shapes = t->get("shape")) blendShapes(*shapes, w, sk);
      s.skeletons.push_back(std::move(sk));
    }
  }

  // Closed: given (`closed = true` closes the points by repeating the first), or a curve whose
  // last point is its first (files, ring, trefoil...).
  bool closedCurve(const toml::table& t, const std::string& w,
                   std::vector<morph::Vec3>& points) const {
    bool closed = morph::isClosed(points);
    if (const toml::node* c = t.get("closed")) {
      closed = boolean(*c, w + " closed");
      if (closed && !morph::isClosed(points)) {
        if (points.size() < 3)
          fail(c->source(), w + " is closed but has " + std::to_string(points.size()) +
                                " points; a loop needs at least 3");
        points.push_back(points.front());
        morph::validatePolyline(points, w.c_str());
      }
    }
    return closed;
  }

  // [[skeleton.shape]]: targets mixed into the skeleton's one key (docs/blend-shapes.md).
  void blendShapes(const toml::node& n, const std::string& w, Skeleton& sk) const {
    const toml::array* arr = n.as_array();
    if (!arr || arr->empty())
      fail(n.source(), w + " shape must be an array of tables: [[skeleton.shape]]");
    if (sk.keys.size() != 1)
      fail(n.source(), w + " has " + std::to_string(sk.keys.size()) +
                           " keys and blend shapes; shapes mix into one key, the base (Blender's "
                           "Basis): animate the shapes' weights instead of keys");
    if (!sk.options.blend.speed.empty())
      fail(n.source(), w + ": a speed field blends keys in time; shapes are mixed by weights");
    const std::size_t count = pointCount(sk);
    for (std::size_t i = 0; i < arr->size(); ++i) {
      const toml::table* t = (*arr)[i].as_table();
      const std::string sw = w + " shape " + std::to_string(i);
      if (!t) fail((*arr)[i].source(), sw + " must be a table");
      checkKeys(*t,
                {"name", "weight", "mask", "twist", "points", "file", "object", "line", "arc",
                 "helix", "spiral", "spline", "ring", "trefoil", "figure_eight", "closed"},
                sw);
      Shape sh;
      sh.line = int(t->source().begin.line);
      sh.column = int(t->source().begin.column);
      const toml::node& nameNode = require(*t, "name", sw);
      sh.name = text(nameNode, sw + " name");
      requireName(nameNode, sh.name, sw + " ");
      for (const Shape& other : sk.shapes)
        if (other.name == sh.name)
          fail(nameNode.source(), w + " has two shapes named '" + sh.name + "'");
      const std::string nw = w + " shape '" + sh.name + "'";
      if (sk.options.samples != 0) claimKeyPoints(sk.options.samples, *t, nw + " resampled");
      sh.points = keyCurve(*t, nw);
      if (closedCurve(*t, nw, sh.points) != sk.options.blend.closed)
        fail(t->source(),
             nw + (sk.options.blend.closed
                       ? " is open and the key is a loop; the shapes of a loop are loops"
                       : " is closed and the key is open; the shapes of an open "
                         "curve are open curves"));
      if (sk.options.samples != 0) {
        sh.points = morph::resampleArcLength(sh.points, sk.options.samples);
        try {
          morph::validatePolyline(
              sh.points,
              (nw + " resampled to " + std::to_string(sk.options.samples) + " points").c_str());
        } catch (const morph::InvalidCurve& e) {
          fail(t->source(), e.what());
        }
      } else if (sh.points.size() != count) {
        fail(t->source(), nw + " has " + std::to_string(sh.points.size()) + " points, key 0 has " +
                              std::to_string(count) + "; set samples to resample them");
      }
      if (const toml::node* f = t->get("twist")) sh.twist = field(*f, nw + " twist", -1e308, false);
      if (const toml::node* f = t->get("mask")) sh.mask = field(*f, nw + " mask", -1e308, false);
      if (const toml::node* f = t->get("weight")) weightCurve(*f, nw + " weight", sh);
      sk.shapes.push_back(std::move(sh));
    }
  }

  // A shape's weight: a number, or {frames = [...], values = [...], interp} (a slider's keys).
  void weightCurve(const toml::node& n, const std::string& what, Shape& sh) const {
    if (n.is_number()) {
      sh.weightFrames = {0.0};
      sh.weightValues = {number(n, what, -1e6, 1e6)};
      return;
    }
    const toml::table* t = n.as_table();
    if (!t) fail(n.source(), what + " must be a number or {frames = [...], values = [...]}");
    checkKeys(*t, {"frames", "values", "interp"}, what);
    const toml::array* frames = require(*t, "frames", what).as_array();
    const toml::array* values = require(*t, "values", what).as_array();
    if (!frames || !values) fail(t->source(), what + ": frames and values must be arrays");
    if (frames->size() != values->size() || frames->empty())
      fail(t->source(), what + ": " + std::to_string(frames->size()) + " frames and " +
                            std::to_string(values->size()) +
                            " values; expected as many, at least 1");
    sh.weightFrames.clear();
    sh.weightValues.clear();
    for (std::size_t k = 0; k < frames->size(); ++k) {
      sh.weightFrames.push_back(number((*frames)[k], what + " frame", -1e9, 1e9));
      if (k > 0 && !(sh.weightFrames[k] > sh.weightFrames[k - 1]))
        fail((*frames)[k].source(), what + ": frames must increase");
      sh.weightValues.push_back(number((*values)[k], what + " value", -1e6, 1e6));
    }
    if (const toml::node* i = t->get("interp"))
      sh.weightInterp = choice(*i, what + " interp", morph::kFieldInterpNames);
  }

  void tubes(const toml::node& n, Scene& s) {
    const toml::array* arr = n.as_array();
    if (!arr) fail(n.source(), "tube must be an array of tables: [[tube]]");
    for (const toml::node& item : *arr) {
      const toml::table* t = item.as_table();
      if (!t) fail(item.source(), "each [[tube]] must be a table");
      checkKeys(*t,
                {"name", "skeleton", "radius", "sides", "profile", "rotation", "caps", "cap_rings",
                 "uv", "limit_radius"},
                "[[tube]]");
      Tube tube;
      const toml::node& nameNode = require(*t, "name", "[[tube]]");
      tube.name = text(nameNode, "name");
      claim(nameNode, tube.name);
      const std::string w = "tube '" + tube.name + "'";
      tube.skeleton = findSkeleton(require(*t, "skeleton", w), w + " skeleton");
      tube.options.closed = s.skeletons[tube.skeleton].options.blend.closed;  // no caps then
      skin::TubeOptions& o = tube.options;
      o.radius = field(require(*t, "radius", w), w + " radius", 0.0, true);
      skin::ProfileChoice profile;
      if (const toml::node* f = t->get("sides"))
        profile.sides = integer(*f, w + " sides", 3, skin::kMaxProfilePoints);
      if (const toml::node* f = t->get("rotation")) profile.rotation = number(*f, w + " rotation");
      try {
        if (const toml::node* p = t->get("profile")) {
          if (p->is_string()) {
            profile.name = io::nameOf(skin::kProfileShapeNames,
                                      choice(*p, w + " profile", skin::kProfileShapeNames));
          } else if (const toml::array* a = p->as_array()) {
            profile.polygon.emplace();
            for (const toml::node& q : *a) {
              const toml::array* yz = q.as_array();
              if (!yz || yz->size() != 2) fail(q.source(), w + " profile points must be [y, z]");
              profile.polygon->push_back(
                  skin::Vec2(number((*yz)[0], w + " profile"), number((*yz)[1], w + " profile")));
            }
          } else {
            fail(p->source(), w + " profile must be \"circle\", \"square\" or [[y, z], ...]");
          }
        }
        o.profile = skin::resolveProfile(profile);
      } catch (const SceneError&) {
        throw;
      } catch (const io::InputError& e) {
        fail(t->source(), w + ": " + e.what());
      }
      if (const toml::node* f = t->get("caps")) {
        o.caps = choice(*f, w + " caps", skin::kCapsNames);
      }
      if (const toml::node* f = t->get("cap_rings"))
        o.capRings = integer(*f, w + " cap_rings", 1, skin::kMaxCapRings);
      if (const toml::node* f = t->get("uv"))
        o.uvUnits = choice(*f, w + " uv", skin::kUvUnitsNames);
      if (const toml::node* f = t->get("limit_radius"))
        o.limitRadius = boolean(*f, w + " limit_radius");
      // The tubes of a frame are built together: their triangles count against one limit.
      tubeTriangles_ += double(skin::tubeSize(pointCount(s.skeletons[tube.skeleton]), o).triangles);
      if (tubeTriangles_ > limits_.frameTriangles)
        fail(nameNode.source(), w + " brings the tubes of a frame to " +
                                    std::to_string(static_cast<long long>(tubeTriangles_)) +
                                    " triangles; the limit is " +
                                    std::to_string(static_cast<long long>(limits_.frameTriangles)) +
                                    ": fewer sides or fewer samples");
      o.maxTriangles = limits_.frameTriangles;
      s.tubes.push_back(std::move(tube));
    }
  }

  void convolutions(const toml::node& n, Scene& s) {
    const toml::array* arr = n.as_array();
    if (!arr) fail(n.source(), "convolution must be an array of tables: [[convolution]]");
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
        c.options.lambda = number(*f, w + " lambda", 1.0, vdb::kMaxLambda, true);
      if (const toml::node* f = t->get("adaptivity"))
        c.adaptivity = number(*f, w + " adaptivity", 0.0, 1.0);
      if (const toml::node* f = t->get("mesh")) c.mesh = boolean(*f, w + " mesh");
      s.convolutions.push_back(std::move(c));
    }
  }

  // [[deform]]: the user's mesh following a skeleton (docs/deform.md, "In scenes").
  void deforms(const toml::node& n, Scene& s) {
    const toml::array* arr = n.as_array();
    if (!arr) fail(n.source(), "deform must be an array of tables: [[deform]]");
    for (const toml::node& item : *arr) {
      const toml::table* t = item.as_table();
      if (!t) fail(item.source(), "each [[deform]] must be a table");
      checkKeys(
          *t,
          {"name", "skeleton", "mesh", "object", "rest", "zone", "falloff", "format", "formats"},
          "[[deform]]");
      Deform d;
      d.line = int(t->source().begin.line);
      d.column = int(t->source().begin.column);
      const toml::node& nameNode = require(*t, "name", "[[deform]]");
      d.name = text(nameNode, "name");
      claim(nameNode, d.name);
      const std::string w = "deform '" + d.name + "'";
      d.skeleton = findSkeleton(require(*t, "skeleton", w), w + " skeleton");
      deformMesh(*t, w, d);
      deformRest(*t, w, s.skeletons[d.skeleton], d);
      if (const toml::node* f = t->get("zone"))
        d.options.zone = number(*f, w + " zone", 0.0, 1e308, true);
      deformFalloff(*t, w, d);
      deformFormats(*t, w, d);
      s.deforms.push_back(std::move(d));
    }
  }

  // A [[deform]]'s outputs: `formats` (frame formats and caches, each once), or the one frame
  // format of `format`, or the mesh file's; each frame format one the mesh can be written in
  // (skin::requireCarried: PLY and OFF hold one UV and one normal a vertex).
  void deformFormats(const toml::table& t, const std::string& w, Deform& d) const {
    d.format = d.mesh->format;
    d.frames = {d.format};
    const toml::node* one = t.get("format");
    const toml::node* list = t.get("formats");
    if (one && list)
      fail(list->source(),
           w + ": give 'formats' (a list) or 'format' (one frame format), not both");
    if (one) d.frames = {choice(*one, w + " format", kDeformFormatNames)};
    if (list) {
      const toml::array* a = list->as_array();
      if (!a || a->empty())
        fail(list->source(),
             w + " formats must be a non-empty array of names: " + quoted(kDeformFormatNames) +
                 " (frame files), " + quoted(kPointCacheNames) + " (point caches)");
      d.frames.clear();
      d.listed = true, d.pc2 = false, d.mdd = false;
      std::vector<io::Format> seen;
      for (const toml::node& q : *a) {
        const io::Format f = choice(q, w + " formats", kDeformOutputNames);
        if (std::find(seen.begin(), seen.end(), f) != seen.end())
          fail(q.source(), w + " formats names '" + io::extension(f) + "' twice");
        seen.push_back(f);
        if (f == io::Format::Pc2)
          d.pc2 = true;
        else if (f == io::Format::Mdd)
          d.mdd = true;
        else
          d.frames.push_back(f);
      }
    }
    for (const io::Format f : d.frames) {
      try {
        skin::requireCarried(*d.mesh, f);
      } catch (const io::InputError& e) {
        fail((list ? list : one)->source(),
             w + " cannot be written as " + io::extension(f) + ": " + e.what());
      }
    }
  }

  // A [[deform]]'s falloff: a number (world units) or "20%" of its zone (skin::parseFalloff),
  // kept in world units (the records hash what the files are made of).
  void deformFalloff(const toml::table& t, const std::string& w, Deform& d) const {
    const toml::node* f = t.get("falloff");
    if (!f) return;
    if (!f->is_string()) {
      d.options.falloff = number(*f, w + " falloff", 0.0, 1e308);
      return;
    }
    try {
      skin::parseFalloff(text(*f, w + " falloff"), d.options, "falloff");
      d.options = skin::resolveFalloff(d.options);
    } catch (const skin::InvalidOptions& e) {
      fail(f->source(), w + " " + e.what());
    }
  }

  // A [[deform]]'s mesh (and OBJ object), read once; its bytes' digest for the records.
  void deformMesh(const toml::table& t, const std::string& w, Deform& d) const {
    const toml::node& m = require(t, "mesh", w);
    d.meshPath = (fs::path(base_) / text(m, w + " mesh")).string();
    const toml::node* o = t.get("object");
    if (o) d.object = text(*o, w + " object");
    try {
      const io::Format f = skin::requireUserMeshFormat(d.meshPath, "mesh");
      if (o && f != io::Format::Obj)
        fail(o->source(), w + ": 'object' picks an object of an OBJ mesh; " + d.meshPath + " is " +
                              io::extension(f));
      d.mesh = std::make_shared<const skin::UserMesh>(skin::readUserMesh(d.meshPath, d.object));
      d.meshDigest = fileDigest(d.meshPath, &d.meshBytes);
    } catch (const SceneError&) {
      throw;
    } catch (const io::InputError& e) {
      fail(
          o && std::string(e.what()).find("object") != std::string::npos ? o->source() : m.source(),
          w + " mesh: " + e.what());
    }
  }

  // A [[deform]]'s rest: a key index of its skeleton, or a curve file resampled as its keys.
  void deformRest(const toml::table& t, const std::string& w, const Skeleton& sk, Deform& d) const {
    const toml::node* r = t.get("rest");
    if (!r) return;  // key 0
    if (r->is_integer()) {
      d.restKey = integer(*r, w + " rest (a key index of skeleton '" + sk.name + "')", 0,
                          long(sk.keys.size()) - 1);
      return;
    }
    if (!r->is_string())
      fail(r->source(), w + " rest must be a key index of skeleton '" + sk.name +
                            "' or a curve file (\"rest.xyz\")");
    d.restFile = text(*r, w + " rest");
    const std::string what = w + " rest";
    try {
      d.restPoints = morph::readPolyline((fs::path(base_) / d.restFile).string());
      claimKeyPoints(static_cast<long long>(d.restPoints.size()), *r, what);
      morph::validatePolyline(d.restPoints, what.c_str());
    } catch (const SceneError&) {
      throw;
    } catch (const io::InputError& e) {
      fail(r->source(), e.what());
    }
    if (morph::isClosed(d.restPoints) != sk.options.blend.closed)
      fail(
          r->source(),
          what + (sk.options.blend.closed
                      ? " is open and skeleton '" + sk.name + "' is a loop; a loop's rest is a loop"
                      : " is closed and skeleton '" + sk.name + "' is open; give an open rest"));
    const std::size_t count = pointCount(sk);
    if (sk.options.samples >= 2) {
      claimKeyPoints(sk.options.samples, *r, what + " resampled");
      d.restPoints = morph::resampleArcLength(d.restPoints, sk.options.samples);
      try {
        morph::validatePolyline(
            d.restPoints,
            (what + " resampled to " + std::to_string(sk.options.samples) + " points").c_str());
      } catch (const morph::InvalidCurve& e) {
        fail(r->source(), e.what());
      }
    } else if (d.restPoints.size() != count) {
      fail(r->source(), what + " has " + std::to_string(d.restPoints.size()) +
                            " points, skeleton '" + sk.name + "' has " + std::to_string(count) +
                            "; set the skeleton's samples to resample them");
    }
  }

  void preview(const toml::node& n, Scene& s) {
    const toml::table* t = n.as_table();
    if (!t) fail(n.source(), "[preview] must be a table");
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
      claim(n, p.name);
    }
    if (const toml::node* f = t->get("width"))
      p.render.width = integer(*f, "preview width", 1, preview::kMaxSide);
    if (const toml::node* f = t->get("height"))
      p.render.height = integer(*f, "preview height", 1, preview::kMaxSide);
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
      preview::Camera c;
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
  mutable long long keyPoints_ = 0;       // key points made so far
  std::set<std::string> names_;           // every output name
  std::vector<std::string> parentNames_;  // per skeleton as read, "" for none
  std::vector<const toml::node*> parentNodes_;
  std::unordered_map<std::string, int> skeletonIndex_;
  double tubeTriangles_ = 0;  // triangles of the tubes of one frame
};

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
  std::string text;
  try {
    io::requireRegularFile(path, "scene");
    std::error_code ec;
    const std::uintmax_t bytes = fs::file_size(path, ec);
    if (!ec && bytes > kMaxSceneBytes) tooLarge(path, bytes);
    text = io::readFile(path, kMaxSceneBytes, "scene");
  } catch (const SceneError&) {
    throw;
  } catch (const io::InputError& e) {
    throw SceneError(e.what());
  }
  return parse(text, path, fs::path(path).parent_path().string(), limits);
}

}  // namespace skelmorph::scene