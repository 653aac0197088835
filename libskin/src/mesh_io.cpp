#include "skelmorph/skin/mesh_io.h"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <sstream>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include "mesh_source.h"
#include "skelmorph/io/atomic_file.h"
#include "skelmorph/io/error.h"
#include "skelmorph/io/format.h"
#include "skelmorph/skin/error.h"

namespace skelmorph::skin {
namespace {

// A record's bytes, written in place at `p`: numbers as std::to_chars gives them (the shortest
// form that reads back to the same value), binary values as little-endian copies. The caller
// leaves room for the record (writeChunks' maxRecord).
struct Put {
  char* p;
  Put& text(const char* s) {
    while (*s)
      *p++ = *s++;
    return *this;
  }
  template <class T>
  Put& num(T v) {
    p = std::to_chars(p, p + 64, v).ptr;  // 64 > the longest double (24 characters)
    return *this;
  }
  Put& sp() {
    *p++ = ' ';
    return *this;
  }
  template <class T>
  Put& bin(T v) {
    static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "PLY and STL records are LE");
    std::memcpy(p, &v, sizeof v);
    p += sizeof v;
    return *this;
  }
};

// Runs `work` (TBB algorithms) in a context of its own, isolated: a cancelled caller (another
// frame of a run failing) cannot cut a check or a sort short, and a thread waiting here runs
// only this work, not another frame of a run.
template <class Work>
void whole(const Work& work) {
  tbb::task_group_context own(tbb::task_group_context::isolated);
  tbb::task_group group(own);
  tbb::this_task_arena::isolate([&] { group.run_and_wait(work); });
}

// Records [0, n) encoded in chunks, in parallel, and written to the file in order while the
// next chunks are encoded (a pipeline: one chunk to the file at a time, the others encoding on
// the other threads). The bytes are those of one pass in order: each record's encoding
// depends on the record alone. records(begin, end, put) writes records [begin, end), at most
// maxRecord bytes each (a chunk's, so that a source computes them as a block). Each
// chunk in flight has a buffer, reused: the pipeline holds at most `tokens` chunks and
// writes them in order, so chunk c's buffer (c mod tokens) was written out with chunk
// c - tokens. Isolated: a thread waiting here runs only this pipeline's work, not another
// frame of a run (which would hold its own file and meshes meanwhile).
template <class Records>
void writeChunks(io::AtomicFile& f, std::size_t n, std::size_t maxRecord, const Records& records) {
  constexpr std::size_t kChunk = std::size_t(1) << 14;
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  if (chunks == 0) return;
  const std::size_t tokens = std::min<std::size_t>(
      chunks, static_cast<std::size_t>(tbb::this_task_arena::max_concurrency()) + 2);
  std::vector<std::unique_ptr<char[]>> buffers(tokens);
  struct Piece {
    const char* data;
    std::size_t bytes;
  };
  std::size_t next = 0;
  auto source = [&](tbb::flow_control& fc) -> std::size_t {
    if (next == chunks) fc.stop();
    return next++;
  };
  auto encode = [&](std::size_t c) {
    std::unique_ptr<char[]>& buffer = buffers[c % tokens];
    if (!buffer) buffer.reset(new char[std::min(n, kChunk) * maxRecord]);
    Put put{buffer.get()};
    records(c * kChunk, std::min(n, c * kChunk + kChunk), put);
    return Piece{buffer.get(), static_cast<std::size_t>(put.p - buffer.get())};
  };
  std::size_t written = 0;
  auto sink = [&](const Piece& piece) {
    f.write(piece.data, piece.bytes);
    ++written;
  };
  // A context of its own: a cancelled caller (another frame of a run failing) must not end
  // the pipeline early, which would return as if every chunk were written.
  tbb::task_group_context own(tbb::task_group_context::isolated);
  tbb::this_task_arena::isolate([&] {
    tbb::parallel_pipeline(
        tokens,
        tbb::make_filter<void, std::size_t>(tbb::filter_mode::serial_in_order, source) &
            tbb::make_filter<std::size_t, Piece>(tbb::filter_mode::parallel, encode) &
            tbb::make_filter<Piece, void>(tbb::filter_mode::serial_in_order, sink),
        own);
  });
  if (written != chunks)  // not expected: the file must not be committed short
    throw io::OutputError(f.path() + ": " + std::to_string(chunks - written) +
                          " of its pieces were not written");
}

// The longest text records: "v " and three doubles of at most 24 characters; "f" and three
// corners of three 10-digit indices. Binary: a PLY vertex of doubles is 44 bytes, STL's 50.
constexpr std::size_t kTextRecord = 128, kBinaryRecord = 64;

using detail::MeshSource;
using detail::SourceVertex;

// Which of a vertex's texture coordinates a corner uses, from its triangle's seam flags `c`:
// 0 its own, 1 with seamU, 2 with seamV, 3 with both (a closed tube's two seams cross at
// vertex 0).
int cornerVariant(std::uint8_t c, bool seamV, int k) {
  return (c >> k & 1) | ((seamV ? c >> (3 + k) & 1 : 0) << 1);
}

// The copies of seam vertices (with the u, the v or both seen from a seam's far side),
// numbered from nv in the order of the triangles' corners: list holds (vertex, variant) by
// number - nv, and index the pairs (3 v + variant - 1, number) sorted by the first, for the
// corners that use a copy only (a sparse index: a dense one of 3 nv ints cost the 1e5 x 32
// tube's writers 38 MB of fresh pages, a quarter of `skelmorph tube`). Empty without seams.
struct SeamCopies {
  std::vector<std::pair<std::size_t, int>> index;
  std::vector<std::pair<int, int>> list;
  bool seamV = false;
  // The file's vertex of corner k of a triangle `tri` whose seam flags are `c`.
  int of(const std::array<int, 3>& tri, std::uint8_t c, int k) const {
    const int v = tri[k];
    if (index.empty()) return v;  // no seams (or no UVs, no seamCorners at all)
    const int variant = cornerVariant(c, seamV, k);
    if (variant == 0) return v;
    const std::size_t key = 3 * std::size_t(v) + variant - 1;
    return std::lower_bound(index.begin(), index.end(), std::make_pair(key, 0))->second;
  }
};

SeamCopies seamCopies(const MeshSource& m) {
  SeamCopies c;
  if (!m.hasUv() || !m.hasSeams()) return c;
  c.seamV = m.hasSeamV();
  // Every corner that uses a copy, (key, its place among them), in the triangles' order.
  const std::vector<std::size_t> seams = m.seamTriangles();
  std::vector<std::pair<std::size_t, std::size_t>> corners;
  corners.reserve(3 * seams.size());
  for (std::size_t t : seams) {
    const std::uint8_t flags = m.seamCorners(t);
    const std::array<int, 3> tri = m.triangle(t);
    for (int k = 0; k < 3; ++k) {
      const int variant = cornerVariant(flags, c.seamV, k);
      if (variant != 0) corners.push_back({3 * std::size_t(tri[k]) + variant - 1, corners.size()});
    }
  }
  // One copy per key, numbered in the order of its first corner. (Every sort here orders
  // distinct elements: in parallel, the same result.)
  whole([&] { tbb::parallel_sort(corners.begin(), corners.end()); });
  corners.erase(std::unique(corners.begin(), corners.end(),
                            [](const auto& a, const auto& b) { return a.first == b.first; }),
                corners.end());
  whole([&] {
    tbb::parallel_sort(corners.begin(), corners.end(),
                       [](const auto& a, const auto& b) { return a.second < b.second; });
  });
  const int nv = static_cast<int>(m.vertexCount());
  c.list.reserve(corners.size());
  c.index.reserve(corners.size());
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const std::size_t key = corners[i].first;
    c.list.push_back({int(key / 3), int(key % 3) + 1});
    c.index.push_back({key, nv + int(i)});
  }
  whole([&] { tbb::parallel_sort(c.index.begin(), c.index.end()); });
  return c;
}

