#include "skelmorph/scene/edit.h"

#include <algorithm>
#include <string>
#include <utility>

#include "skelmorph/morph/curve_io.h"
#include "skelmorph/scene/clearance.h"
#include "skelmorph/scene/deform.h"

namespace skelmorph::scene {

namespace {

[[noreturn]] void refuse(const Scene& s, const Key& k, const std::string& what) {
  if (k.line > 0) throw SceneError(s.path, k.line, k.column, what);
  throw SceneError(s.path + ": " + what);
}

// Key points as the scene holds them (Limits::keyPoints): keys, shapes and file rests, and
// `samples` more for each of them that a skeleton resamples.
long long heldKeyPoints(const Scene& s) {
  long long n = 0;
  for (const Skeleton& sk : s.skeletons) {
    for (const Key& k : sk.keys)
      n += static_cast<long long>(k.points.size()) + sk.options.samples;
    for (const Shape& sh : sk.shapes)
      n += static_cast<long long>(sh.points.size()) + sk.options.samples;
  }
  for (const Deform& d : s.deforms)
    if (!d.restPoints.empty())
      n += static_cast<long long>(d.restPoints.size()) + s.skeletons[d.skeleton].options.samples;
  return n;
}

// Without `samples`, every key and shape has key 0's point count (the parser's messages).
void requireCounts(const Scene& s, const Skeleton& sk, std::size_t key) {
  if (sk.options.samples != 0) return;
  const std::string w = "skeleton '" + sk.name + "'";
  const std::size_t count = sk.keys[0].points.size();
  for (std::size_t k = 1; k < sk.keys.size(); ++k)
    if (sk.keys[k].points.size() != count)
      refuse(s, sk.keys[key == 0 ? k : key],
             w + " key " + std::to_string(k) + " has " + std::to_string(sk.keys[k].points.size()) +
                 " points, key 0 has " + std::to_string(count) +
                 "; set samples to resample the keys");
  for (const Shape& sh : sk.shapes)
    if (sh.points.size() != count)
      refuse(s, sk.keys[key],
             w + " shape '" + sh.name + "' has " + std::to_string(sh.points.size()) +
                 " points, key 0 has " + std::to_string(count) + "; set samples to resample them");
}

// A skeleton that turned open or closed: its shapes and file rests of that kind, its tubes
// following.
void requireKind(Scene& s, std::size_t i, std::size_t key) {
  Skeleton& sk = s.skeletons[i];
  const bool closed =
      std::all_of(sk.keys.begin(), sk.keys.end(), [](const Key& k) { return k.closed; });
  if (closed == sk.options.blend.closed) return;
  const std::string w = "skeleton '" + sk.name + "' key " + std::to_string(key) + " points";
  const std::string kind = closed ? " makes the skeleton a loop" : " makes the skeleton open";
  for (const Shape& sh : sk.shapes)
    refuse(s, sk.keys[key],
           w + kind + " and its shape '" + sh.name + "' is not; the shapes of " +
               (closed ? "a loop are loops" : "an open curve are open curves"));
  for (const Deform& d : s.deforms)
    if (d.skeleton == int(i) && !d.restPoints.empty())
      refuse(s, sk.keys[key],
             w + kind + " and the rest of deform '" + d.name + "' (" + d.restFile + ") is not");
  sk.options.blend.closed = closed;
  for (Tube& t : s.tubes)
    if (t.skeleton == int(i)) t.options.closed = closed;
}

}  // namespace

Scene withKeyPoints(const Scene& s, std::size_t skeleton, std::size_t key,
                    std::vector<morph::Vec3> points, const Limits& limits) {
  if (skeleton >= s.skeletons.size())
    throw morph::InvalidArgument(s.path + ": skeleton " + std::to_string(skeleton) +
                                 " is not one of the scene's " +
                                 std::to_string(s.skeletons.size()) + " skeletons");
  const Skeleton& old = s.skeletons[skeleton];
  if (key >= old.keys.size())
    throw morph::InvalidArgument(s.path + ": skeleton '" + old.name + "' has " +
                                 std::to_string(old.keys.size()) + " keys; there is no key " +
                                 std::to_string(key));
  const Key& k = old.keys[key];
  const std::string w = "skeleton '" + old.name + "' key " + std::to_string(key) + " points";
  morph::snapClosure(points);  // as the parser reads `points`
  try {
    morph::validatePolyline(points, w.c_str());
  } catch (const morph::InvalidCurve& e) {
    refuse(s, k, e.what());
  }
  const long long held = heldKeyPoints(s) - static_cast<long long>(k.points.size()) +
                         static_cast<long long>(points.size());
  if (held > limits.keyPoints)
    refuse(s, k,
           w + " brings the scene's keys to " + std::to_string(held) +
               " points; the largest scene accepted has " + std::to_string(limits.keyPoints) +
               " key points in all");
  Scene out = s;
  Key& edited = out.skeletons[skeleton].keys[key];
  edited.closed = morph::isClosed(points);
  edited.points = std::move(points);
  requireCounts(out, out.skeletons[skeleton], key);
  requireKind(out, skeleton, key);
  return out;
}

PreparedScene reprepare(const PreparedScene& p, const Scene& edited, std::size_t skeleton,
                        const io::Interrupter* interrupter) {
  const std::size_t n = edited.skeletons.size();
  if (skeleton >= n || p.timelines.size() != n || p.deforms.size() != edited.deforms.size())
    throw morph::InvalidArgument(edited.path + ": reprepare: a prepared scene of " +
                                 std::to_string(p.timelines.size()) +
                                 " skeletons for another scene");
  PreparedScene out{edited, p.timelines.share(), {}, {}};
  out.timelines.rebuild(out.scene, skeleton, p.scene, interrupter);
  bool avoid = false;
  for (std::size_t i = 0; i < n; ++i)
    if (edited.skeletons[i].selfIntersection == SelfIntersection::Avoid) {
      avoid = true;  // p's timeline holds p's choice: from the scene's own options again
      if (i != skeleton) out.timelines.rebuild(out.scene, i, p.scene, interrupter);
    }
  if (avoid) {
    out.choices = avoidSelfIntersections(out.scene, out.timelines, interrupter);
    out.deforms = bindDeforms(out.scene, out.timelines, interrupter);
    return out;
  }
  // The skeleton and its descendants (parents come first) are placed anew on every frame.
  std::vector<bool> moved(n, false);
  moved[skeleton] = true;
  for (std::size_t i = skeleton + 1; i < n; ++i)
    if (const int parent = edited.skeletons[i].parent; parent >= 0 && moved[std::size_t(parent)])
      moved[i] = true;
  out.deforms = rebindDeforms(out.scene, out.timelines, p.deforms, moved, interrupter);
  return out;
}

}  // namespace skelmorph::scene
