// Blending two key curves with the moving-frame method of [Lazarus 1995]
// (F. Lazarus, "A Geometrically Based Approach to 3D Skeleton Curve Blending",
// INRIA RR-2458, 1995): methods Q and A of section 6, twist (5.1) and speed (5.2)
// fields, straightening (5.3).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "skelmorph/io/interrupter.h"
#include "skelmorph/io/names.h"
#include "skelmorph/morph/closure.h"
#include "skelmorph/morph/curve.h"
#include "skelmorph/morph/field.h"
#include "skelmorph/morph/frames.h"
#include "skelmorph/morph/intrinsic.h"
#include "skelmorph/morph/rotation.h"

namespace skelmorph::morph {

enum class Method {
  Q,  ///< slerp of the progressions q_i: linear angular velocity (section 2.3)
  A,  ///< lerp of the angles alpha_i, theta_i (and phi_i): curvature and torsion (eq. 10)
};

enum class TwistMode {
  Separate,  ///< frames and twist interpolated apart: geometry independent of the twist
  Global,    ///< the twisted progression is interpolated: the twist changes the geometry
};

enum class Roll {
  Frenet,   ///< each key starts with its Frenet frame at the first bend (the paper)
  Minimal,  ///< the second key is rolled to minimise the deformation measure
};

/// Names in scenes and on the command line (the first is not necessarily the default).
inline constexpr io::NameTable<Method, 2> kMethodNames{{{Method::Q, "q"}, {Method::A, "a"}}};
inline constexpr io::NameTable<TwistMode, 2> kTwistModeNames{
    {{TwistMode::Separate, "separate"}, {TwistMode::Global, "global"}}};
inline constexpr io::NameTable<Roll, 2> kRollNames{
    {{Roll::Frenet, "frenet"}, {Roll::Minimal, "minimal"}}};

struct BlendOptions {
  Method method = Method::Q;                  ///< Q (default) or A
  FrameType frame = FrameType::Rpaf;          ///< adapted frame of both keys (default RPAF)
  TwistMode twistMode = TwistMode::Separate;  ///< how twist fields blend (default separate)
  Roll roll = Roll::Frenet;  ///< initial frame choice of the second key (loops: always minimal)
  ScalarField speed;         ///< speed a(u) > 0 along the curve; empty = uniform
  /// Closed loops: both keys closed (isClosed: last point = first), encoded as loops (n
  /// joints, the seam's among them, frames closed: closure.h); every in-between interpolates
  /// all n joints alike and is closed by closeChain(), then placed (docs/closed-loops.md).
  bool closed = false;
  ClosureOptions closure;  ///< weights of the loop closure (closed only)
};

/// A key curve: its points and an optional twist field (radians about the tangent).
struct Key {
  std::vector<Vec3> points;
  ScalarField twist;
};

/// Blends two keys with the same number of points. Construction encodes both keys and
/// prepares every per-edge interpolant once; evaluate() is O(n) and allocation-free when
/// handed a Curve of the right size.
class Blender {
 public:
  /// Throws InvalidCurve for a bad key (naming "key 0" or "key 1") and InvalidArgument
  /// when the point counts differ or the speed field is not positive. Closed keys: the
  /// second key's winding is bestWinding()'s.
  Blender(const Key& key0, const Key& key1, const BlendOptions& options = {});
  /// From already encoded keys (same edge count, same frame type; options.closed needs two
  /// keys encoded closed, taken with the rolls and windings they have, both started at vertex
  /// `seam` of the curves they are (fromVertex; loopSeam() for in-betweens that do not depend on
  /// the curves' first point): the in-betweens are turned back by it, vertex 0 the curves' own).
  /// `interrupter` is polled between the closures that build a loop's continuation (each
  /// a few milliseconds; io::Interrupted), and not kept.
  Blender(const Intrinsic& key0, const Intrinsic& key1, const BlendOptions& options = {},
          std::size_t seam = 0, const io::Interrupter* interrupter = nullptr);

  /// The blended curve at time t in [0, 1]: points and frames (twist included).
  void evaluate(double t, Curve& out) const;
  Curve evaluate(double t) const;

  int pointCount() const { return static_cast<int>(length0_.size()) + 1; }
  /// Roll applied to the second key's frames (radians; 0 unless Roll::Minimal).
  double roll() const { return roll_; }
  /// Closed blends: the times where the in-between jumps, because the continuation saw the
  /// closure leave its branch (a step of t that halving down to 1/4096 of a sample could not
  /// follow) or switched between the branches from each key where they do not overlap. Where
  /// they overlap the blend goes from one to the other continuously, and nothing is listed
  /// (docs/closed-loops.md). A fold the halving steps over would go unlisted.
  const std::vector<double>& jumps() const { return jumps_; }
  /// Closed blends: the in-between at t before closing, as closeChain() reports it (the chain
  /// from vertex seam()).
  Closure loopResidual(double t) const;
  /// Closed blends: the keys' vertex the in-betweens are closed from (loopSeam()), whatever
  /// their first point; 0 for open blends.
  std::size_t seam() const { return seam_; }