// A chunk's vertices, positions or triangles, fetched as a block into this thread's buffers
// (reused: the writers' chunks and the checks' blocks are at most 16 Ki records).
struct Block {
  const SourceVertex* vertices(const MeshSource& m, std::size_t begin, std::size_t end) {
    vertex.resize(end - begin);
    m.vertices(begin, end, vertex.data());
    return vertex.data();
  }
  const Vec3* positions(const MeshSource& m, std::size_t begin, std::size_t end) {
    position.resize(end - begin);
    m.positions(begin, end, position.data());
    return position.data();
  }
  // Triangles, and their seam flags when `withFlags` (else flags() is not to be read).
  const std::array<int, 3>* triangles(const MeshSource& m, std::size_t begin, std::size_t end,
                                      bool withFlags) {
    triangle.resize(end - begin);
    flag.resize(withFlags ? end - begin : 0);
    m.triangles(begin, end, triangle.data(), withFlags ? flag.data() : nullptr);
    return triangle.data();
  }
  std::uint8_t flags(std::size_t k) const { return flag.empty() ? 0 : flag[k]; }

  std::vector<SourceVertex> vertex;
  std::vector<Vec3> position;
  std::vector<std::array<int, 3>> triangle;
  std::vector<std::uint8_t> flag;
};
thread_local Block tBlock;

