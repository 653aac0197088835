#include "skelmorph/scene/frame_files.h"

#include <cstdio>
#include <filesystem>

namespace skelmorph::scene {

namespace fs = std::filesystem;

std::string frameName(const std::string& dir, const std::string& name, int frame,
                      const std::string& ext) {
  char buf[32];
  // 4 digits after the sign: -1 is "-0001" (not "-001", one digit short of its neighbours)
  if (frame < 0)
    std::snprintf(buf, sizeof buf, ".-%04lld.", -static_cast<long long>(frame));
  else
    std::snprintf(buf, sizeof buf, ".%04d.", frame);
  return (fs::path(dir) / (name + buf + ext)).string();
}

std::string framePattern(const std::string& dir, const std::string& name, const std::string& ext) {
  return (fs::path(dir) / (name + ".####." + ext)).string();
}

std::vector<Output> frameOutputs(const Scene& s, const std::string& dir, int f) {
  using Kind = Output::Kind;
  std::vector<Output> out;
  auto add = [&](Kind kind, std::size_t index, const std::string& name, const std::string& ext) {
    out.push_back({kind, int(index), frameName(dir, name, f, ext), name, ext});
  };
  if (s.curveFormat != "none")
    for (std::size_t i = 0; i < s.skeletons.size(); ++i)
      if (s.skeletons[i].writeCurve) add(Kind::Curve, i, s.skeletons[i].name, s.curveFormat);
  for (std::size_t i = 0; i < s.tubes.size(); ++i)
    add(Kind::TubeMesh, i, s.tubes[i].name, s.meshFormat);
  for (std::size_t i = 0; i < s.convolutions.size(); ++i) {
    if (s.vdb) add(Kind::ConvolutionVdb, i, s.convolutions[i].name, "vdb");
    if (s.convolutions[i].mesh) add(Kind::ConvolutionMesh, i, s.convolutions[i].name, s.meshFormat);
  }
  for (std::size_t i = 0; i < s.deforms.size(); ++i)
    for (const io::Format f : s.deforms[i].frames)  // none: `formats` lists caches alone
      add(Kind::DeformMesh, i, s.deforms[i].name, io::extension(f));
  if (s.preview.enabled) {
    add(Kind::PreviewExr, 0, s.preview.name, "exr");
    add(Kind::PreviewPasses, 0, s.preview.name + ".passes", "exr");
    add(Kind::PreviewPng, 0, s.preview.name, "png");
  }
  return out;
}

}  // namespace skelmorph::scene
