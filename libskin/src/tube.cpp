#include "skelmorph/skin/tube.h"

#include <sys/mman.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "mesh_source.h"
#include "skelmorph/morph/frames.h"
#include "skelmorph/morph/rotation.h"
#include "skelmorph/skin/error.h"
#include "skelmorph/skin/tube_io.h"

namespace skelmorph::skin {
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

// Refuses, before anything is allocated, a tube too large or a loop on an open skeleton.
void checkTube(const morph::Curve& curve, const TubeOptions& o, const TubeSize& size) {
  if (double(size.triangles) > o.maxTriangles)
    throw InvalidOptions("the tube would have " + std::to_string(size.triangles) +
                         " triangles (about " + std::to_string(size.triangles * 41 >> 30) +
                         " GiB); the limit is " +
                         std::to_string(static_cast<long long>(o.maxTriangles)) +
                         ": fewer sides or fewer skeleton points");
  if (o.closed && !morph::isClosed(curve.points))
    throw InvalidOptions(
        "a closed tube needs a closed skeleton (its last point its first, at "
        "least 3 edges)");
}

// The skeleton's edge frames (RPAF when the curve has none), checked against its edges.
std::vector<Quat> edgeFrames(const morph::Curve& curve, const TubeOptions& o) {
  const int n = static_cast<int>(curve.points.size()) - 1;
  std::vector<Quat> frames = curve.frames;
  if (frames.empty()) frames = morph::computeFrames(curve.points, morph::FrameType::Rpaf);
  if (static_cast<int>(frames.size()) != n)
    throw InvalidOptions("tube skeleton has " + std::to_string(n) + " edges but " +
                         std::to_string(frames.size()) + " frames");
  requireCapRings(o.capRings, "capRings");
  o.radius.validate("tube radius field");
  if (o.radius.empty()) throw InvalidOptions("tube radius field is empty");
  for (std::size_t k = 0; k < o.radius.value.size(); ++k)
    if (!(o.radius.value[k] > 0))
      throw InvalidOptions("tube radius " + std::to_string(o.radius.value[k]) + " (entry " +
                           std::to_string(k) + ") must be > 0");
  return frames;
}

// The skeleton's arc length at each vertex (s) and its edge lengths (len).
struct ArcLengths {
  std::vector<double> s, len;
  explicit ArcLengths(const std::vector<Vec3>& points)
      : s(points.size(), 0.0), len(points.size() - 1) {
    for (std::size_t i = 0; i + 1 < points.size(); ++i) {
      len[i] = (points[i + 1] - points[i]).norm();
      s[i + 1] = s[i] + len[i];
    }
  }
  double total() const { return s.back(); }
};

// Ring frames, radii and the tight-bend report (serial: O(n), cheap). A loop's ring n is
// its ring 0.
std::vector<RingFrame> ringFrames(const morph::Curve& curve, const std::vector<Quat>& frames,
                                  const TubeOptions& o, const ArcLengths& arc,
                                  std::vector<TightBend>& bends) {
  const int n = static_cast<int>(curve.points.size()) - 1;
  const bool closed = o.closed;
  const int rings = closed ? n : n + 1;
  const std::vector<double>&s = arc.s, &len = arc.len;
  const double L = arc.total();
  std::vector<RingFrame> ring(n + 1);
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
      const double rk = f.radius * o.profile.extent() * kappa;
      if (rk > 1.0) {
        TightBend b{i, s[i], rk, f.radius, f.radius};
        if (o.limitRadius) {
          f.radius = 0.999 / (kappa * o.profile.extent());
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
  return ring;
}

// The tube's shape, ring by ring: what a vertex is, wherever it is stored.
struct TubeShape {
  TubeShape(const TubeOptions& o, const std::vector<RingFrame>& ring, double L)
      : o(o),
        profile(o.profile),
        ring(ring),
        n(static_cast<int>(ring.size()) - 1),
        M(o.profile.size()),
        rings(o.closed ? n : n + 1),
        closed(o.closed),
        world(o.uvUnits == UvUnits::World),
        L(L),
        perimeter(o.profile.perimeter()) {}

  // Vertex v: profile vertex j scaled by `scale` and lifted by `lift` along `D` around ring f.
  detail::SourceVertex vertex(std::size_t v, const RingFrame& f, int j, double scale, const Vec3& D,
                              double lift, double cosPhi, double sinPhi, double vCoord) const {
    const Vec2& p = profile.points()[j];
    const Vec2& pn = profile.normals()[j];
    const Vec3 off = offset(f, j, scale);
    Vec3 nrm = pn.x() * f.Y + pn.y() * f.Z;
    if (f.stretch != 1.0)
      nrm += (1.0 / f.stretch - 1.0) * nrm.dot(f.across) * f.across;  // inverse transpose
    nrm.normalize();
    // Radius changing along the curve tilts the side normal towards -T by r' (p . n).
    Vec3 side = nrm - f.dr * p.dot(pn) * f.T;
    side.normalize();
    const Vec3 normal = (cosPhi * side + sinPhi * D).normalized();
    detail::SourceVertex x;
    x.position = f.center + off + lift * D;
    x.normal = normal.cast<float>();
    const double uEnd = world ? perimeter * f.radius : 1.0;
    x.uv = Vector2f(static_cast<float>(profile.perimeterFraction()[j] * uEnd),
                    static_cast<float>(vCoord));
    x.seamU = j == 0 ? static_cast<float>(uEnd) : x.uv.x();
    if (closed) x.seamV = v < std::size_t(M) ? static_cast<float>(world ? L : 1.0) : x.uv.y();
    return x;
  }
  // Profile vertex j scaled by `scale` around ring f, stretched across the bend.
  Vec3 offset(const RingFrame& f, int j, double scale) const {
    const Vec2& p = profile.points()[j];
    Vec3 off = f.radius * scale * (p.x() * f.Y + p.y() * f.Z);
    if (f.stretch != 1.0) off += (f.stretch - 1.0) * off.dot(f.across) * f.across;
    return off;
  }
  // Vertex v of the rings at the skeleton's vertices (v < rings M), vertex j of ring f.
  detail::SourceVertex ringVertex(std::size_t v, const RingFrame& f, int j) const {
    return vertex(v, f, j, 1.0, f.T, 0.0, 1.0, 0.0, vOf(f.s));
  }
  detail::SourceVertex ringVertex(std::size_t v) const {
    return ringVertex(v, ring[v / M], static_cast<int>(v % M));
  }
  // The position alone (ringVertex(v, f, j).position).
  Vec3 ringPosition(const RingFrame& f, int j) const {
    return f.center + offset(f, j, 1.0) + 0.0 * f.T;
  }
  double vOf(double arc) const { return world ? arc : arc / L; }

  // Triangle t < n M 2 of the strips between consecutive rings (the seam at j = M - 1 -> 0),
  // and its seam flags: quad (i, j) -> (a, b, c), (a, c, d).
  std::array<int, 3> stripTriangle(std::size_t t, std::uint8_t& flags) const {
    return stripTriangle(static_cast<int>(t / (2 * std::size_t(M))),
                         static_cast<int>(t % (2 * std::size_t(M)) / 2), t & 1, flags);
  }
  // The first (a, b, c) or second (a, c, d) triangle of quad j of strip i.
  std::array<int, 3> stripTriangle(int i, int j, bool second, std::uint8_t& flags) const {
    const int ringA = i * M, ringB = (i + 1) % rings * M, jn = (j + 1) % M;
    const int a = ringA + j, b = ringA + jn, c = ringB + jn, d = ringB + j;
    const bool seamB = j == M - 1;  // b and c sit at j = 0 on the far side
    flags = seamB ? (second ? 0b010 : 0b110) : 0;
    if (closed && i == n - 1)  // ring 0 seen from the loop's end: its corners take seamV
      flags |= (second ? 0b110 : 0b100) << 3;
    return second ? std::array<int, 3>{a, c, d} : std::array<int, 3>{a, b, c};
  }

  const TubeOptions& o;
  const Profile& profile;
  const std::vector<RingFrame>& ring;
  const int n, M, rings;  // edges, profile vertices, rings
  const bool closed, world;
  const double L, perimeter;
};

// Writes the tube's vertices and triangles into a mesh whose buffers it sizes once. Vertex
// layout: the rings of M, then each cap's vertices (tubeSize); triangles: the strips, then
// the caps.
// `mesh` may hold the caps alone (allocateCaps): its vertex and triangle k are then the tube's
// vBase_ + k and tBase_ + k.
class TubeWriter {
 public:
  TubeWriter(const TubeShape& shape, Mesh& mesh, TubeParts parts = TubeParts::All)
      : positionsOnly_(parts == TubeParts::Positions),
        shape_(shape),
        o_(shape.o),
        profile_(shape.profile),
        ring_(shape.ring),
        mesh_(mesh),
        n_(shape.n),
        M_(shape.M),
        rings_(shape.rings),
        closed_(shape.closed),
        world_(shape.world),
        L_(shape.L),
        perimeter_(shape.perimeter) {}

  void allocate(const TubeSize& size) {
    resizeLarge(mesh_.positions, size.vertices);
    mesh_.seamV.clear();
    if (positionsOnly_) {  // nothing but the positions (and the faces below)
      mesh_.normals.clear();
      mesh_.uv.clear();
      mesh_.seamU.clear();
    } else {
      resizeLarge(mesh_.normals, size.vertices);
      resizeLarge(mesh_.uv, size.vertices);
      resizeLarge(mesh_.seamU, size.vertices);
      if (closed_) resizeLarge(mesh_.seamV, size.vertices);
    }
    resizeLarge(mesh_.triangles, size.triangles);
    resizeLarge(mesh_.seamCorners, mesh_.triangles.size());
    std::fill(mesh_.seamCorners.begin(), mesh_.seamCorners.end(), std::uint8_t(0));
  }
  // The caps' vertices and triangles only (an open tube's, after the rings and strips).
  void allocateCaps(const TubeSize& size) {
    vBase_ = static_cast<std::size_t>(n_ + 1) * M_;
    tBase_ = static_cast<std::size_t>(n_) * M_ * 2;
    const std::size_t vertices = closed_ ? 0 : size.vertices - vBase_;
    const std::size_t triangles = closed_ ? 0 : size.triangles - tBase_;
    mesh_.positions.resize(vertices);
    mesh_.normals.resize(vertices);
    mesh_.uv.resize(vertices);
    mesh_.seamU.resize(vertices);
    mesh_.triangles.resize(triangles);
    mesh_.seamCorners.assign(triangles, 0);
  }

  // The rings at the skeleton's vertices (in parallel for long curves).
  void rings() {
    if (rings_ >= 4096) {
      tbb::parallel_for(tbb::blocked_range<int>(0, rings_, 1024),
                        [&](const tbb::blocked_range<int>& r) { ringRange(r.begin(), r.end()); });
    } else {
      ringRange(0, rings_);
    }
    io::checkInterrupt(o_.interrupter);
  }

  // Tube triangles between consecutive rings; the seam is at j = M - 1 -> 0.
  void strips() {
    if (n_ >= 4096) {
      tbb::parallel_for(tbb::blocked_range<int>(0, n_, 1024),
                        [&](const tbb::blocked_range<int>& r) { stripRange(r.begin(), r.end()); });
    } else {
      stripRange(0, n_);
    }
    io::checkInterrupt(o_.interrupter);
  }

  // Caps. `end` 0 is the start (outward -T), 1 the end (outward +T).
  void caps() {
    tri_ = static_cast<std::size_t>(n_) * M_ * 2;
    vert_ = static_cast<std::size_t>(n_ + 1) * M_;
    for (int end = 0; end < 2 && o_.caps != Caps::None && !closed_; ++end) {
      const RingFrame& f = ring_[end == 0 ? 0 : n_];
      const int base = end == 0 ? 0 : n_ * M_;
      const Vec3 D = end == 0 ? Vec3(-f.T) : f.T;
      if (o_.caps == Caps::Flat)
        flatCap(f, base, D, end == 0);
      else
        roundCap(f, base, D, end == 0);
    }
  }

 private:
  // Vertex v: profile vertex j scaled by `scale` and lifted by `lift` along `D` around ring f.
  void place(std::size_t v, const RingFrame& f, int j, double scale, const Vec3& D, double lift,
             double cosPhi, double sinPhi, double vCoord) {
    store(v, shape_.vertex(v, f, j, scale, D, lift, cosPhi, sinPhi, vCoord));
  }
  void store(std::size_t v, const detail::SourceVertex& x) {
    v -= vBase_;
    mesh_.positions[v] = x.position;
    if (positionsOnly_) return;
    mesh_.normals[v] = x.normal;
    mesh_.uv[v] = x.uv;
    mesh_.seamU[v] = x.seamU;
    if (closed_) mesh_.seamV[v] = x.seamV;
  }
  double vOf(double arc) const { return world_ ? arc : arc / L_; }

  void ringRange(int i0, int i1) {
    if (o_.interrupter && o_.interrupter->stopRequested()) return;  // checked after the loop
    const std::size_t first = std::size_t(i0) * M_, end = std::size_t(i1) * M_;
    if (positionsOnly_) {  // ringVertex(v).position, bit for bit
      for (std::size_t v = first; v < end; ++v)
        mesh_.positions[v - vBase_] = shape_.ringPosition(ring_[v / M_], static_cast<int>(v % M_));
      return;
    }
    for (std::size_t v = first; v < end; ++v)
      store(v, shape_.ringVertex(v));
  }

  // Quad (i, j) -> (a, b, c), (a, c, d) between two rings of M vertices whose first vertices
  // are ringA and ringB.
  void quadStrip(std::size_t tri, int ringA, int ringB, bool flip) {
    tri -= tBase_;
    for (int j = 0; j < M_; ++j) {
      const int jn = (j + 1) % M_;
      const int a = ringA + j, b = ringA + jn, c = ringB + jn, d = ringB + j;
      const std::uint8_t seamB = j == M_ - 1;  // b and c sit at j = 0 on the far side
      if (!flip) {
        mesh_.triangles[tri] = {a, b, c};
        mesh_.seamCorners[tri++] = seamB ? 0b110 : 0;
        mesh_.triangles[tri] = {a, c, d};
        mesh_.seamCorners[tri++] = seamB ? 0b010 : 0;
      } else {
        mesh_.triangles[tri] = {a, c, b};
        mesh_.seamCorners[tri++] = seamB ? 0b110 : 0;
        mesh_.triangles[tri] = {a, d, c};
        mesh_.seamCorners[tri++] = seamB ? 0b100 : 0;
      }
    }
  }

  void stripRange(int i0, int i1) {
    if (o_.interrupter && o_.interrupter->stopRequested()) return;  // checked after the loop
    for (std::size_t t = std::size_t(i0) * M_ * 2, end = std::size_t(i1) * M_ * 2; t < end; ++t)
      mesh_.triangles[t] = shape_.stripTriangle(t, mesh_.seamCorners[t]);
  }

  // A centre or pole vertex at `p` with normal D, and the fan joining it to a ring.
  int apex(const Vec3& p, const Vec3& D, double radius, double arc) {
    const std::size_t v = vert_ - vBase_;
    mesh_.positions[v] = p;
    if (positionsOnly_) return static_cast<int>(vert_++);
    mesh_.normals[v] = D.cast<float>();
    mesh_.uv[v] = Vector2f(static_cast<float>(0.5 * (world_ ? perimeter_ * radius : 1.0)),
                           static_cast<float>(vOf(arc)));
    mesh_.seamU[v] = mesh_.uv[v].x();
    return static_cast<int>(vert_++);
  }
  void fan(int ringFirst, int top, bool flip) {
    for (int j = 0; j < M_; ++j) {
      const int a = ringFirst + j, b = ringFirst + (j + 1) % M_;
      const bool seam = j == M_ - 1;  // b sits at j = 0 on the far side
      mesh_.triangles[tri_ - tBase_] =
          flip ? std::array<int, 3>{a, top, b} : std::array<int, 3>{a, b, top};
      mesh_.seamCorners[tri_++ - tBase_] = seam ? (flip ? 0b100 : 0b010) : 0;
    }
  }

  // A centre fan for a star-shaped profile, else the profile polygon's ear clipping.
  void flatCap(const RingFrame& f, int base, const Vec3& D, bool flip) {
    if (profile_.starShapedAboutOrigin()) {
      fan(base, apex(f.center, D, f.radius, f.s), flip);
      return;
    }
    for (const auto& t : triangulatePolygon(profile_.points())) {
      if (flip)
        mesh_.triangles[tri_++ - tBase_] = {base + t[0], base + t[2], base + t[1]};
      else
        mesh_.triangles[tri_++ - tBase_] = {base + t[0], base + t[1], base + t[2]};
    }
  }

  // Round: rings k = 1 .. K - 1 at phi = k pi / (2K), then the pole at phi = pi / 2.
  void roundCap(const RingFrame& f, int base, const Vec3& D, bool flip) {
    const int K = o_.capRings;
    const bool start = flip;
    int prev = base;
    for (int k = 1; k < K; ++k) {
      const double phi = 0.5 * M_PI * k / K;
      const int first = static_cast<int>(vert_);
      const double arc = start ? -f.radius * phi : L_ + f.radius * phi;
      for (int j = 0; j < M_; ++j)
        place(vert_++, f, j, std::cos(phi), D, f.radius * std::sin(phi), std::cos(phi),
              std::sin(phi), vOf(arc));
      quadStrip(tri_, prev, first, flip);
      tri_ += 2 * M_;
      prev = first;
    }
    const double poleArc = start ? -f.radius * M_PI / 2 : L_ + f.radius * M_PI / 2;
    fan(prev, apex(f.center + f.radius * D, D, f.radius, poleArc), flip);
  }

  const bool positionsOnly_;  // TubeParts::Positions
  const TubeShape& shape_;
  const TubeOptions& o_;
  const Profile& profile_;
  const std::vector<RingFrame>& ring_;
  Mesh& mesh_;
  const int n_, M_, rings_;  // edges, profile vertices, rings
  const bool closed_, world_;
  const double L_, perimeter_;
  std::size_t tri_ = 0, vert_ = 0;     // the caps' next triangle and vertex
  std::size_t vBase_ = 0, tBase_ = 0;  // the tube's indices of the mesh's first ones
};

// The tube as the writers ask for it, never held whole: a ring's vertices come from its
// frame, the strips' triangles from the ring numbers; only the caps (a few rings) are built
// and kept. The same values as buildTube's mesh, bit for bit.
class TubeSource final : public detail::MeshSource {
 public:
  TubeSource(const TubeShape& shape, const TubeSize& size)
      : shape_(shape),
        size_(size),
        ringVertices_(std::size_t(shape.rings) * shape.M),
        stripTriangles_(std::size_t(shape.n) * shape.M * 2) {
    TubeWriter caps(shape, caps_);
    caps.allocateCaps(size);
    caps.caps();
  }
  std::size_t vertexCount() const override { return size_.vertices; }
  std::size_t triangleCount() const override { return size_.triangles; }
  bool hasNormals() const override { return true; }
  bool hasUv() const override { return true; }
  bool hasSeams() const override { return true; }
  bool hasSeamV() const override { return shape_.closed; }
  detail::SourceVertex vertex(std::size_t v) const override {
    if (v < ringVertices_) return shape_.ringVertex(v);
    v -= ringVertices_;
    detail::SourceVertex x;
    x.position = caps_.positions[v];
    x.normal = caps_.normals[v];
    x.uv = caps_.uv[v];
    x.seamU = caps_.seamU[v];
    return x;
  }
  Vec3 position(std::size_t v) const override {
    return v < ringVertices_ ? shape_.ringPosition(shape_.ring[v / shape_.M], int(v % shape_.M))
                             : caps_.positions[v - ringVertices_];
  }
  std::array<int, 3> triangle(std::size_t t) const override {
    std::uint8_t flags;
    return t < stripTriangles_ ? shape_.stripTriangle(t, flags)
                               : caps_.triangles[t - stripTriangles_];
  }
  std::uint8_t seamCorners(std::size_t t) const override {
    std::uint8_t flags = 0;
    if (t < stripTriangles_)
      shape_.stripTriangle(t, flags);
    else
      flags = caps_.seamCorners[t - stripTriangles_];
    return flags;
  }
  // The blocks walk the rings and quads in order (no division a vertex or a triangle).
  void vertices(std::size_t begin, std::size_t end, detail::SourceVertex* out) const override {
    std::size_t v = walkRings(begin, end, [&](std::size_t w, const RingFrame& f, int j) {
      *out++ = shape_.ringVertex(w, f, j);
    });
    for (; v < end; ++v)
      *out++ = vertex(v);
  }
  void positions(std::size_t begin, std::size_t end, Vec3* out) const override {
    std::size_t v = walkRings(begin, end, [&](std::size_t, const RingFrame& f, int j) {
      *out++ = shape_.ringPosition(f, j);
    });
    for (; v < end; ++v)
      *out++ = caps_.positions[v - ringVertices_];
  }
  void triangles(std::size_t begin, std::size_t end, std::array<int, 3>* out,
                 std::uint8_t* flags) const override {
    const std::size_t quads = 2 * std::size_t(shape_.M), strips = std::min(end, stripTriangles_);
    std::size_t t = begin, i = t / quads, r = t % quads;
    std::uint8_t flag = 0;
    for (; t < strips; ++t) {
      *out++ = shape_.stripTriangle(int(i), int(r / 2), r & 1, flag);
      if (flags) *flags++ = flag;
      if (++r == quads) r = 0, ++i;
    }
    for (; t < end; ++t) {
      *out++ = caps_.triangles[t - stripTriangles_];
      if (flags) *flags++ = caps_.seamCorners[t - stripTriangles_];
    }
  }
  // Quad M - 1 of every strip (its corners at j = 0 seen from the far side), the whole last
  // strip of a loop (ring 0 seen from the loop's end), then the caps' own.
  std::vector<std::size_t> seamTriangles() const override {
    std::vector<std::size_t> out;
    const std::size_t quads = 2 * std::size_t(shape_.M);
    for (int i = 0; i < shape_.n; ++i) {
      const std::size_t first = std::size_t(i) * quads;
      if (shape_.closed && i == shape_.n - 1) {
        for (std::size_t t = first; t < first + quads; ++t)
          out.push_back(t);
      } else {
        out.push_back(first + quads - 2);
        out.push_back(first + quads - 1);
      }
    }
    for (std::size_t k = 0; k < caps_.seamCorners.size(); ++k)
      if (caps_.seamCorners[k] != 0) out.push_back(stripTriangles_ + k);
    return out;
  }
  bool indicesInRange() const override { return true; }  // the rings' and caps' numbers

 private:
  const TubeShape& shape_;
  const TubeSize size_;
  const std::size_t ringVertices_, stripTriangles_;
  Mesh caps_;  // vertex k: the tube's ringVertices_ + k; triangle k: stripTriangles_ + k

  // Calls each(v, ring, j) for the ring vertices v of [begin, end), in order; returns the
  // first vertex after them (a cap's, or end).
  template <class Each>
  std::size_t walkRings(std::size_t begin, std::size_t end, const Each& each) const {
    const std::size_t M = std::size_t(shape_.M), last = std::min(end, ringVertices_);
    std::size_t v = begin, i = v / M, j = v % M;
    for (; v < last; ++v) {
      each(v, shape_.ring[i], int(j));
      if (++j == M) j = 0, ++i;
    }
    return v;
  }
};

}  // namespace

void requireCapRings(int rings, const std::string& what) {
  if (rings < 1 || rings > kMaxCapRings)
    throw InvalidOptions(what + " must be in [1, " + std::to_string(kMaxCapRings) + "], got " +
                         std::to_string(rings));
}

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

namespace {

// What buildTube and writeTube check and compute first: the size, the rings' frames, the
// tight bends.
struct Rings {
  TubeSize size;
  std::vector<RingFrame> ring;
  double length = 0;
  std::vector<TightBend> bends;
};
Rings ringsOf(const morph::Curve& curve, const TubeOptions& o) {
  morph::validatePolyline(curve.points, "tube skeleton");
  Rings r;
  r.size = tubeSize(curve.points.size(), o);
  checkTube(curve, o, r.size);
  const std::vector<Quat> frames = edgeFrames(curve, o);
  const ArcLengths arc(curve.points);
  r.ring = ringFrames(curve, frames, o, arc, r.bends);
  r.length = arc.total();
  return r;
}

void tellTightBends(const TubeOptions& o, const Rings& r) {
  if (o.onTightBend)
    for (const TightBend& b : r.bends)
      o.onTightBend(b);
}

}  // namespace

void buildTube(const morph::Curve& curve, const TubeOptions& o, Mesh& mesh, TubeParts parts) {
  const Rings r = ringsOf(curve, o);
  const TubeShape shape(o, r.ring, r.length);
  TubeWriter builder(shape, mesh, parts);
  builder.allocate(r.size);
  builder.rings();
  io::reportProgress(o.interrupter, 0.5);
  builder.strips();
  builder.caps();
  tellTightBends(o, r);
}

void buildTubeVertices(const morph::Curve& curve, const TubeOptions& o, Mesh& mesh,
                       TubeParts parts) {
  const Rings r = ringsOf(curve, o);
  const std::size_t attributes = parts == TubeParts::All ? r.size.vertices : 0;
  if (mesh.vertexCount() != r.size.vertices || mesh.triangleCount() != r.size.triangles ||
      mesh.seamCorners.size() != r.size.triangles || mesh.normals.size() != attributes ||
      mesh.uv.size() != attributes || mesh.seamU.size() != attributes ||
      mesh.seamV.size() != (o.closed ? attributes : 0))
    throw InvalidOptions("buildTubeVertices: the mesh does not hold a tube of " +
                         std::to_string(r.size.vertices) + " vertices and " +
                         std::to_string(r.size.triangles) + " triangles" +
                         (parts == TubeParts::All ? "" : " (positions only)"));
  const TubeShape shape(o, r.ring, r.length);
  TubeWriter builder(shape, mesh, parts);
  builder.rings();
  io::reportProgress(o.interrupter, 0.5);
  builder.caps();  // the caps' few triangles are written again (the same values)
  tellTightBends(o, r);
}

void writeTube(const std::string& path, const morph::Curve& curve, const TubeOptions& o,
               morph::UpAxis up, Precision precision) {
  const Rings r = ringsOf(curve, o);
  tellTightBends(o, r);
  const TubeShape shape(o, r.ring, r.length);
  detail::writeSource(path, TubeSource(shape, r.size), o.interrupter, up, precision);
}

Mesh buildTube(const morph::Curve& curve, const TubeOptions& options) {
  Mesh mesh;
  buildTube(curve, options, mesh);
  return mesh;
}

}  // namespace skelmorph::skin