// The texture coordinate of a vertex in a variant.
Eigen::Vector2f variantUv(const SourceVertex& x, int variant) {
  return Eigen::Vector2f(variant & 1 ? x.seamU : x.uv.x(), variant & 2 ? x.seamV : x.uv.y());
}

// Blocks of 16 Ki vertices or triangles for the checks, in parallel.
constexpr std::size_t kCheckBlock = std::size_t(1) << 14;

void checkIndices(const MeshSource& m, const std::string& path) {
  const std::size_t nv = m.vertexCount(), triangles = m.triangleCount();
  if (nv > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw io::OutputError(path + ": more vertices than a 32-bit index holds");
  if (m.indicesInRange()) return;
  auto outside = [&](int v) { return v < 0 || static_cast<std::size_t>(v) >= nv; };
  // The first triangle with a corner outside, or `triangles`: the one a loop in order finds.
  std::size_t f = triangles;
  whole([&] {
    f = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, triangles, kCheckBlock), triangles,
        [&](const tbb::blocked_range<std::size_t>& r, std::size_t found) {
          if (r.begin() >= found) return found;
          const std::array<int, 3>* tri = tBlock.triangles(m, r.begin(), r.end(), false);
          for (std::size_t t = r.begin(); t < r.end(); ++t, ++tri)
            if (outside((*tri)[0]) || outside((*tri)[1]) || outside((*tri)[2])) return t;
          return found;
        },
        [](std::size_t a, std::size_t b) { return std::min(a, b); }, tbb::simple_partitioner());
  });
  if (f == triangles) return;
  for (int v : m.triangle(f))
    if (outside(v))
      throw io::OutputError(path + ": triangle " + std::to_string(f) + " refers to vertex " +
                            std::to_string(v) + " of " + std::to_string(nv));
}

// A value that single precision holds (finite, at most FLT_MAX in magnitude).
bool fitsFloat(double v) {
  return std::isfinite(v) && std::abs(v) <= std::numeric_limits<float>::max();
}

// Every coordinate finite and within single precision, the precision DCC tools read meshes
// in (and STL and the point caches store): a radius of 1e300 or a NaN must not reach a file.
// The first vertex with a bad position is named, else the first with a bad normal, else the
// first with a bad texture coordinate. Vertices are scanned in blocks (ValueScan::scan, in
// any order) and the firsts kept (a block's scan stops at its first bad position).
class ValueScan {
 public:
  explicit ValueScan(const MeshSource& m)
      : m_(m),
        nv_(m.vertexCount()),
        normals_(m.hasNormals()),
        uv_(m.hasUv()),
        seams_(uv_ && m.hasSeams()),
        position_(nv_),
        normal_(nv_),
        uvFirst_(nv_) {}

  // Vertices [begin, end), x[0] being vertex begin.
  void scan(std::size_t begin, std::size_t end, const SourceVertex* x) {
    for (std::size_t v = begin; v < end && v < position_; ++v, ++x) {
      const Vec3& p = x->position;
      if (!fitsFloat(p.x()) || !fitsFloat(p.y()) || !fitsFloat(p.z())) lower(position_, v);
      if (normals_ && !x->normal.allFinite()) lower(normal_, v);
      if (uv_ && (!x->uv.allFinite() || (seams_ && !std::isfinite(x->seamU)))) lower(uvFirst_, v);
    }
  }
  bool done(std::size_t begin) const { return begin >= position_; }

