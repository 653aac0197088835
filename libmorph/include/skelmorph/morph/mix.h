// Blend shapes in intrinsic space: K >= 1 key curves of one point count mixed by weights, the
// paper's quantities weighted instead of the points (docs/blend-shapes.md). Positions-based
// blend shapes (Blender's shape keys, Houdini's Blend Shapes) shrink and flatten a curled
// curve mixed with a straight one; here each edge keeps the weighted length and each joint
// the weighted turn.
//
// For weights w_k (summing to 1 at every edge and joint; any sign: a weight above 1 or below
// 0 extrapolates):
//   first point   P_0 = sum_k w_k P_{0,k};  edge lengths l_i = sum_k w_k l_{k,i} (> 0);
//   method Q      q_i = c_i exp(sum_k w_k log(c_i^-1 q_{k,i})), c_i the keys' Karcher mean
//                 at joint i (equal weights), and the first frame alike about its mean;
//   method A      alpha_i, theta_i, phi_i = sum_k w_k of the keys' angles;
//   twist         the keys' twist per edge, weighted (paper 5.1's separate mode; global mode
//                 bakes it into the progressions first).
// One-hot weights give that key; two keys with weights (1 - t, t) give the paper's blend at
// t (the geodesic through two rotations passes through their mean, so the log-linear form
// about it is the slerp); the result does not depend on the order of the keys (the means
// and the sums are symmetric).
//
// Closed keys (options.closed, every key a loop): each key after the first is rolled and wound
// onto the first as a closed blend's second key is (blend.h), all n joints are mixed alike,
// and the mixed chain is closed by closeChain() with the least change (docs/closed-loops.md),
// following one branch of closures along the straight path in weight space from one key
// (the base for relative weights, else the key of the largest weight) to the weights, then
// placed where the weighted keys' centroids and shapes put it (placeLoop).
#pragma once

#include <vector>

#include "skelmorph/morph/blend.h"
#include "skelmorph/morph/curve.h"
#include "skelmorph/morph/field.h"

namespace skelmorph::morph {

class Mixer {
 public:
  /// Encodes the keys once (same point count, at least 2 points each). options: method,
  /// frame, twistMode, closed, closure; roll Minimal rolls every key to the first's frames
  /// (then the order of the first key matters), Frenet takes each key's own (open keys; loops
  /// are always rolled). Throws InvalidCurve naming "key k" and InvalidArgument for mismatched
  /// counts, a key that is not closed in a closed mix, or a speed field (a two-key blend's
  /// option).
  explicit Mixer(const std::vector<Key>& keys, const BlendOptions& options = {});

  std::size_t keyCount() const { return K_; }
  int pointCount() const { return static_cast<int>(n_) + 1; }

  /// The mix with constant weights (one per key, summing to 1 within 1e-9).
  void evaluate(const std::vector<double>& weights, Curve& out) const;
  Curve evaluate(const std::vector<double>& weights) const;

  /// The mix with weights varying along the normalised arc length u of the first key (masks):
  /// at every edge midpoint and joint the K fields' values must sum to 1 within 1e-9.
  void evaluate(const std::vector<ScalarField>& weights, Curve& out) const;

  /// Relative blend shapes (Blender's shape keys, mixed in intrinsic space): key 0 is the base
  /// and `targets[k - 1]` the weight of key k along u; the base takes 1 minus their sum at
  /// every sample, so the weights always sum to 1. All targets 0: the base (within 1e-12 L).
  void evaluateRelative(const std::vector<ScalarField>& targets, Curve& out) const;

 private:
  // Weights at the first point, at each edge (n) and at each joint (n - 1): rows of K.
  // uniform: one row (start) for every edge and joint, constant weights.
  struct Sampled {
    std::vector<double> start, edge, joint;
    bool uniform = false;
    std::size_t from = 0;  // loops: the key the closure's path in weight space starts from
  };
  // Every row's weights finite and summing to 1; `indexed`: the message names the row.
  void check(const double* w, std::size_t rows, const char* where, bool indexed = false) const;
  // The K fields at the first point, the edge midpoints and the joints; with `relative`,
  // fields[0] is ignored and key 0 takes 1 minus the others.
  Sampled sample(const std::vector<ScalarField>& fields, bool relative) const;
  void mix(const Sampled& w, Curve& out) const;
  // Edge i's weighted sum of the keys' per-edge values (lengths_ or twist_), in key order.
  double edgeMix(const Sampled& w, const std::vector<double>& values, std::size_t i) const;
  // Pass 1 of mix: the joints' progressions into q (joint j at q + 4 j, (x, y, z, w)).
  void mixJoints(const Sampled& w, double* q) const;
  // Loops: the mixed chain, closed along the path from key `from`, placed.
  void mixLoop(const Sampled& w, std::size_t from, Curve& out) const;
  std::size_t jointCount() const { return closed_ ? n_ : n_ - 1; }

  // Per key k, flat: value k * count + i. The kernels read one key's values in a run.
  std::size_t n_ = 0;  // edges
  std::size_t K_ = 0;  // keys
  BlendOptions options_;
  std::vector<Vec3> P0_;         // per key
  Quat R0mean_;                  // the first frames' mean
  std::vector<Vec3> R0log_;      // per key: log(R0mean^-1 R0_k)
  std::vector<double> lengths_;  // K x n
  // Joints: jointCount() of them (n - 1 open, n round a loop).
  std::vector<double> qmean_;  // Q: the keys' mean at each joint, 4 arrays (w, x, y, z)
  std::vector<double> qlog_;   // Q: log(mean^-1 q_k) per joint, 3 K arrays
  std::vector<double> alpha_, theta_, phi_;  // A: K x joints
  bool hasPhi_ = false;
  std::vector<double> twist_;  // K x n
  bool hasTwist_ = false;
  bool closed_ = false;
  std::size_t seam_ = 0;  // loops: the keys' vertex every per-edge and per-joint array starts at
  std::vector<std::vector<Vec3>> shapes_;  // loops, per key: the points less their centroid
  std::vector<Vec3> centroids_;            // loops, per key
  double longest_ = 0;                     // loops: sum over edges of the keys' longest
  std::vector<double> edgeU_, jointU_;     // normalised arc length (first key) of edges, joints
};

/// The Karcher (geodesic) mean of unit quaternions with equal weights, signs taken on the
/// short arc: the rotation minimising the sum of squared geodesic distances (iterated to
/// 1e-15; two rotations give the midpoint of their slerp).
Quat karcherMean(const std::vector<Quat>& q);

}  // namespace skelmorph::morph
