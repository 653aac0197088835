// The convolution field over every voxel of the bounding box of the kernels' support: the
// baselines of the sparse sampler. Returns the field grid F, not a level set. `indexed`: each
// 8^3 block uses the segment lists of the sparse path (vdb::SegmentIndex); otherwise every
// voxel evaluates vdb::ConvolutionField::operator() over all segments (the naive sampling).
#pragma once

#include <vector>

#include <openvdb/openvdb.h>

#include "skelmorph/vdb/convolution.h"

using namespace skelmorph;

namespace bench {

openvdb::FloatGrid::Ptr convolveDense(const std::vector<vdb::ConvolutionCurve>& curves,
                                      const vdb::ConvolutionOptions& options, bool indexed = true);

}  // namespace bench