  void throwFirst(const std::string& path) const {
    auto text = [](double v) {
      std::ostringstream s;
      s << v;
      return s.str();
    };
    if (position_ < nv_) {
      const Vec3 p = m_.vertex(position_).position;
      throw io::InputError(path + ": vertex " + std::to_string(position_) + " is at (" +
                           text(p.x()) + ", " + text(p.y()) + ", " + text(p.z()) +
                           "), not a finite single-precision position; nothing is written (is "
                           "a radius or a coordinate too large?)");
    }
    if (normal_ < nv_)
      throw io::InputError(path + ": the normal of vertex " + std::to_string(normal_) +
                           " is not finite; nothing is written (is a radius too large?)");
    if (uvFirst_ < nv_)
      throw io::InputError(path + ": the texture coordinate of vertex " + std::to_string(uvFirst_) +
                           " is not finite in single precision; nothing is written (is a "
                           "radius too large for world-unit UVs?)");
  }

 private:
  static void lower(std::atomic<std::size_t>& first, std::size_t v) {
    std::size_t now = first.load();
    while (v < now && !first.compare_exchange_weak(now, v)) {
    }
  }
  const MeshSource& m_;
  const std::size_t nv_;
  const bool normals_, uv_, seams_;
  std::atomic<std::size_t> position_, normal_, uvFirst_;
};

void checkValues(const MeshSource& m, const std::string& path) {
  ValueScan scan(m);
  whole([&] {
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, m.vertexCount(), kCheckBlock),
        [&](const tbb::blocked_range<std::size_t>& r) {
          if (scan.done(r.begin())) return;
          scan.scan(r.begin(), r.end(), tBlock.vertices(m, r.begin(), r.end()));
        },
        tbb::simple_partitioner());  // blocks of at most kCheckBlock (tBlock)
  });
  scan.throwFirst(path);
}

// The face records of [begin, end): `corner(tri, flags, k)` for each corner k, in a block.
template <class Face>
auto faces(const MeshSource& m, const SeamCopies& copy, const Face& face) {
  return [&m, &copy, face](std::size_t begin, std::size_t end, Put& put) {  // used at once
    const std::array<int, 3>* tri = tBlock.triangles(m, begin, end, !copy.index.empty());
    for (std::size_t k = 0; k < end - begin; ++k)
      face(tri[k], tBlock.flags(k), put);
  };
}

// Wavefront OBJ: v, vn, vt per vertex; the corners on the profile's seam get a vt of their
// own (u from the far side), so textures do not smear across the seam.
void writeObj(io::AtomicFile& f, const MeshSource& m) {
  const bool normals = m.hasNormals(), uv = m.hasUv();
  const std::size_t nv = m.vertexCount();
  f.write("# skelmorph mesh: " + std::to_string(nv) + " vertices, " +
          std::to_string(m.triangleCount()) + " triangles\n");
  writeChunks(f, nv, kTextRecord, [&](std::size_t begin, std::size_t end, Put& put) {
    const Vec3* p = tBlock.positions(m, begin, end);
    for (std::size_t v = begin; v < end; ++v, ++p)
      put.text("v ").num(p->x()).sp().num(p->y()).sp().num(p->z()).text("\n");
  });
  if (normals)
    writeChunks(f, nv, kTextRecord, [&](std::size_t begin, std::size_t end, Put& put) {
      const SourceVertex* x = tBlock.vertices(m, begin, end);
      for (std::size_t v = begin; v < end; ++v, ++x) {
        const Eigen::Vector3f& n = x->normal;
        put.text("vn ").num(n.x()).sp().num(n.y()).sp().num(n.z()).text("\n");
      }
    });
  // The vt lines: one per vertex, then one per seam copy (its u, v or both from a seam's far
  // side) in the order of the corners, as PLY numbers its copies.
  const SeamCopies copy = uv ? seamCopies(m) : SeamCopies{};
  if (uv)
    writeChunks(
        f, nv + copy.list.size(), kTextRecord, [&](std::size_t begin, std::size_t end, Put& put) {
          const SourceVertex* x = tBlock.vertices(m, std::min(begin, nv), std::min(end, nv));
          for (std::size_t i = begin; i < end; ++i) {
            const Eigen::Vector2f t =
                i < nv ? x[i - begin].uv
                       : variantUv(m.vertex(std::size_t(copy.list[i - nv].first)),
                                   copy.list[i - nv].second);
            put.text("vt ").num(t.x()).sp().num(t.y()).text("\n");
          }
        });
  writeChunks(f, m.triangleCount(), kTextRecord,
              faces(m, copy, [&](const std::array<int, 3>& tri, std::uint8_t flags, Put& put) {
                put.text("f");
                for (int k = 0; k < 3; ++k) {
                  const int v = tri[k];
                  put.sp().num(v + 1);
                  if (uv || normals) {
                    put.text("/");
                    if (uv) put.num(copy.of(tri, flags, k) + 1);
                    if (normals) put.text("/").num(v + 1);
                  }
                }
                put.text("\n");
              }));
}

