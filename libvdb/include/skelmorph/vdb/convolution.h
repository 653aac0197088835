// Convolution implicit surfaces around skeleton curves, sampled into sparse OpenVDB grids.
//
// Field: F(p) = sum over curves c of w_c [ sum over segments of
//   int_0^1 (1 / r(t)) k(|p - P(t)| / (lambda r(t))) |e| dt  +  sum over free ends of C_end(p) ],
// with the compact polynomial kernel k(x) = (1 - x^2)^3 for x < 1 (the family of Hornus,
// Angelidis and Cani 2003 and of Wyvill's soft objects), r(t) linear along each segment and
// the 1 / r weighting that makes the field scale-invariant (the idea of SCALIS, Zanni et al.
// 2013). For an infinite straight line of radius r the field is, at distance d,
//   F_line(d) = (32/35) lambda (1 - d^2 / (lambda r)^2)^(7/2),
// so the iso-value T = F_line(r) puts the surface exactly at distance r whatever r is. The end
// term C_end makes a straight end exact: behind the end plane it is the field of the missing
// half line (the last edge extended), beyond it F_line(|p - P_end|) minus the field of the half
// line behind, so a straight tube with free ends is exactly a capsule (a hemisphere of radius r
// on each end, docs/convolution.md). Ends lying on another curve (branches) get no such term.
#pragma once

#include <string>
#include <vector>

#include <openvdb/openvdb.h>

#include "skelmorph/io/interrupter.h"
#include "skelmorph/morph/curve.h"
#include "skelmorph/morph/field.h"
#include "skelmorph/skin/mesh.h"
#include "skelmorph/vdb/error.h"

namespace skelmorph::vdb {

using morph::Vec3;
using skin::Mesh;

/// One skeleton curve of a convolution surface.
struct ConvolutionCurve {
  std::vector<Vec3> points;                                       ///< at least 2
  morph::ScalarField radius = morph::ScalarField::constant(1.0);  ///< world units, > 0
  double weight = 1.0;                                            ///< scales its field, > 0
};

/// Limits checked before any work (convolve and estimateActiveVoxels refuse beyond them):
/// lambda at most kMaxLambda; the voxel at least kMinVoxel (OpenVDB's transforms refuse a
/// scale whose cube is under 3e-15, ScaleMap in openvdb/math/Maps.h); every voxel a kernel's
/// support reaches within kMaxIndex voxels of the origin on each axis (leaf keys hold 2^23;
/// single-precision mesh points are within 1/8 voxel there) and kMaxWorld world units.
inline constexpr double kMaxLambda = 100;
inline constexpr double kMinVoxel = 1.5e-5;  // cbrt(3e-15) = 1.44e-5
inline constexpr double kMaxIndex = 1 << 20;
inline constexpr double kMaxWorld = 1e30;

struct ConvolutionOptions {
  double voxelSize = 0.05;  ///< world units, > 0
  double lambda = 1.2;      ///< kernel support / radius, > 1: larger blends more and bulges more
  double halfWidth = 3.0;   ///< narrow-band half width of `surface`, voxels, >= 2
  int frame = 0;            ///< written as the grids' "frame" metadata
  /// Refuse (before allocating) when the estimated active voxels exceed this.
  double maxActiveVoxels = 4e8;
  /// Told the fraction done now and then and polled to stop (throws io::Interrupted).
  io::Interrupter* interrupter = nullptr;
};

/// The field of a set of curves; thread-safe to evaluate.
class ConvolutionField {
 public:
  /// Throws InvalidCurve / InvalidOptions naming the curve.
  ConvolutionField(const std::vector<ConvolutionCurve>& curves, double lambda);
  double operator()(const Vec3& p) const;
  /// The iso-value T = F_line(r), the same for every radius.
  double isoValue() const { return iso_; }
  double lambda() const { return lambda_; }

  struct Segment {
    Vec3 a, e;      // start and edge vector
    double ra, dr;  // radius at a, and its change over the segment
    double weight;
  };
  struct Cap {
    Vec3 c, t;  // end point, outward unit tangent of its edge
    double r, weight;
  };
  /// The segment integral on the exact support interval: in closed form when the radius is
  /// constant along the segment, else by 8-point Gauss-Legendre on pieces.
  double segmentField(const Segment& s, const Vec3& p) const;
  /// The same by composite Gauss-Legendre with `pieces` pieces (the accuracy reference).
  double segmentFieldReference(const Segment& s, const Vec3& p, int pieces) const;
  double capField(const Cap& c, const Vec3& p) const;
  const std::vector<Segment>& segments() const { return segments_; }
  const std::vector<Cap>& caps() const { return caps_; }

 private:
  friend struct SegmentIndex;
  std::vector<Segment> segments_;
  std::vector<Cap> caps_;
  double lambda_, iso_;
};

/// The grids of one frame: `surface` (narrow-band level set, unit gradient, background =
/// halfWidth voxels in world units, the inside as tiles of -background) and `density` (fog
/// volume, 0 outside, 1 inside, the inside as active tiles), and what the sampling cost.
struct ConvolutionGrids {
  openvdb::FloatGrid::Ptr surface, density;
  std::size_t leavesEvaluated = 0;   ///< 8^3 leaves where the field was computed somewhere
  std::size_t fieldEvaluations = 0;  ///< points where F was computed
  std::size_t segmentIntegrals = 0;  ///< segment and end terms computed at those points
};

/// The active voxels convolve() expects to make (a shell of leaves around the curves' tubes).
/// Throws InvalidOptions as convolve() would: above ConvolutionOptions::maxActiveVoxels, or
/// beyond the limits above. A frame peaks at about
/// kBytesPerEstimatedVoxel bytes per voxel of this estimate (measured, docs/reliability.md).
double estimateActiveVoxels(const std::vector<ConvolutionCurve>& curves,
                            const ConvolutionOptions& options);
inline constexpr double kBytesPerEstimatedVoxel = 14;

/// Samples the surface in its narrow band only: blocks of 4^3 voxels near the ideal tubes
/// whose field at the centre says the band may cross them, then every block the band runs
/// into, each with the short list of segments that reach it, in parallel with TBB; the inside
/// becomes tiles. Work and memory grow as the area over the voxel size squared. Polls
/// options.interrupter inside the parallel loops. Calls openvdb::initialize().
ConvolutionGrids convolve(const std::vector<ConvolutionCurve>& curves,
                          const ConvolutionOptions& options);

/// Throws InvalidOptions "WHAT must be a number in [0, 1], got V" unless 0 <= adaptivity <= 1
/// (NaN refused): the adaptivity of meshLevelSet, for the command line, scenes and the module
/// to refuse before any work.
void requireAdaptivity(double adaptivity, const std::string& what);

/// Polygonises a level set (tools::volumeToMesh, adaptivity in [0, 1], requireAdaptivity)
/// into a triangle mesh with outward orientation and area-weighted vertex normals, and no
/// texture coordinates. `interrupter` is polled before and after tools::volumeToMesh (which
/// has no poll of its own: a stop waits for it) and inside the parallel loops that follow
/// (io::Interrupted).
Mesh meshLevelSet(const openvdb::FloatGrid& surface, double adaptivity = 0.0, double isovalue = 0.0,
                  const io::Interrupter* interrupter = nullptr);

}  // namespace skelmorph::vdb