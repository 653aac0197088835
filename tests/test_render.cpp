// Preview renders: a sphere level set seen by a camera, images written and read back.
#include <gtest/gtest.h>

#include <filesystem>

#include <ImfChannelList.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <openvdb/tools/LevelSetSphere.h>

#include "skelmorph/io/error.h"
#include "skelmorph/preview/render.h"
#include "skelmorph/skin/error.h"
#include "skelmorph/vdb/convolution.h"

using namespace skelmorph;

using namespace preview;
using namespace vdb;
using namespace skin;
namespace fs = std::filesystem;

namespace {
// Pixel radius of a disc from its area (alpha >= 0.5 pixels).
double discRadius(const Image& img) {
  std::size_t n = 0;
  for (const auto& p : img.rgba)
    n += p[3] >= 0.5f;
  return std::sqrt(double(n) / M_PI);
}
}  // namespace

TEST(Render, SphereLevelSetIsADiscAtTheRightDepth) {
  openvdb::initialize();
  const double R = 1.0, D = 5.0;
  auto sphere = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(
      float(R), openvdb::Vec3f(0, 0, 0), 0.01f);
  Renderer r;
  r.addLevelSet(sphere);
  Camera c;
  c.position = Vec3(0, -D, 0);
  c.target = Vec3::Zero();
  c.fov = 30;
  RenderOptions o;
  o.width = o.height = 200;
  const Image img = r.render(c, o);
  // Silhouette half-angle asin(R / D), projected with the focal length (H / 2) / tan(fov / 2).
  const double expected = std::tan(std::asin(R / D)) / std::tan(15 * M_PI / 180) * 100;
  EXPECT_NEAR(discRadius(img), expected, 1.0);
  EXPECT_NEAR(img.z[100 * 200 + 100], D - R, 0.01);
  EXPECT_EQ(img.rgba[0][3], 0.0f);
  EXPECT_TRUE(std::isinf(img.z[0]));
  EXPECT_GT(img.normal[100 * 200 + 100].dot(Eigen::Vector3f(0, -1, 0)), 0.99f);
  // Orthographic: the disc radius is R over half the view height.
  c.orthographic = true;
  c.height = 4;
  EXPECT_NEAR(discRadius(r.render(c, o)), R / 2.0 * 100, 1.0);
}

TEST(Render, MeshesRenderLikeTheirLevelSet) {
  const ConvolutionGrids g =
      convolve({{{Vec3(0, 0, 0), Vec3(1e-5, 0, 0)}, morph::ScalarField::constant(1.0), 1.0}}, [] {
        ConvolutionOptions o;
        o.voxelSize = 0.02;
        return o;
      }());
  Renderer fromMesh, fromGrid;
  fromMesh.addMesh(meshLevelSet(*g.surface));
  fromGrid.addLevelSet(g.surface);
  Camera c;
  c.position = Vec3(0, -5, 0);
  c.target = Vec3::Zero();
  RenderOptions o;
  o.width = 160;
  o.height = 90;
  o.samples = 4;
  const Image a = fromMesh.render(c, o), b = fromGrid.render(c, o);
  EXPECT_NEAR(discRadius(a), discRadius(b), 0.5);
  EXPECT_NEAR(a.z[45 * 160 + 80], 4.0, 0.02);
  EXPECT_NEAR(b.z[45 * 160 + 80], 4.0, 0.02);
}

TEST(Render, FramingKeepsTheBoundsInViewAndIsStable) {
  const Vec3 lo(-1, -2, 0), hi(3, 1, 2);
  const Camera a = frameBounds(lo, hi), b = frameBounds(lo, hi);
  EXPECT_EQ(a.position, b.position);
  RenderOptions o;
  for (int k = 0; k < 8; ++k) {
    const Vec3 p(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(), k & 4 ? hi.z() : lo.z());
    double x, y, d;
    ASSERT_TRUE(Renderer::project(a, o, p, x, y, d));
    EXPECT_GE(x, 0);
    EXPECT_LE(x, o.width);
    EXPECT_GE(y, 0);
    EXPECT_LE(y, o.height);
  }
}

