// Where a vertex sits on the rest curve (skin/axial.h): the nearest place whose cutting plane
// passes through it, found through a bounding-volume tree of the edges.
#pragma once

#include <cstdint>
#include <vector>

#include "axial_kernel.h"

namespace skelmorph::skin::axial {

/// How a vertex was placed.
enum class Kind : char { Plane, BeforeStart, AfterEnd, OffPlane };

struct Found {
  int edge = 0;
  double u = 0;
  double distance = 0;  // |x - C(u)|
  double arc = 0;       // arc length of the place
  Kind kind = Kind::Plane;
  bool ambiguous = false;
  double otherArc = 0;  // ambiguous: the other place's arc length
};

/// The edges' boxes in a tree (median splits, leaves of up to 4 edges). find() is
/// O(log n) for a vertex near the curve: subtrees farther than the best place so far (grown by
/// the ambiguity tolerance) are skipped, since a place on an edge is no nearer than its box.
class EdgeTree {
 public:
  EdgeTree(const AxialPose& rest, bool closed, double ambiguity);
  Found find(const Vec3& x) const;

 private:
  struct Node {
    Vec3 lo, hi;
    std::int32_t left = -1, right = -1;  // children, or -1 for a leaf
    std::int32_t first = 0, count = 0;   // leaf: edges order_[first, first + count)
  };
  std::int32_t build(std::int32_t first, std::int32_t count, std::vector<Vec3>& centre);

  const AxialPose& rest_;
  bool closed_;
  double ambiguity_, total_;
  std::vector<Node> nodes_;
  std::vector<std::int32_t> order_;
};

}  // namespace skelmorph::skin::axial
