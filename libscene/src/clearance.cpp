#include "skelmorph/scene/clearance.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "skelmorph/io/text.h"
#include "skelmorph/scene/evaluate.h"
#include "skelmorph/skin/error.h"

namespace skelmorph::scene {
namespace {

SelfIntersection stricter(SelfIntersection a, SelfIntersection b) {
  auto rank = [](SelfIntersection p) {
    return p == SelfIntersection::Error   ? 3
           : p == SelfIntersection::Avoid ? 2
           : p == SelfIntersection::Warn  ? 1
                                          : 0;
  };
  return rank(a) >= rank(b) ? a : b;
}

// The curve of skeleton k with its skin's reach: `radius(u)` times `scale` at each point.
skin::ClearanceCurve reachCurve(const morph::Curve& c, const morph::ScalarField& radius,
                                double scale, bool closed) {
  skin::ClearanceCurve out;
  out.points = c.points;
  out.closed = closed && morph::isClosed(c.points);
  const double L = morph::polylineLength(c.points);
  double s = 0;
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    if (i > 0) s += (c.points[i] - c.points[i - 1]).norm();
    out.reach.push_back(scale * radius(s / L));
  }
  return out;
}

// The contacts of the skins that `keep` accepts (all when empty).
std::vector<SkinContact> contactsOf(const Scene& s, const std::vector<morph::Curve>& curves,
                                    double frame, const std::set<std::string>* keep,
                                    const io::Interrupter* interrupter) {
  std::vector<SkinContact> out;
  auto add = [&](const std::string& skinName, const std::vector<int>& skeletons,
                 const std::vector<skin::ClearanceCurve>& cc) {
    if (keep && !keep->count(skinName)) return;
    io::checkInterrupt(interrupter);
    std::vector<skin::Contact> found;
    try {
      found = skin::findContacts(cc, nullptr, interrupter);
    } catch (const skin::InvalidOptions& e) {  // a tangle: one entry says so
      SkinContact k;
      k.frame = frame;
      k.skin = skinName;
      k.skeletonA = s.skeletons[skeletons[0]].name;
      k.skeletonB = k.skeletonA;
      k.policy = SelfIntersection::Ignore;
      for (int i : skeletons)
        k.policy = stricter(k.policy, s.skeletons[i].selfIntersection);
      k.where.clearance = -INFINITY;
      k.tangle = e.what();
      if (k.policy != SelfIntersection::Ignore) out.push_back(k);
      return;
    }
    for (const skin::Contact& c : found) {
      const Skeleton &a = s.skeletons[skeletons[c.curveA]], &b = s.skeletons[skeletons[c.curveB]];
      SkinContact k;
      k.frame = frame;
      k.skin = skinName;
      k.skeletonA = a.name;
      k.skeletonB = b.name;
      k.policy = stricter(a.selfIntersection, b.selfIntersection);
      k.where = c;
      if (k.policy != SelfIntersection::Ignore) out.push_back(k);
    }
  };
  for (const Tube& t : s.tubes) {
    const Skeleton& sk = s.skeletons[t.skeleton];
    add("tube '" + t.name + "'", {t.skeleton},
        {reachCurve(curves[t.skeleton], t.options.radius, t.options.profile.extent(),
                    sk.options.blend.closed)});
  }
  for (const Convolution& c : s.convolutions) {
    std::vector<skin::ClearanceCurve> cc;
    for (std::size_t j = 0; j < c.skeletons.size(); ++j) {
      const int k = c.skeletons[j];
      cc.push_back(
          reachCurve(curves[k], c.radius, c.options.lambda, s.skeletons[k].options.blend.closed));
      // A child that starts on a parent of the same skin is its neighbour there.
      const int parent = s.skeletons[k].parent;
      const auto p = std::find(c.skeletons.begin(), c.skeletons.end(), parent);
      if (parent >= 0 && p != c.skeletons.end()) {
        cc.back().parent = static_cast<int>(p - c.skeletons.begin());
        cc.back().attachArc =
            s.skeletons[k].attachAt * morph::polylineLength(curves[parent].points);
      }
    }
    // findContacts wants parents to be listed anywhere; attachArc within the parent's length.
    add("convolution '" + c.name + "'", c.skeletons, cc);
  }
  return out;
}

// The skins that hold skeleton i, by the names contactsOf gives them.
std::set<std::string> skinsOf(const Scene& s, int i) {
  std::set<std::string> out;
  for (const Tube& t : s.tubes)
    if (t.skeleton == i) out.insert("tube '" + t.name + "'");
  for (const Convolution& c : s.convolutions)
    if (std::find(c.skeletons.begin(), c.skeletons.end(), i) != c.skeletons.end())
      out.insert("convolution '" + c.name + "'");
  return out;
}

std::string choiceName(const morph::BlendOptions& b) {
  return std::string("method ") + io::nameOf(morph::kMethodNames, b.method) + ", roll " +
         io::nameOf(morph::kRollNames, b.roll) + ", twist_mode " +
         io::nameOf(morph::kTwistModeNames, b.twistMode);
}

}  // namespace

