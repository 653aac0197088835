#include "skin/tube.h"

#include <sys/mman.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "morph/frames.h"
#include "morph/rotation.h"
#include "skin/error.h"

namespace skin {
namespace {

using Eigen::Vector2f;
using Eigen::Vector3f;
using morph::Quat;

// Large fresh buffers get transparent huge pages where the kernel offers them (madvise
// mode): on the first frame, mapping 4 KiB pages one fault at a time costs more than
// building the mesh.
template <class T>
void resizeLarge(std::vector<T>& v, std::size_t n) {
  if (v.capacity() < n && n * sizeof(T) >= (std::size_t(8) << 20)) {
    std::vector<T>().swap(v);
    v.reserve(n);
    const std::uintptr_t page = 4096, begin = reinterpret_cast<std::uintptr_t>(v.data());
    const std::uintptr_t first = (begin + page - 1) / page * page;
    const std::uintptr_t last = (begin + n * sizeof(T)) / page * page;
    if (last > first) ::madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
  }
  v.resize(n);
}

constexpr double kMaxHalfBend = 85.0 * M_PI / 180.0;  // mitre stretch cap: 1 / cos(85 deg)

// Everything a ring needs, per skeleton vertex.
struct RingFrame {
  Vec3 center, T, Y, Z;  // ring plane axes Y, Z; T its normal
  Vec3 across;           // unit in-plane direction across the bend (zero when straight)
  double stretch = 1;    // mitre factor along `across`
  double radius = 0, dr = 0, s = 0;
};

}  // namespace

TubeSize tubeSize(std::size_t points, const TubeOptions& o) {
  const std::size_t n = points - 1, M = static_cast<std::size_t>(o.profile.size());
  if (o.closed) return {n * M, n * M * 2};  // n rings, the last strip back to ring 0
  const std::size_t K = static_cast<std::size_t>(std::max(o.capRings, 1));
  const bool star = o.profile.starShapedAboutOrigin();
  const std::size_t capVerts = o.caps == Caps::Flat    ? (star ? 1 : 0)
                               : o.caps == Caps::Round ? (K - 1) * M + 1
                                                       : 0;
  const std::size_t capTris = o.caps == Caps::None   ? 0
                              : o.caps == Caps::Flat ? (star ? M : M - 2)
                                                     : (2 * (K - 1) + 1) * M;
  return {(n + 1) * M + 2 * capVerts, n * M * 2 + 2 * capTris};
}

void buildTube(const morph::Curve& curve, const TubeOptions& o, Mesh& mesh) {
  morph::validatePolyline(curve.points, "tube skeleton");
  const TubeSize size = tubeSize(curve.points.size(), o);
  if (double(size.triangles) > o.maxTriangles)
    throw InvalidOptions("the tube would have " + std::to_string(size.triangles) +
                         " triangles (about " + std::to_string(size.triangles * 41 >> 30) +
                         " GiB); the limit is " +
                         std::to_string(static_cast<long long>(o.maxTriangles)) +
                         ": fewer sides or fewer skeleton points");
  const int n = static_cast<int>(curve.points.size()) - 1;  // edges
  const bool closed = o.closed;
  if (closed && !morph::isClosed(curve.points))
    throw InvalidOptions(
        "a closed tube needs a closed skeleton (its last point its first, at "
        "least 3 edges)");
  const int rings = closed ? n : n + 1;  // a loop's ring 0 is also its ring n
  std::vector<Quat> frames = curve.frames;
  if (frames.empty()) frames = morph::computeFrames(curve.points, morph::FrameType::Rpaf);
  if (static_cast<int>(frames.size()) != n)
    throw InvalidOptions("tube skeleton has " + std::to_string(n) + " edges but " +
                         std::to_string(frames.size()) + " frames");
  if (o.capRings < 1)
    throw InvalidOptions("capRings must be >= 1, got " + std::to_string(o.capRings));
  o.radius.validate("tube radius field");
  if (o.radius.empty()) throw InvalidOptions("tube radius field is empty");
  for (std::size_t k = 0; k < o.radius.value.size(); ++k)
    if (!(o.radius.value[k] > 0))
      throw InvalidOptions("tube radius " + std::to_string(o.radius.value[k]) + " (entry " +
                           std::to_string(k) + ") must be > 0");

  const Profile& profile = o.profile;
  const int M = profile.size();
  std::vector<double> s(n + 1, 0.0), len(n);
  for (int i = 0; i < n; ++i) {
    len[i] = (curve.points[i + 1] - curve.points[i]).norm();
    s[i + 1] = s[i] + len[i];
  }
  const double L = s[n];

  // Ring frames, radii and the tight-bend report (serial: O(n), cheap).
  std::vector<RingFrame> ring(n + 1);
  std::vector<TightBend> bends;
  for (int i = 0; i < rings; ++i) {
    RingFrame& f = ring[i];
    f.center = curve.points[i];
    f.s = s[i];
    f.radius = o.radius(s[i] / L);
    const int before = closed && i == 0 ? n - 1 : i - 1;  // the edge into vertex i, or -1
    const Quat q = before < 0 ? frames[0]
                   : i == n   ? frames[n - 1]
                              : morph::slerp(frames[before], frames[i], 0.5);
    const Eigen::Matrix3d m = q.toRotationMatrix();
    f.T = m.col(0);
    f.Y = m.col(1);
    f.Z = m.col(2);
    f.across = Vec3::Zero();
    if (before >= 0 && i < n) {
      const Vec3 t0 = (curve.points[before + 1] - curve.points[before]) / len[before];
      const Vec3 t1 = (curve.points[i + 1] - curve.points[i]) / len[i];
      const Vec3 c = t0.cross(t1);
      const double alpha = std::atan2(c.norm(), t0.dot(t1));
      if (c.norm() > 1e-12) {
        f.across = c.normalized().cross(f.T).normalized();
        f.stretch = 1.0 / std::cos(std::min(0.5 * alpha, kMaxHalfBend));
      }
      const double kappa =
          2.0 * std::tan(std::min(0.5 * alpha, 0.5 * M_PI - 1e-9)) / std::min(len[before], len[i]);
      const double rk = f.radius * profile.extent() * kappa;
      if (rk > 1.0) {
        TightBend b{i, s[i], rk, f.radius, f.radius};
        if (o.limitRadius) {
          f.radius = 0.999 / (kappa * profile.extent());
          b.limitedTo = f.radius;
        }
        bends.push_back(b);
      }
    }
  }
  if (closed) ring[n] = ring[0];
  for (int i = 0; i < rings; ++i) {
    if (closed) {  // neighbours round the loop
      const int a = i == 0 ? n - 1 : i - 1, b = i + 1;
      ring[i].dr = (ring[b].radius - ring[a].radius) / (len[a] + len[i]);
      continue;
    }
    const int a = std::max(i - 1, 0), b = std::min(i + 1, n);
    ring[i].dr = (ring[b].radius - ring[a].radius) / (s[b] - s[a]);
  }

  // Vertex layout: (n + 1) rings of M, then the caps.
  const int K = o.capRings;
  const bool star = profile.starShapedAboutOrigin();
  const std::size_t nv = size.vertices;  // tubeSize: the rings, then each cap's vertices
  resizeLarge(mesh.positions, nv);
  resizeLarge(mesh.normals, nv);
  resizeLarge(mesh.uv, nv);
  resizeLarge(mesh.seamU, nv);
  mesh.seamV.clear();
  if (closed) resizeLarge(mesh.seamV, nv);
  const bool world = o.uvUnits == UvUnits::World;
  const double perimeter = profile.perimeter();

  // A vertex of the profile scaled by `scale` and lifted by `lift` along `D` around ring f.
  auto place = [&](std::size_t v, const RingFrame& f, int j, double scale, const Vec3& D,
                   double lift, double cosPhi, double sinPhi, double vCoord) {
    const Vec2& p = profile.points()[j];
    const Vec2& pn = profile.normals()[j];
    Vec3 off = f.radius * scale * (p.x() * f.Y + p.y() * f.Z);
    Vec3 nrm = pn.x() * f.Y + pn.y() * f.Z;
    if (f.stretch != 1.0) {
      off += (f.stretch - 1.0) * off.dot(f.across) * f.across;
      nrm += (1.0 / f.stretch - 1.0) * nrm.dot(f.across) * f.across;  // inverse transpose
    }
    nrm.normalize();
    // Radius changing along the curve tilts the side normal towards -T by r' (p . n).
    Vec3 side = nrm - f.dr * p.dot(pn) * f.T;
    side.normalize();
    const Vec3 normal = (cosPhi * side + sinPhi * D).normalized();
    mesh.positions[v] = f.center + off + lift * D;
    mesh.normals[v] = normal.cast<float>();
    const double uEnd = world ? perimeter * f.radius : 1.0;
    mesh.uv[v] = Vector2f(static_cast<float>(profile.perimeterFraction()[j] * uEnd),
                          static_cast<float>(vCoord));
    mesh.seamU[v] = j == 0 ? static_cast<float>(uEnd) : mesh.uv[v].x();
    if (closed)
      mesh.seamV[v] = v < std::size_t(M) ? static_cast<float>(world ? L : 1.0) : mesh.uv[v].y();
  };
  auto vOf = [&](double arc) { return world ? arc : arc / L; };

  auto buildRings = [&](int i0, int i1) {
    if (o.interrupter && o.interrupter->stopRequested()) return;  // checked after the loop
    for (int i = i0; i < i1; ++i)
      for (int j = 0; j < M; ++j)
        place(static_cast<std::size_t>(i) * M + j, ring[i], j, 1.0, ring[i].T, 0.0, 1.0, 0.0,
              vOf(ring[i].s));
  };
  if (rings >= 4096) {
    tbb::parallel_for(tbb::blocked_range<int>(0, rings, 1024),
                      [&](const tbb::blocked_range<int>& r) { buildRings(r.begin(), r.end()); });
  } else {
    buildRings(0, rings);
  }
  io::checkInterrupt(o.interrupter);
  io::reportProgress(o.interrupter, 0.5);

  // Tube triangles: quad (i, j) -> (a, b, c), (a, c, d); the seam is at j = M - 1 -> 0.
  const std::size_t tubeTris = static_cast<std::size_t>(n) * M * 2;
  resizeLarge(mesh.triangles, size.triangles);
  resizeLarge(mesh.seamCorners, mesh.triangles.size());
  std::fill(mesh.seamCorners.begin(), mesh.seamCorners.end(), std::uint8_t(0));
  auto quadStrip = [&](std::size_t tri, int ringA, int ringB, bool flip) {
    // ringA and ringB are first-vertex indices of two rings of M vertices.
    for (int j = 0; j < M; ++j) {
      const int jn = (j + 1) % M;
      const int a = ringA + j, b = ringA + jn, c = ringB + jn, d = ringB + j;
      const std::uint8_t seamB = j == M - 1;  // b and c sit at j = 0 on the far side
      if (!flip) {
        mesh.triangles[tri] = {a, b, c};
        mesh.seamCorners[tri++] = seamB ? 0b110 : 0;
        mesh.triangles[tri] = {a, c, d};
        mesh.seamCorners[tri++] = seamB ? 0b010 : 0;
      } else {
        mesh.triangles[tri] = {a, c, b};
        mesh.seamCorners[tri++] = seamB ? 0b110 : 0;
        mesh.triangles[tri] = {a, d, c};
        mesh.seamCorners[tri++] = seamB ? 0b100 : 0;
      }
    }
  };
  auto buildStrips = [&](int i0, int i1) {
    if (o.interrupter && o.interrupter->stopRequested()) return;  // checked after the loop
    for (int i = i0; i < i1; ++i) {
      const std::size_t first = static_cast<std::size_t>(i) * M * 2;
      quadStrip(first, i * M, (i + 1) % rings * M, false);
      if (closed && i == n - 1)  // ring 0 seen from the loop's end: its corners take seamV
        for (int j = 0; j < M; ++j) {
          mesh.seamCorners[first + 2 * j] |= 0b100 << 3;      // (a, b, c): c
          mesh.seamCorners[first + 2 * j + 1] |= 0b110 << 3;  // (a, c, d): c, d
        }
    }
  };
  if (n >= 4096) {
    tbb::parallel_for(tbb::blocked_range<int>(0, n, 1024),
                      [&](const tbb::blocked_range<int>& r) { buildStrips(r.begin(), r.end()); });
  } else {
    buildStrips(0, n);
  }
  io::checkInterrupt(o.interrupter);

  // Caps. `end` 0 is the start (outward -T), 1 the end (outward +T).
  std::size_t tri = tubeTris;
  std::size_t vert = static_cast<std::size_t>(n + 1) * M;
  // A centre or pole vertex at `p` with normal D, and the fan joining it to a ring.
  auto apex = [&](const Vec3& p, const Vec3& D, double radius, double arc) {
    mesh.positions[vert] = p;
    mesh.normals[vert] = D.cast<float>();
    mesh.uv[vert] = Vector2f(static_cast<float>(0.5 * (world ? perimeter * radius : 1.0)),
                             static_cast<float>(vOf(arc)));
    mesh.seamU[vert] = mesh.uv[vert].x();
    return static_cast<int>(vert++);
  };
  auto fan = [&](int ringFirst, int top, bool flip) {
    for (int j = 0; j < M; ++j) {
      const int a = ringFirst + j, b = ringFirst + (j + 1) % M;
      const bool seam = j == M - 1;  // b sits at j = 0 on the far side
      mesh.triangles[tri] = flip ? std::array<int, 3>{a, top, b} : std::array<int, 3>{a, b, top};
      mesh.seamCorners[tri++] = seam ? (flip ? 0b100 : 0b010) : 0;
    }
  };
  for (int end = 0; end < 2 && o.caps != Caps::None && !closed; ++end) {
    const RingFrame& f = ring[end == 0 ? 0 : n];
    const int base = end == 0 ? 0 : n * M;
    const Vec3 D = end == 0 ? Vec3(-f.T) : f.T;
    const bool flip = end == 0;
    if (o.caps == Caps::Flat) {
      if (star) {
        fan(base, apex(f.center, D, f.radius, f.s), flip);
      } else {
        for (const auto& t : triangulatePolygon(profile.points())) {
          if (flip)
            mesh.triangles[tri++] = {base + t[0], base + t[2], base + t[1]};
          else
            mesh.triangles[tri++] = {base + t[0], base + t[1], base + t[2]};
        }
      }
      continue;
    }
    // Round: rings k = 1 .. K - 1 at phi = k pi / (2K), then the pole at phi = pi / 2.
    int prev = base;
    for (int k = 1; k < K; ++k) {
      const double phi = 0.5 * M_PI * k / K;
      const int first = static_cast<int>(vert);
      const double arc = end == 0 ? -f.radius * phi : L + f.radius * phi;
      for (int j = 0; j < M; ++j)
        place(vert++, f, j, std::cos(phi), D, f.radius * std::sin(phi), std::cos(phi),
              std::sin(phi), vOf(arc));
      quadStrip(tri, prev, first, flip);
      tri += 2 * M;
      prev = first;
    }
    const double poleArc = end == 0 ? -f.radius * M_PI / 2 : L + f.radius * M_PI / 2;
    fan(prev, apex(f.center + f.radius * D, D, f.radius, poleArc), flip);
  }
  if (o.onTightBend)
    for (const TightBend& b : bends)
      o.onTightBend(b);
}

Mesh buildTube(const morph::Curve& curve, const TubeOptions& options) {
  Mesh mesh;
  buildTube(curve, options, mesh);
  return mesh;
}

}  // namespace skin
