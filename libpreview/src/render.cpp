#include "skelmorph/preview/render.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include <Imath/half.h>
#include <cstring>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <ImfStdIO.h>
#include <openvdb/tools/RayIntersector.h>
#include <png.h>
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include "skelmorph/io/atomic_file.h"
#include "skelmorph/io/error.h"
#include "skelmorph/io/input.h"
#include "skelmorph/skin/error.h"

namespace skelmorph::preview {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

struct Ray {
  Vec3 o, d;
};

struct CameraBasis {
  Vec3 f, r, u;
  double tanHalf, aspect;
};

CameraBasis basis(const Camera& c, const RenderOptions& o) {
  CameraBasis b;
  b.f = (c.target - c.position).normalized();
  b.r = b.f.cross(c.up).normalized();
  if (!b.r.allFinite() || b.r.norm() < 0.5) b.r = b.f.unitOrthogonal();
  b.u = b.r.cross(b.f);
  b.tanHalf = std::tan(0.5 * c.fov * M_PI / 180.0);
  b.aspect = double(o.width) / o.height;
  return b;
}

Ray cameraRay(const Camera& c, const CameraBasis& b, const RenderOptions& o, double px, double py) {
  const double x = 2.0 * px / o.width - 1.0, y = 1.0 - 2.0 * py / o.height;
  if (c.orthographic) {
    const double hh = 0.5 * c.height;
    return {c.position + x * hh * b.aspect * b.r + y * hh * b.u, b.f};
  }
  return {c.position, (b.f + x * b.tanHalf * b.aspect * b.r + y * b.tanHalf * b.u).normalized()};
}

float toSrgb(float v) {
  v = std::clamp(v, 0.0f, 1.0f);
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

}  // namespace

// A bounding volume hierarchy over triangles: median split of centroids on the widest axis,
// leaves of up to 4 triangles.
struct Renderer::Bvh {
  struct Tri {
    Vec3 a, e1, e2;
    Eigen::Vector3f na, nb, nc;
  };
  struct Node {
    Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
    int first = 0, count = 0, right = 0;  // leaf: [first, first + count); inner: left = this + 1
  };
  std::vector<Tri> tris;
  std::vector<Node> nodes;

  void build() {
    nodes.clear();
    if (tris.empty()) return;
    std::vector<int> idx(tris.size());
    for (std::size_t i = 0; i < idx.size(); ++i)
      idx[i] = int(i);
    std::vector<Vec3> c(tris.size());
    for (std::size_t i = 0; i < tris.size(); ++i)
      c[i] = tris[i].a + (tris[i].e1 + tris[i].e2) / 3.0;
    nodes.reserve(2 * tris.size() / 4 + 1);
    buildNode(idx, c, 0, int(idx.size()));
    std::vector<Tri> sorted(tris.size());
    for (std::size_t i = 0; i < idx.size(); ++i)
      sorted[i] = tris[idx[i]];
    tris.swap(sorted);
  }

  int buildNode(std::vector<int>& idx, const std::vector<Vec3>& c, int first, int count) {
    const int id = int(nodes.size());
    nodes.push_back({});
    Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
    Vec3 clo = lo, chi = hi;
    for (int i = first; i < first + count; ++i) {
      const Tri& t = tris[idx[i]];
      for (const Vec3& p : {t.a, Vec3(t.a + t.e1), Vec3(t.a + t.e2)})
        lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
      clo = clo.cwiseMin(c[idx[i]]), chi = chi.cwiseMax(c[idx[i]]);
    }
    nodes[id].lo = lo;
    nodes[id].hi = hi;
    if (count <= 4) {
      nodes[id].first = first;
      nodes[id].count = count;
      return id;
    }
    int axis = 0;
    (chi - clo).maxCoeff(&axis);
    const int mid = first + count / 2;
    std::nth_element(idx.begin() + first, idx.begin() + mid, idx.begin() + first + count,
                     [&](int a, int b) { return c[a][axis] < c[b][axis]; });
    buildNode(idx, c, first, mid - first);
    const int right = buildNode(idx, c, mid, first + count - mid);
    nodes[id].right = right;
    return id;
  }

