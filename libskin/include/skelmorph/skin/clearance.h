// Clearance: where skeleton curves thickened by their reach (a tube's radius, a convolution
// skin's extent) pass through each other — a fold of a curve onto itself, two limbs crossing —
// found in near-linear time. The thickness idea is that of [Gonzalez & Maddocks 1999]:
// O. Gonzalez, J. H. Maddocks, "Global curvature, thickness, and the ideal shapes of knots",
// PNAS 96(9), 1999.
//
// Two points a, b of the skeletons are in contact when |P(a) - P(b)| < reach(a) + reach(b)
// and they are not neighbours. Neighbours: points of one hierarchy whose separation s along the
// skeleton is s <= (pi/2) (reach(a) + reach(b)). A curve bent to a radius of curvature
// rho >= reach never brings points that close together past that separation (the chord
// 2 rho sin(s / 2 rho) >= (2/pi) s > reach(a) + reach(b) while s <= pi rho), so only real folds
// and passes are reported; tight bends are the tube's own warning (skin::TightBend).
// Separation s (world units):
//  - on one curve: |s_a - s_b|, the shorter way round a closed curve;
//  - a child and its parent: s on the child + |s on the parent - attachArc| (the shorter way
//    round a closed parent); in general, for curves linked by `parent`, the arc length of the
//    path through the attachments (siblings: s_a + s_b + |attachArc_a - attachArc_b|);
//  - curves in different hierarchies: never neighbours.
#pragma once

#include <cstdint>
#include <vector>

#include "skelmorph/io/interrupter.h"
#include "skelmorph/morph/curve.h"

namespace skelmorph::skin {

/// A skeleton with the reach of its skin at each point.
struct ClearanceCurve {
  /// A polyline P_0..P_n (world units), at least 2 points; a closed loop has
  /// points.back() == points.front().
  std::vector<morph::Vec3> points;
  std::vector<double> reach;  ///< per point, > 0 (world units): how far the skin reaches
  bool closed = false;        ///< separation measured the shorter way round the loop
  int parent = -1;            ///< index of the curve this one starts on, -1 none
  double attachArc = 0;       ///< arc length on the parent where point 0 sits (world units)
};

/// One place where skins pass through each other: a connected set of contacting segment pairs.
struct Contact {
  int curveA = 0, curveB = 0;  ///< indices into the input, curveA <= curveB
  /// Arc-length range on curve A (world units from point 0); on a closed curve a range across
  /// point 0 has a0 > a1 (it runs from a0 past the end to a1).
  double a0 = 0, a1 = 0;
  double b0 = 0, b1 = 0;    ///< the range on curve B, likewise
  double clearance = 0;     ///< smallest distance - (reach_A + reach_B) over the range, < 0
  double atA = 0, atB = 0;  ///< arc lengths where that smallest clearance is (world units)
};

struct ClearanceStats {
  /// Segment pairs whose distance was computed (their boxes grown by the reach overlap, and
  /// their points are not all neighbours); all pairs would be n (n - 1) / 2.
  std::uint64_t segmentPairsTested = 0;
};

/// The most contacting segment pairs findContacts gathers (a curve balled up in a knot of its
/// own reach, every segment touching every other, would otherwise take memory as n^2).
inline constexpr std::size_t kMaxContactPairs = 2'000'000;

/// Every contact between the curves (and of each curve with itself, each once), sorted by
/// (curveA, curveB, a0). A segment pair is judged at its closest points (parallel and
/// zero-length segments included), reach and arc length interpolated linearly there. When
/// those points are neighbours while a segment is longer than a quarter of the smaller reach,
/// the longer one is halved and the halves are judged alike (at most 4096 halvings a pair), so
/// that a sharp fold between long segments is not missed. The pair is in contact when a point
/// pair so judged is; its clearance is the smallest distance - reach sum among those. Pairs
/// (i, j), (i', j') of segments of the same two curves belong to one contact when
/// |i - i'| <= 1 and |j - j'| <= 1 (indices wrap on closed curves); on one curve, A is the side
/// with the smaller arc length. Candidates come from a hash grid of the segments' boxes grown
/// by their reach (cells in levels of powers of 2 for reach that varies; long segments are
/// cut), each pair tested once: cost about linear in the segments and the contacts, times
/// reach / segment length where the sampling is much denser than the reach. One thread.
/// Throws InvalidOptions naming the curve (and point) for fewer than 2 points, a reach list of
/// another size, reach not > 0 or not finite, a point not finite, a closed curve whose ends
/// differ, a parent out of range or a parent chain that loops, attachArc outside the parent;
/// and past kMaxContactPairs contacting segment pairs ("the skeletons are a tangle").
/// `interrupter` is polled every 64 segments of the search (io::Interrupted: a stop within
/// milliseconds).
std::vector<Contact> findContacts(const std::vector<ClearanceCurve>& curves,
                                  ClearanceStats* stats = nullptr,
                                  const io::Interrupter* interrupter = nullptr);

}  // namespace skelmorph::skin