// Binary little-endian PLY: float (or double) x y z, float nx ny nz, float s t (the names
// Blender reads), int triangle lists. UVs are per vertex in PLY: each seam vertex is written
// twice, the copy with the u of the seam's far side, and the seam's corners use the copy.
// `scan`: the values are checked as the vertices are encoded (each is computed once), and
// the file refused after them (the caller's atomic file is then never committed).
void writePly(io::AtomicFile& f, const MeshSource& m, Precision precision, ValueScan& scan) {
  const bool normals = m.hasNormals(), uv = m.hasUv();
  const SeamCopies copy = seamCopies(m);
  const std::size_t nv = m.vertexCount();
  // The file's vertices: every vertex, then the copies (fileVertices(m, Ply)).
  const std::size_t vertices = nv + copy.list.size();
  std::string header = "ply\nformat binary_little_endian 1.0\ncomment skelmorph\n";
  header += "element vertex " + std::to_string(vertices) + "\n";
  const bool doubles = precision == Precision::Double;
  header += doubles ? "property double x\nproperty double y\nproperty double z\n"
                    : "property float x\nproperty float y\nproperty float z\n";
  if (normals) header += "property float nx\nproperty float ny\nproperty float nz\n";
  if (uv) header += "property float s\nproperty float t\n";
  header += "element face " + std::to_string(m.triangleCount()) + "\n";
  header += "property list uchar int vertex_indices\nend_header\n";
  f.write(header);
  writeChunks(f, vertices, kBinaryRecord, [&](std::size_t begin, std::size_t end, Put& put) {
    const SourceVertex* block = tBlock.vertices(m, std::min(begin, nv), std::min(end, nv));
    scan.scan(std::min(begin, nv), std::min(end, nv), block);
    for (std::size_t i = begin; i < end; ++i) {
      const SourceVertex x =
          i < nv ? block[i - begin] : m.vertex(std::size_t(copy.list[i - nv].first));
      for (int k = 0; k < 3; ++k)
        if (doubles)
          put.bin(x.position[k]);
        else
          put.bin(static_cast<float>(x.position[k]));
      if (normals)
        for (int k = 0; k < 3; ++k)
          put.bin(x.normal[k]);
      if (uv) {
        const Eigen::Vector2f t = variantUv(x, i < nv ? 0 : copy.list[i - nv].second);
        put.bin(t.x()).bin(t.y());
      }
    }
  });
  scan.throwFirst(f.path());
  writeChunks(f, m.triangleCount(), kBinaryRecord,
              faces(m, copy, [&](const std::array<int, 3>& tri, std::uint8_t flags, Put& put) {
                put.bin(std::uint8_t(3));
                for (int k = 0; k < 3; ++k)
                  put.bin(std::int32_t(copy.of(tri, flags, k)));
              }));
}

// OFF (NOFF with per-vertex normals).
void writeOff(io::AtomicFile& f, const MeshSource& m) {
  const bool normals = m.hasNormals();
  f.write(std::string(normals ? "NOFF\n" : "OFF\n") + std::to_string(m.vertexCount()) + " " +
          std::to_string(m.triangleCount()) + " 0\n");
  writeChunks(f, m.vertexCount(), kTextRecord, [&](std::size_t begin, std::size_t end, Put& put) {
    if (normals) {
      const SourceVertex* x = tBlock.vertices(m, begin, end);
      for (std::size_t v = begin; v < end; ++v, ++x) {
        const Vec3& p = x->position;
        const Eigen::Vector3f& n = x->normal;
        put.num(p.x()).sp().num(p.y()).sp().num(p.z());
        put.sp().num(n.x()).sp().num(n.y()).sp().num(n.z()).text("\n");
      }
    } else {
      const Vec3* p = tBlock.positions(m, begin, end);
      for (std::size_t v = begin; v < end; ++v, ++p)
        put.num(p->x()).sp().num(p->y()).sp().num(p->z()).text("\n");
    }
  });
  const SeamCopies none;
  writeChunks(f, m.triangleCount(), kTextRecord,
              faces(m, none, [](const std::array<int, 3>& t, std::uint8_t, Put& put) {
                put.text("3 ").num(t[0]).sp().num(t[1]).sp().num(t[2]).text("\n");
              }));
}