  static bool slab(const Ray& r, const Vec3& inv, const Node& n, double tmax) {
    double t0 = 0, t1 = tmax;
    for (int k = 0; k < 3; ++k) {
      double a = (n.lo[k] - r.o[k]) * inv[k], b = (n.hi[k] - r.o[k]) * inv[k];
      if (a > b) std::swap(a, b);
      t0 = std::max(t0, a);
      t1 = std::min(t1, b);
      if (t0 > t1) return false;
    }
    return true;
  }

  // Nearest hit: distance t and interpolated normal.
  bool intersect(const Ray& r, double& tBest, Vec3& normal) const {
    if (nodes.empty()) return false;
    const Vec3 inv(1.0 / r.d.x(), 1.0 / r.d.y(), 1.0 / r.d.z());
    int stack[64];
    int sp = 0;
    stack[sp++] = 0;
    bool hit = false;
    while (sp > 0) {
      const Node& n = nodes[stack[--sp]];
      if (!slab(r, inv, n, tBest)) continue;
      if (n.count > 0) {
        for (int i = n.first; i < n.first + n.count; ++i) {
          const Tri& t = tris[i];  // Moller-Trumbore
          const Vec3 p = r.d.cross(t.e2);
          const double det = t.e1.dot(p);
          if (std::abs(det) < 1e-18) continue;
          const double invDet = 1.0 / det;
          const Vec3 s = r.o - t.a;
          const double u = s.dot(p) * invDet;
          if (u < 0 || u > 1) continue;
          const Vec3 q = s.cross(t.e1);
          const double v = r.d.dot(q) * invDet;
          if (v < 0 || u + v > 1) continue;
          const double tt = t.e2.dot(q) * invDet;
          if (tt > 1e-9 && tt < tBest) {
            tBest = tt;
            const Eigen::Vector3f nf = float(1 - u - v) * t.na + float(u) * t.nb + float(v) * t.nc;
            normal = nf.cast<double>().normalized();
            hit = true;
          }
        }
      } else if (sp < 62) {
        stack[sp++] = n.right;
        stack[sp++] = int(&n - nodes.data()) + 1;
      }
    }
    return hit;
  }
};

Renderer::Renderer() : bvh_(std::make_unique<Bvh>()) {}
Renderer::~Renderer() = default;

void Renderer::addMesh(const Mesh& m) {
  for (const auto& t : m.triangles) {
    const Vec3 &a = m.positions[t[0]], &b = m.positions[t[1]], &c = m.positions[t[2]];
    bvh_->tris.push_back({a, b - a, c - a, m.normals[t[0]], m.normals[t[1]], m.normals[t[2]]});
  }
  bvh_->build();
}

void Renderer::addLevelSet(openvdb::FloatGrid::ConstPtr grid) {
  if (!grid || grid->getGridClass() != openvdb::GRID_LEVEL_SET)
    throw InvalidOptions("only level set grids can be ray cast");
  grids_.push_back(std::move(grid));
}

bool Renderer::project(const Camera& c, const RenderOptions& o, const Vec3& p, double& x, double& y,
                       double& depth) {
  const CameraBasis b = basis(c, o);
  const Vec3 d = p - c.position;
  const double zf = d.dot(b.f);
  if (c.orthographic) {
    const double hh = 0.5 * c.height;
    x = (d.dot(b.r) / (hh * b.aspect) + 1) * 0.5 * o.width;
    y = (1 - d.dot(b.u) / hh) * 0.5 * o.height;
    depth = zf;
    return true;
  }
  if (zf <= 1e-9) return false;
  x = (d.dot(b.r) / (zf * b.tanHalf * b.aspect) + 1) * 0.5 * o.width;
  y = (1 - d.dot(b.u) / (zf * b.tanHalf)) * 0.5 * o.height;
  depth = d.norm();
  return true;
}

Image Renderer::render(const Camera& c, const RenderOptions& o) const {
  if (o.width < 1 || o.height < 1 || o.samples < 1)
    throw InvalidOptions("render size and samples must be >= 1");
  if (o.width > kMaxSide || o.height > kMaxSide || double(o.width) * o.height > kMaxPixels)
    throw InvalidOptions("a render of " + std::to_string(o.width) + " x " +
                               std::to_string(o.height) + " pixels; at most " +
                               std::to_string(kMaxSide) + " a side and 8192 x 8192 in all");
  Image img;
  img.width = o.width;
  img.height = o.height;
  // Large images take seconds to allocate (page faults): polled between the buffers.
  io::checkInterrupt(o.interrupter);
  img.rgba.assign(std::size_t(o.width) * o.height, {0, 0, 0, 0});
  io::checkInterrupt(o.interrupter);
  img.z.assign(img.rgba.size(), kInf);
  io::checkInterrupt(o.interrupter);
  img.normal.assign(img.rgba.size(), Eigen::Vector3f::Zero());
  const CameraBasis b = basis(c, o);
  using Intersector = openvdb::tools::LevelSetRayIntersector<openvdb::FloatGrid>;
  std::vector<std::unique_ptr<Intersector>> prototypes;
  for (const auto& g : grids_)
    prototypes.push_back(std::make_unique<Intersector>(*g));
  const Vec3 key = (-b.f + 0.6 * b.u - 0.5 * b.r).normalized();
  const Vec3 fill = (-b.f - 0.2 * b.u + 0.8 * b.r).normalized();
  const int k = std::max(1, int(std::round(std::sqrt(double(o.samples)))));
  // Rows of tiles done, for progress (a row of one tile counts once per tile).
  const double rows = double(o.height) * std::ceil(double(o.width) / 16);
  std::atomic<std::size_t> rowsDone{0};
  tbb::parallel_for(
      tbb::blocked_range2d<int>(0, o.height, 16, 0, o.width, 16),
      [&](const tbb::blocked_range2d<int>& tile) {
        std::vector<Intersector> lsri;
        for (const auto& p : prototypes)
          lsri.push_back(*p);  // one accessor per task
        for (int y = tile.rows().begin(); y < tile.rows().end(); ++y) {
          // Polled per row: the partitioner may hand out blocks much larger than the grain.
          if (o.interrupter) {
            if (o.interrupter->stopRequested()) return;  // thrown after the loop
            o.interrupter->progress(double(rowsDone++) / double(rows));
          }
          for (int x = tile.cols().begin(); x < tile.cols().end(); ++x) {
            std::array<float, 4> acc{0, 0, 0, 0};
            float zNear = kInf;
            Eigen::Vector3f nNear = Eigen::Vector3f::Zero();
            for (int s = 0; s < o.samples; ++s) {
              const double sx = o.samples == 1 ? 0.5 : ((s % k) + 0.5) / k;
              const double sy = o.samples == 1 ? 0.5 : ((s / k % k) + 0.5) / k;
              const Ray r = cameraRay(c, b, o, x + sx, y + sy);
              double t = std::numeric_limits<double>::infinity();
              Vec3 n = Vec3::Zero();
              bool hit = bvh_->intersect(r, t, n);
              for (auto& l : lsri) {
                openvdb::math::Ray<double> ray(openvdb::Vec3d(r.o.x(), r.o.y(), r.o.z()),
                                               openvdb::Vec3d(r.d.x(), r.d.y(), r.d.z()));
                openvdb::Vec3d w, nw;
                double tw = 0;
                if (l.intersectsWS(ray, w, nw, tw) && tw < t) {
                  t = tw;
                  n = Vec3(nw.x(), nw.y(), nw.z()).normalized();
                  hit = true;
                }
              }
              if (!hit) continue;
              if (n.dot(r.d) > 0) n = -n;
              const double shade =
                  0.15 + 0.75 * std::max(0.0, n.dot(key)) + 0.3 * std::max(0.0, n.dot(fill));
              for (int ch = 0; ch < 3; ++ch)
                acc[ch] += float(o.color[ch] * shade);
              acc[3] += 1;
              if (t < zNear) zNear = float(t), nNear = n.cast<float>();
            }
            const std::size_t i = std::size_t(y) * o.width + x;
            for (int ch = 0; ch < 4; ++ch)
              img.rgba[i][ch] = acc[ch] / o.samples;  // premultiplied
            img.z[i] = zNear;
            img.normal[i] = nNear;
          }
        }
      });
  io::checkInterrupt(o.interrupter);
  io::reportProgress(o.interrupter, 1.0);
  return img;
}

void drawCurve(Image& img, const Camera& c, const RenderOptions& o, const std::vector<Vec3>& pts,
               const Eigen::Vector3f& color) {
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    double x0, y0, x1, y1, d;
    if (!Renderer::project(c, o, pts[i], x0, y0, d) ||
        !Renderer::project(c, o, pts[i + 1], x1, y1, d))
      continue;
    const int steps = int(std::ceil(std::max(std::abs(x1 - x0), std::abs(y1 - y0)))) + 1;
    for (int s = 0; s <= steps && steps < 100000; ++s) {
      const double f = double(s) / steps;
      const int x = int(std::floor(x0 + f * (x1 - x0))), y = int(std::floor(y0 + f * (y1 - y0)));
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx) {
          const int px = x + dx, py = y + dy;
          if (px < 0 || py < 0 || px >= img.width || py >= img.height) continue;
          img.at(px, py) = {color.x(), color.y(), color.z(), 1.0f};
        }
    }
  }
}