 private:
  void prepare(const Intrinsic& k0, const Intrinsic& k1);
  // Closed: the interpolated chain at t (first point and frame, n lengths, n joints).
  void interpolateLoop(double t, Vec3& P0, Quat& R0, std::vector<double>& length,
                       std::vector<Quat>& q) const;
  void evaluateLoop(double t, Curve& out) const;
  void buildContinuation();
  void liftCrossing();
  void crossingStart(double t, LoopCorrection& start) const;

  BlendOptions options_;
  const io::Interrupter* interrupter_ = nullptr;  // while constructing only
  double roll_ = 0;
  Vec3 P0a_, P0b_;
  Slerp R0_;
  std::vector<double> length0_, length1_;
  std::vector<double> slerp_;  // method Q, per joint: Omega, q0 (w, x, y, z), u (w, x, y, z), in
                               // 9 planes of joints - 1 values each (structure of arrays)
  std::vector<double> alpha0_, alpha1_, theta0_, theta1_, phi0_, phi1_;  // method A
  bool hasPhi_ = false;
  std::vector<double> twist0_, twist1_;  // output twist (separate mode)
  bool hasTwist_ = false;
  std::vector<double> speedEdge_, speedJoint_;  // a at edge midpoints / at inner vertices
  double speedStart_ = 1;
  bool closed_ = false;                // a loop: n joints, closed on evaluation
  std::size_t seam_ = 0;               // loops: the keys' vertex every per-joint array starts at
  std::vector<Vec3> shape0_, shape1_;  // loops: the keys' points less their centroids
  Vec3 centroid0_, centroid1_;         // loops: the keys' length-weighted centroids
  // Loops: the closure's corrections followed from t = 0 (forward_) and, when that branch does
  // not end on the second key, from t = 1 (backward_), at adaptive samples; forward_ is taken
  // below t = switch_.
  struct Sample {
    double t;
    LoopCorrection x;
  };
  std::vector<Sample> forward_, backward_;
  double switch_ = 2;
  double transition_[2] = {2, 2};  // loops: (t0, t1) where the blend goes from one branch to
                                   // the other (buildContinuation), empty unless both exist
  std::vector<Sample> crossing_;   // loops: the twist (x.roll alone) followed through the
                                   // transition (liftCrossing)
  std::vector<double> jumps_;
  static void correctionAt(const std::vector<Sample>& branch, double t, LoopCorrection& x);
};

/// Closed keys: the whole turns of roll (wound()) to give the second key so that the
/// in-betweens' frames need the least closing (the largest closure angle over t = k / 8
/// smallest, from -2 to 2 turns; ties to fewer turns). Keys an animation passes through in turn
/// take their windings one after the other, so that frames do not jump at a key.
/// `seam`: the keys are started at that vertex of their curves (Blender's), so that a speed
/// field is read from the curves' own first point.
int bestWinding(const Intrinsic& key0, const Intrinsic& key1, const BlendOptions& options,
                std::size_t seam = 0);

/// Two key curves made ready to blend, as `skelmorph blend` and the Python module take them.
struct KeyPair {
  Key key0, key1;
  bool closed = false;  ///< both keys closed (isClosed): they blend as loops
};

/// With samples >= 2 both keys are resampled by arc length to that many points (and checked
/// again: a closed curve that doubles back can resample onto itself, named `name0` or
/// `name1` + " resampled to N points (OPTION)"); otherwise their point counts must agree
/// (io::InputError naming both and `samplesOption`, how the caller spells the option, e.g.
/// "--samples N"). The points are taken as validated curves (validatePolyline).
KeyPair matchKeys(std::vector<Vec3> points0, std::vector<Vec3> points1, int samples,
                  const std::string& name0, const std::string& name1,
                  const std::string& samplesOption);

/// Whether K >= 1 keys to mix are loops (every one closed: isClosed) or open curves (none):
/// the value for BlendOptions::closed. Keys of both kinds are refused (io::InputError naming
/// the first that differs from the first key). names[k] names points[k] in messages. Loops
/// resampled to `samples` points (>= 2, as matchKeyList takes it) need at least 4 (3 points and
/// the first again): fewer are refused naming `samplesOption`.
bool mixOfLoops(const std::vector<std::vector<Vec3>>& points, const std::vector<std::string>& names,
                int samples = 0, const std::string& samplesOption = "--samples N");

/// K >= 1 key curves made ready to mix (morph::Mixer), as matchKeys does for two: resampled
/// to `samples` points when samples >= 2, otherwise of one point count (io::InputError naming
/// the first key that differs from the first one). names[k] names points[k] in messages.
std::vector<Key> matchKeyList(std::vector<std::vector<Vec3>> points, int samples,
                              const std::vector<std::string>& names,
                              const std::string& samplesOption);

/// One-call blend of two keys at time t.
Curve blend(const Key& key0, const Key& key1, double t, const BlendOptions& options = {});

/// Paper section 5.3: animates `points` into the straight segment of the same length,
/// s = 0 gives the curve, s = 1 the segment along its first edge. It blends the curve with
/// itself under a constant twist of pi (method Q, global twist) at t = s / 2. The segment
/// is exact when every turning angle is below pi / 2 (finer sampling otherwise).
Curve straighten(const std::vector<Vec3>& points, double s);

}  // namespace skelmorph::morph