// Binary STL: an 80-byte header, the count, then per triangle its unit normal and corners
// (float) and a zero attribute.
void writeStl(io::AtomicFile& f, const MeshSource& m, const std::string& path) {
  if (m.triangleCount() > std::numeric_limits<std::uint32_t>::max())
    throw io::OutputError(path + ": more triangles than binary STL can hold");
  char header[84] = {};
  std::memcpy(header, "skelmorph binary STL", 20);
  const auto count = static_cast<std::uint32_t>(m.triangleCount());
  Put{header + 80}.bin(count);
  f.write(header, sizeof header);
  const SeamCopies none;
  writeChunks(f, m.triangleCount(), kBinaryRecord,
              faces(m, none, [&](const std::array<int, 3>& t, std::uint8_t, Put& put) {
                const Vec3 a = m.position(t[0]), b = m.position(t[1]), c = m.position(t[2]);
                const Vec3 cross = (b - a).cross(c - a);
                const Vec3 n = cross.norm() > 0 ? Vec3(cross.normalized()) : Vec3::Zero();
                for (const Vec3* p : {&n, &a, &b, &c})
                  for (int k = 0; k < 3; ++k)
                    put.bin(static_cast<float>((*p)[k]));
                put.bin(std::uint16_t(0));
              }));
}

// A source in the files' axes: positions and normals turned as toUpAxis turns a Mesh.
class TurnedSource final : public MeshSource {
 public:
  TurnedSource(const MeshSource& s, morph::UpAxis up) : s_(s), up_(up) {}
  std::size_t vertexCount() const override { return s_.vertexCount(); }
  std::size_t triangleCount() const override { return s_.triangleCount(); }
  bool hasNormals() const override { return s_.hasNormals(); }
  bool hasUv() const override { return s_.hasUv(); }
  bool hasSeams() const override { return s_.hasSeams(); }
  bool hasSeamV() const override { return s_.hasSeamV(); }
  SourceVertex vertex(std::size_t v) const override {
    SourceVertex x = s_.vertex(v);
    x.position = morph::toUpAxis(x.position, up_);
    x.normal = morph::toUpAxis(x.normal.cast<double>(), up_).cast<float>();
    return x;
  }
  Vec3 position(std::size_t v) const override { return morph::toUpAxis(s_.position(v), up_); }
  std::array<int, 3> triangle(std::size_t t) const override { return s_.triangle(t); }
  std::uint8_t seamCorners(std::size_t t) const override { return s_.seamCorners(t); }
  void vertices(std::size_t begin, std::size_t end, SourceVertex* out) const override {
    s_.vertices(begin, end, out);
    for (std::size_t v = begin; v < end; ++v, ++out) {
      out->position = morph::toUpAxis(out->position, up_);
      out->normal = morph::toUpAxis(out->normal.cast<double>(), up_).cast<float>();
    }
  }
  void positions(std::size_t begin, std::size_t end, Vec3* out) const override {
    s_.positions(begin, end, out);
    for (std::size_t v = begin; v < end; ++v, ++out)
      *out = morph::toUpAxis(*out, up_);
  }
  void triangles(std::size_t begin, std::size_t end, std::array<int, 3>* out,
                 std::uint8_t* flags) const override {
    s_.triangles(begin, end, out, flags);
  }
  std::vector<std::size_t> seamTriangles() const override { return s_.seamTriangles(); }
  bool indicesInRange() const override { return s_.indicesInRange(); }

 private:
  const MeshSource& s_;
  const morph::UpAxis up_;
};

}  // namespace

