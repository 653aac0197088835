// Closed skeleton loops. [Lazarus 1995] states the blend for open curves: a closed key is
// encoded as the open polyline P_0..P_n with P_n = P_0, and at 0 < t < 1 the in-between's
// last point and last frame miss its first ones. closeLoop() spreads both gaps along the loop.
#pragma once

#include <functional>
#include <vector>

#include "morph/curve.h"

namespace morph {

/// What closeLoop() removed: the position gap |P_n - P_0| (world units) and the roll tau of
/// the frames across the seam (radians), before closing.
struct Closure {
  double gap = 0;
  double roll = 0;
};

/// Closes a curve whose last point should be its first (n >= 3 edges).
///
/// Position: the gap E = P_n - P_0 is spread over the edges in proportion to their lengths,
/// P_i -= E s_i / L (s_i the arc length at P_i, L the total): of all edge changes delta_i
/// with sum delta_i = -E this one minimises sum |delta_i|^2 / |e_i| (a Lagrange multiplier
/// gives delta_i = -E |e_i| / L), the length-weighted least change of the intrinsic
/// shape-blending closure of Sederberg, Gao, Wang and Mu (SIGGRAPH 1993, "2-D shape blending:
/// an intrinsic solution to the vertex path problem"), here on 3D edge vectors. The length
/// changes by at most |E|; the result is rigid-motion equivariant, and a curve that is
/// already closed (the keys at t = 0 and 1) keeps its points.
///
/// Frames (when the curve has them): each R_i turns by the minimal rotation onto its new edge;
/// the roll tau between R_0 and R_{n-1} carried across the seam by the minimal rotation is
/// spread linearly in arc length, R_i <- R_i rotX(tau sigma_i / L), sigma_i the arc length of
/// edge i's middle from edge 0's: every joint, the seam's included, takes its share
/// tau (joint length) / L (the closure of rotation-minimising frames by a linear twist of
/// Wang, Juttler, Zheng and Liu, ACM TOG 27(1) 2008, section 6). tau is taken within pi of
/// `rollHint` (the blend passes the keys' rolls interpolated, so that tau does not jump by
/// 2 pi between frames).
Closure closeLoop(Curve& curve, double rollHint = 0);

/// The seam rolls closeLoop finds for `open(t)` (an in-between before closing) at `samples`
/// + 1 times evenly from t0 to t1, each taken within pi of the one before: the branch the
/// hint of later evaluations follows. Assumes the roll turns by less than pi between samples.
std::vector<double> rollTable(const std::function<Curve(double)>& open, double t0, double t1,
                              int samples);
/// The table's roll at t (linear between samples, clamped to [t0, t1]).
double rollHint(const std::vector<double>& table, double t0, double t1, double t);

/// The roll across the seam of a closed curve with frames (as closeLoop measures it), in
/// (-pi, pi]; 0 for a curve without frames.
double seamRoll(const Curve& curve);

}  // namespace morph