std::string describe(const SkinContact& c) {
  if (!c.tangle.empty()) return "frame " + io::number(c.frame, 4) + ": " + c.skin + ": " + c.tangle;
  auto range = [](double a, double b) { return "s " + io::number(a, 4) + "-" + io::number(b, 4); };
  std::string text = "frame " + io::number(c.frame, 4) + ": " + c.skin + ": skeleton '" +
                     c.skeletonA + "' " + range(c.where.a0, c.where.a1);
  text += c.skeletonA == c.skeletonB ? " and " : " and skeleton '" + c.skeletonB + "' ";
  text += range(c.where.b0, c.where.b1) + " pass within the skin's reach (clearance " +
          io::number(c.where.clearance, 4) + " at s " + io::number(c.where.atA, 4) + " and " +
          io::number(c.where.atB, 4) + ")";
  return text;
}

std::vector<SkinContact> frameContacts(const Scene& s, const std::vector<morph::Curve>& curves,
                                       double frame, const io::Interrupter* interrupter) {
  return contactsOf(s, curves, frame, nullptr, interrupter);
}

std::vector<SkinContact> rangeContacts(const Scene& s, const Timelines& timelines, int first,
                                       int last, const io::Interrupter* interrupter) {
  std::vector<SkinContact> out;
  for (int f = first; f <= last; ++f) {
    io::checkInterrupt(interrupter);
    const std::vector<SkinContact> c = frameContacts(s, evaluate(s, timelines, f), f, interrupter);
    out.insert(out.end(), c.begin(), c.end());
  }
  return out;
}

std::vector<std::string> avoidSelfIntersections(Scene& s, Timelines& timelines,
                                                const io::Interrupter* interrupter) {
  std::vector<std::string> lines;
  for (std::size_t i = 0; i < s.skeletons.size(); ++i) {
    Skeleton& sk = s.skeletons[i];
    if (sk.selfIntersection != SelfIntersection::Avoid) continue;
    const std::set<std::string> skins = skinsOf(s, static_cast<int>(i));
    const morph::BlendOptions original = sk.options.blend;
    std::vector<morph::BlendOptions> choices{original};
    for (morph::Roll roll : {morph::Roll::Frenet, morph::Roll::Minimal})
      for (morph::TwistMode twist : {morph::TwistMode::Separate, morph::TwistMode::Global})
        for (morph::Method method : {morph::Method::Q, morph::Method::A}) {
          morph::BlendOptions b = original;
          b.roll = roll, b.twistMode = twist, b.method = method;
          if (!(b.roll == original.roll && b.twistMode == original.twistMode &&
                b.method == original.method))
            choices.push_back(b);
        }
    double worstKept = 0;
    bool found = false;
    for (const morph::BlendOptions& b : choices) {
      sk.options.blend = b;
      timelines.rebuild(s, i, s, interrupter);  // the keys as they were
      double worst = 0;
      bool clear = true;
      for (int f = s.first; f <= s.last; ++f) {
        io::checkInterrupt(interrupter);
        for (const SkinContact& c :
             contactsOf(s, evaluate(s, timelines, f), f, &skins, interrupter)) {
          clear = false;
          worst = std::min(worst, c.where.clearance);
        }
      }
      if (&b == &choices.front()) worstKept = worst;
      if (clear) {
        lines.push_back("skeleton '" + sk.name + "': self_intersection = \"avoid\" chose " +
                        choiceName(b) +
                        (&b == &choices.front() ? " (the scene's own: clear)"
                                                : ": clear on every frame; the scene's choice "
                                                  "passed within " +
                                                      io::number(-worstKept, 4) + " of itself"));
        found = true;
        break;
      }
    }
    if (!found) {
      sk.options.blend = original;
      timelines.rebuild(s, i, s, interrupter);  // the keys as they were
      lines.push_back("skeleton '" + sk.name +
                      "': self_intersection = \"avoid\": no choice of roll, twist mode and "
                      "method keeps it clear; kept " +
                      choiceName(original) + " (deepest clearance " + io::number(worstKept, 4) +
                      ")");
    }
  }
  return lines;
}

}  // namespace skelmorph::scene