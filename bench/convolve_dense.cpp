// The dense baselines of the convolution benchmarks (not part of the libraries).
#include "convolve_dense.h"

#include <array>
#include <cmath>
#include <mutex>

#include <tbb/parallel_for.h>

#include "segment_index.h"

using namespace skelmorph;

namespace bench {

openvdb::FloatGrid::Ptr convolveDense(const std::vector<vdb::ConvolutionCurve>& curves,
                                      const vdb::ConvolutionOptions& o, bool indexed) {
  openvdb::initialize();
  const vdb::ConvolutionField field(curves, o.lambda);
  const double h = o.voxelSize;
  const vdb::SegmentIndex builder(field, h);
  morph::Vec3 lo = morph::Vec3::Constant(INFINITY), hi = morph::Vec3::Constant(-INFINITY);
  for (const auto& s : field.segments()) {
    const double R = o.lambda * std::max(s.ra, s.ra + s.dr);
    lo = lo.cwiseMin(s.a.cwiseMin(s.a + s.e) - morph::Vec3::Constant(R));
    hi = hi.cwiseMax(s.a.cwiseMax(s.a + s.e) + morph::Vec3::Constant(R));
  }
  const openvdb::Coord a(int(std::floor(lo.x() / h)), int(std::floor(lo.y() / h)),
                         int(std::floor(lo.z() / h)));
  const openvdb::Coord b(int(std::ceil(hi.x() / h)), int(std::ceil(hi.y() / h)),
                         int(std::ceil(hi.z() / h)));
  openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(0.0f);
  grid->setTransform(openvdb::math::Transform::createLinearTransform(h));
  std::mutex m;
  // Every voxel of the box, leaf by leaf: the whole field, or the sparse path's segment lists.
  std::vector<openvdb::Coord> leaves;
  for (int x = a.x() & ~7; x <= b.x(); x += 8)
    for (int y = a.y() & ~7; y <= b.y(); y += 8)
      for (int z = a.z() & ~7; z <= b.z(); z += 8)
        leaves.push_back(openvdb::Coord(x, y, z));
  tbb::parallel_for(std::size_t(0), leaves.size(), [&](std::size_t w) {
    thread_local std::vector<int> ids;
    double rLocal = 0;
    if (indexed) builder.candidates(leaves[w], ids, rLocal);
    std::array<float, 512> values;
    int n = 0;
    for (int x = 0; x < 8; ++x)
      for (int y = 0; y < 8; ++y)
        for (int z = 0; z < 8; ++z, ++n) {
          const morph::Vec3 p =
              morph::Vec3(leaves[w].x() + x, leaves[w].y() + y, leaves[w].z() + z) * h;
          values[n] = !indexed      ? float(field(p))
                      : ids.empty() ? 0.0f
                                    : float(builder.value(ids, p));
        }
    std::lock_guard<std::mutex> lock(m);
    auto* leaf = grid->tree().touchLeaf(leaves[w]);
    for (int k = 0; k < 512; ++k)
      leaf->setValueOn(k, values[k]);
  });
  return grid;
}

}  // namespace bench