namespace {

// One EXR image with the given channels (half or float planes, row 0 at the top), encoded in
// memory, then written by the atomic writer (checked, synced, renamed).
struct ExrChannel {
  std::string name;
  Imf::PixelType type;
  std::vector<char> plane;
};

void writeChannels(const std::string& path, const Image& img, std::vector<ExrChannel>& channels) {
  Imf::StdOSStream encoded;
  try {
    Imf::Header header(img.width, img.height);
    Imf::FrameBuffer fb;
    for (ExrChannel& c : channels) {
      const std::size_t bytes = c.type == Imf::HALF ? sizeof(half) : sizeof(float);
      header.channels().insert(c.name.c_str(), Imf::Channel(c.type));
      fb.insert(c.name.c_str(), Imf::Slice(c.type, c.plane.data(), bytes, bytes * img.width));
    }
    Imf::OutputFile file(encoded, header);
    file.setFrameBuffer(fb);
    file.writePixels(img.height);
  } catch (const std::exception& e) {
    throw io::OutputError(path + ": cannot encode the EXR image: " + e.what());
  }
  io::writeFileAtomic(path, encoded.str());
}

template <class F>
ExrChannel halfChannel(const std::string& name, std::size_t n, F value) {
  ExrChannel c{name, Imf::HALF, std::vector<char>(n * sizeof(half))};
  half* h = reinterpret_cast<half*>(c.plane.data());
  for (std::size_t i = 0; i < n; ++i)
    h[i] = half(value(i));
  return c;
}

}  // namespace