TEST(Render, ImagesRoundTrip) {
  openvdb::initialize();
  auto sphere = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(
      1.0f, openvdb::Vec3f(0, 0, 0), 0.05f);
  Renderer r;
  r.addLevelSet(sphere);
  RenderOptions o;
  o.width = 64;
  o.height = 36;
  Image img = r.render(frameBounds(Vec3::Constant(-1), Vec3::Constant(1)), o);
  drawCurve(img, frameBounds(Vec3::Constant(-1), Vec3::Constant(1)), o,
            {Vec3(-1, 0, 0), Vec3(1, 0, 0)}, Eigen::Vector3f(0.5f, 0, 0));
  char tmpl[] = "/tmp/skelmorph-img-XXXXXX";
  const fs::path dir = ::mkdtemp(tmpl);
  writeExr((dir / "f.0001.exr").string(), img);
  writePng((dir / "f.0001.png").string(), img);
  writeExrPasses((dir / "f.passes.0001.exr").string(), img);
  // The image: plain RGBA (what Blender loads as one image), nothing else.
  Imf::InputFile in((dir / "f.0001.exr").string().c_str());
  const Imf::ChannelList& ch = in.header().channels();
  std::size_t channels = 0;
  for (auto it = ch.begin(); it != ch.end(); ++it)
    ++channels;
  EXPECT_EQ(channels, 4u);
  for (const char* name : {"R", "G", "B", "A"}) {
    ASSERT_NE(ch.findChannel(name), nullptr) << name;
    EXPECT_EQ(ch.findChannel(name)->type, Imf::HALF) << name;
  }
  EXPECT_EQ(in.header().dataWindow().max.x + 1, 64);
  // The passes, named as Blender's render passes.
  Imf::InputFile passes((dir / "f.passes.0001.exr").string().c_str());
  const Imf::ChannelList& pch = passes.header().channels();
  for (const char* name : {"ViewLayer.Normal.X", "ViewLayer.Normal.Y", "ViewLayer.Normal.Z"}) {
    ASSERT_NE(pch.findChannel(name), nullptr) << name;
    EXPECT_EQ(pch.findChannel(name)->type, Imf::HALF) << name;
  }
  ASSERT_NE(pch.findChannel("ViewLayer.Depth.Z"), nullptr);
  EXPECT_EQ(pch.findChannel("ViewLayer.Depth.Z")->type, Imf::FLOAT);
  int w = 0, h = 0;
  readPngSize((dir / "f.0001.png").string(), w, h);
  EXPECT_EQ(w, 64);
  EXPECT_EQ(h, 36);
  const Image sheet = contactSheet({img, img, img}, {1, 12, 24}, 2);
  EXPECT_EQ(sheet.width, 128);
  EXPECT_EQ(sheet.height, 72);
  EXPECT_THROW(writePng((dir / "no/dir/x.png").string(), img), io::OutputError);
  EXPECT_THROW(writeExr((dir / "no/dir/x.exr").string(), img), io::OutputError);
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir))
    files += e.is_regular_file();
  EXPECT_EQ(files, 3u);
  fs::remove_all(dir);
}

// An image past 8192 x 8192 pixels (or a side past 16384) is refused before
// its buffers are allocated (16384^2 ran out of memory after 17 s).
TEST(Render, HugeImagesAreRefusedBeforeAllocating) {
  preview::Renderer r;
  preview::RenderOptions o;
  o.width = 16384;
  o.height = 16384;
  const preview::Camera camera{};
  try {
    r.render(camera, o);
    ADD_FAILURE();
  } catch (const preview::InvalidOptions& e) {
    EXPECT_NE(std::string(e.what()).find("16384 x 16384 pixels; at most"), std::string::npos);
  }
  o.width = 16385;
  o.height = 1;
  EXPECT_THROW(r.render(camera, o), preview::InvalidOptions);
}