namespace detail {

SourceVertex HeldMesh::vertex(std::size_t v) const {
  SourceVertex x;
  x.position = m_.positions[v];
  if (v < m_.normals.size()) x.normal = m_.normals[v];
  if (v < m_.uv.size()) x.uv = m_.uv[v];
  if (v < m_.seamU.size()) x.seamU = m_.seamU[v];
  if (v < m_.seamV.size()) x.seamV = m_.seamV[v];
  return x;
}

void writeSource(const std::string& path, const MeshSource& source,
                 const io::Interrupter* interrupter, morph::UpAxis up, Precision precision) {
  if (up != morph::UpAxis::Z)
    return writeSource(path, TurnedSource(source, up), interrupter, morph::UpAxis::Z, precision);
  const io::Format format = requireMeshFormat(path);
  checkIndices(source, path);
  // Written straight into the atomic file, every write checked (a full disk or a size limit
  // is an error, not a truncated file), then synced and renamed into place. No lock: the
  // frames of a run write in parallel.
  auto write = [&](ValueScan* scan) {
    io::AtomicFile file(path, interrupter);
    if (format == io::Format::Obj) writeObj(file, source);
    if (format == io::Format::Ply) writePly(file, source, precision, *scan);
    if (format == io::Format::Off) writeOff(file, source);
    if (format == io::Format::Stl) writeStl(file, source, path);
    file.commit();
  };
  if (format != io::Format::Ply) {
    checkValues(source, path);
    return write(nullptr);
  }
  // PLY checks the values as it encodes them (a tube's vertices computed once). A bad value
  // still comes first, as for the other formats: when the file cannot be made or written
  // (or a stop comes), the values are checked before that error is told.
  ValueScan scan(source);
  try {
    write(&scan);
  } catch (const io::InputError&) {
    throw;
  } catch (const io::Interrupted&) {  // a stop is told at once
    throw;
  } catch (const io::Error&) {
    checkValues(source, path);
    throw;
  }
}

}  // namespace detail

void writeMesh(const std::string& path, const Mesh& mesh, const io::Interrupter* interrupter,
               morph::UpAxis up, Precision precision) {
  detail::writeSource(path, detail::HeldMesh(mesh), interrupter, up, precision);
}

namespace {

// Whether every value of a held mesh passes ValueScan's checks, read straight from its arrays
// (no SourceVertex blocks): a live tube is checked on every build, and it fits.
bool valuesFit(const Mesh& m) {
  const detail::HeldMesh held(m);
  const bool normals = held.hasNormals(), uv = held.hasUv(), seams = uv && held.hasSeams();
  // Isolated: in a cancelled caller's context, skipped blocks would count as fitting.
  tbb::task_group_context own(tbb::task_group_context::isolated);
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, m.positions.size(), kCheckBlock), true,
      [&](const tbb::blocked_range<std::size_t>& r, bool ok) {
        for (std::size_t v = r.begin(); v < r.end(); ++v) {
          const Vec3& p = m.positions[v];
          ok &= fitsFloat(p.x()) & fitsFloat(p.y()) & fitsFloat(p.z());
          if (normals) ok &= m.normals[v].allFinite();
          if (uv) ok &= m.uv[v].allFinite() & (!seams || std::isfinite(m.seamU[v]));
        }
        return ok;
      },
      [](bool a, bool b) { return a && b; }, tbb::auto_partitioner(), own);
}

}  // namespace

void checkMeshValues(const Mesh& mesh, const std::string& what) {
  if (valuesFit(mesh)) return;
  checkValues(detail::HeldMesh(mesh), what);  // the first bad value named
}

std::vector<int> fileVertices(const Mesh& mesh, io::Format format) {
  std::vector<int> out;
  if (format != io::Format::Obj && format != io::Format::Ply && format != io::Format::Off)
    return out;
  out.resize(mesh.positions.size());
  for (std::size_t v = 0; v < out.size(); ++v)
    out[v] = static_cast<int>(v);
  if (format == io::Format::Ply) {
    for (const auto& [v, variant] : seamCopies(detail::HeldMesh(mesh)).list)
      out.push_back(v);
  }
  return out;
}

io::Format requireMeshFormat(const std::string& path) {
  return io::requireFormat(
      path, {io::Format::Obj, io::Format::Ply, io::Format::Off, io::Format::Stl}, "mesh");
}

}  // namespace skelmorph::skin