void writeExr(const std::string& path, const Image& img) {
  const std::size_t n = img.rgba.size();
  std::vector<ExrChannel> channels;
  for (int ch = 0; ch < 4; ++ch)
    channels.push_back(
        halfChannel(std::string(1, "RGBA"[ch]), n, [&](std::size_t i) { return img.rgba[i][ch]; }));
  writeChannels(path, img, channels);
}

void writeExrPasses(const std::string& path, const Image& img) {
  const std::size_t n = img.rgba.size();
  std::vector<ExrChannel> channels;
  ExrChannel z{std::string(kPassLayer) + ".Depth.Z", Imf::FLOAT,
               std::vector<char>(n * sizeof(float))};
  std::memcpy(z.plane.data(), img.z.data(), n * sizeof(float));
  channels.push_back(std::move(z));
  for (int ch = 0; ch < 3; ++ch)
    channels.push_back(halfChannel(std::string(kPassLayer) + ".Normal." + "XYZ"[ch], n,
                                   [&](std::size_t i) { return img.normal[i][ch]; }));
  writeChannels(path, img, channels);
}

void writePng(const std::string& path, const Image& img) {
  std::vector<unsigned char> px(img.rgba.size() * 4);
  for (std::size_t i = 0; i < img.rgba.size(); ++i) {
    const float a = img.rgba[i][3];
    for (int ch = 0; ch < 3; ++ch)
      px[4 * i + ch] = (unsigned char)std::lround(255 * toSrgb(a > 0 ? img.rgba[i][ch] / a : 0.0f));
    px[4 * i + 3] = (unsigned char)std::lround(255 * std::clamp(a, 0.0f, 1.0f));
  }
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = png_uint_32(img.width);
  image.height = png_uint_32(img.height);
  image.format = PNG_FORMAT_RGBA;
  // Encoded in memory (the size asked first), then written by the atomic writer.
  png_alloc_size_t bytes = 0;
  if (!png_image_write_to_memory(&image, nullptr, &bytes, 0, px.data(), 4 * img.width, nullptr))
    throw io::OutputError(path + ": cannot encode the PNG image: " + image.message);
  std::string encoded(bytes, '\0');
  if (!png_image_write_to_memory(&image, encoded.data(), &bytes, 0, px.data(), 4 * img.width,
                                 nullptr))
    throw io::OutputError(path + ": cannot encode the PNG image: " + image.message);
  encoded.resize(bytes);
  io::writeFileAtomic(path, encoded);
}

