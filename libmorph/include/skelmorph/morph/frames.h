// Adapted moving frames on the edges of a polyline ([Lazarus 1995] section 3).
#pragma once

#include <vector>

#include "skelmorph/io/names.h"

#include "skelmorph/morph/curve.h"

namespace skelmorph::morph {

/// Which adapted frame a key carries.
enum class FrameType {
  Rpaf,    ///< relatively parallel adapted frame, eq. 9: rotate as little as possible
  Frenet,  ///< Frenet frame (t, n, b) of section 3.1, b_i = T_i x T_{i+1} / |T_i x T_{i+1}|
};

inline constexpr io::NameTable<FrameType, 2> kFrameTypeNames{
    {{FrameType::Rpaf, "rpaf"}, {FrameType::Frenet, "frenet"}}};

/// |T_i x T_{i+1}| below this counts as "no bend": the binormal is undefined there.
constexpr double kBendEpsilon = 1e-10;

/// The initial frame R_0 = (t_0, n_0, b_0): Frenet at the first bend (paper section 6,
/// step 3): b_0 is the binormal of the first vertex where the curve turns, projected
/// orthogonally to T_0. A curve with no bend takes as b_0 the world axis least aligned
/// with T_0 (ties to x, then y, then z), projected orthogonally to T_0.
Quat initialFrame(const std::vector<Vec3>& points);

/// Frames R_0..R_{n-1} on the n edges, starting from initialFrame().
/// Rpaf: R_{i+1} = R_i exp(alpha_i b_i) (eq. 9). Where the curve reverses (alpha = pi,
/// binormal undefined) the rotation axis is the last defined local binormal
/// b = (0, -sin theta, cos theta) carried along, or the local z axis if none yet.
/// Frenet: (T_i, B_i x T_i, B_i) with B_i the binormal at the end of edge i; where it is
/// undefined, the previous B (or the next defined one at the start) projected
/// orthogonally to T_i.
std::vector<Quat> computeFrames(const std::vector<Vec3>& points, FrameType type);

}  // namespace skelmorph::morph