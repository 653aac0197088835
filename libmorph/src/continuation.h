// Internal: following one branch of loop closures along a path of chains (docs/closed-loops.md),
// as the closed blend does in t (Blender::buildContinuation) and a mix of loops does along the
// straight path in weight space from one key (Mixer).
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "skelmorph/morph/closure.h"

namespace skelmorph::morph::detail {

/// The largest correction at any joint (radians) or edge (world units).
inline double correctionSize(const LoopCorrection& x) {
  double size = 0;
  for (std::size_t j = 0; j < x.omega.size(); ++j)
    size = std::max({size, x.omega[j].norm(), std::abs(x.delta[j])});
  return size;
}

inline double correctionDistance(const LoopCorrection& a, const LoopCorrection& b) {
  double d = 0;
  for (std::size_t j = 0; j < a.omega.size(); ++j)
    d = std::max({d, (a.omega[j] - b.omega[j]).norm(), std::abs(a.delta[j] - b.delta[j])});
  return d;
}

/// How far two corrections of one chain (total length L) put its points apart, over L, at most:
/// a rotation w at a joint moves the points beyond it by at most |w| L / 2 (none is further
/// than half the loop), a length change d by |d|. One joint's change can be small where all of
/// them together fold the loop over (ring -> trefoil: 0.053 rad at most a joint, 2.3 L in this
/// bound, 0.30 L in fact).
inline double shapeDistance(const LoopCorrection& a, const LoopCorrection& b, double L) {
  double d = 0;
  for (std::size_t j = 0; j < a.omega.size(); ++j)
    d += 0.5 * (a.omega[j] - b.omega[j]).norm() + std::abs(a.delta[j] - b.delta[j]) / L;
  return d;
}

/// Continuation from `from` to `to` in `steps` samples: each sample's closure starts from the
/// previous sample's corrections (solve(s, start, x): the closure of the chain at s, started
/// from `start` or from nothing, its corrections into x), the step halved while the corrections
/// change by more than 0.05 (radians) at a joint or move the points by more than 0.2 L
/// (shapeDistance), so the samples lie on one branch of solutions; a step that halving down to
/// 1/4096 of a sample cannot follow is a fold (the branch stops existing there: its s goes to
/// `folds` and the samples go on past it). Sample: any type with members `double t` and
/// `LoopCorrection x`.
template <class Sample, class Solve>
void followBranch(double from, double to, int steps, double L, Solve solve,
                  std::vector<Sample>& branch, std::vector<double>& folds) {
  branch.assign(1, Sample{from, {}});
  solve(from, nullptr, branch[0].x);
  const double full = (to - from) / steps;
  double h = full;
  while (branch.back().t != to) {
    const double t = std::abs(to - branch.back().t) <= std::abs(h) ? to : branch.back().t + h;
    Sample next{t, {}};
    solve(t, &branch.back().x, next.x);
    if (correctionDistance(next.x, branch.back().x) > 0.05 ||
        shapeDistance(next.x, branch.back().x, L) > 0.2) {
      if (std::abs(h) > std::abs(full) / 4096) {
        h *= 0.5;
        continue;
      }
      folds.push_back(t);  // the branch ends (a fold): the closure jumps here
    }
    branch.push_back(std::move(next));
    h = std::abs(2 * h) < std::abs(full) ? 2 * h : full;
  }
}

}  // namespace skelmorph::morph::detail