void readPngSize(const std::string& path, int& width, int& height) {
  // A regular file, or refused before it is opened; read whole (images of at most 1 GiB).
  const std::string data = io::readFile(path, std::uintmax_t(1) << 30, "PNG image");
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&image, data.data(), data.size()))
    throw io::InputError(path + ": cannot read the PNG image: " + image.message);
  width = int(image.width);
  height = int(image.height);
  png_image_free(&image);
}

Image contactSheet(const std::vector<Image>& tiles, const std::vector<int>& labels, int columns) {
  if (tiles.empty()) throw InvalidOptions("a contact sheet needs at least one image");
  const int w = tiles[0].width, h = tiles[0].height;
  const int rows = (int(tiles.size()) + columns - 1) / columns;
  Image sheet;
  sheet.width = w * columns;
  sheet.height = h * rows;
  sheet.rgba.assign(std::size_t(sheet.width) * sheet.height, {1, 1, 1, 1});
  sheet.z.assign(sheet.rgba.size(), kInf);
  sheet.normal.assign(sheet.rgba.size(), Eigen::Vector3f::Zero());
  // 3x5 digits, one bit per pixel, rows top to bottom.
  static const unsigned short kDigits[10] = {0x7B6F, 0x2492, 0x73E7, 0x79E7, 0x49ED,
                                             0x79CF, 0x7BCF, 0x4927, 0x7BEF, 0x79EF};
  for (std::size_t t = 0; t < tiles.size(); ++t) {
    const int ox = int(t % columns) * w, oy = int(t / columns) * h;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const auto& p = tiles[t].rgba[std::size_t(y) * w + x];
        auto& q = sheet.rgba[std::size_t(oy + y) * sheet.width + ox + x];
        for (int ch = 0; ch < 3; ++ch)
          q[ch] = p[ch] + (1 - p[3]);  // over white
        q[3] = 1;
      }
    const std::string label = t < labels.size() ? std::to_string(labels[t]) : "";
    for (std::size_t d = 0; d < label.size(); ++d) {
      if (label[d] < '0' || label[d] > '9') continue;
      const unsigned short glyph = kDigits[label[d] - '0'];
      for (int gy = 0; gy < 5; ++gy)
        for (int gx = 0; gx < 3; ++gx)
          if (glyph >> (gy * 3 + gx) & 1)
            for (int s = 0; s < 4; ++s) {
              const int x = ox + 4 + int(d) * 8 + gx * 2 + s % 2, y = oy + 4 + gy * 2 + s / 2;
              if (x < sheet.width && y < sheet.height)
                sheet.rgba[std::size_t(y) * sheet.width + x] = {0, 0, 0, 1};
            }
    }
  }
  return sheet;
}

Camera frameBounds(const Vec3& lo, const Vec3& hi, double fov, double aspect) {
  Camera c;
  c.fov = fov;
  c.target = 0.5 * (lo + hi);
  const double radius = std::max(0.5 * (hi - lo).norm(), 1e-6);
  const double half = 0.5 * fov * M_PI / 180.0;
  const double fit = std::min(std::tan(half), std::tan(half) * aspect);
  const double dist = radius / std::sin(std::atan(fit)) * 1.05;
  c.position = c.target + dist * Vec3(0.55, -0.75, 0.37).normalized();
  c.height = 2.1 * radius;
  return c;
}

}  // namespace skelmorph::preview