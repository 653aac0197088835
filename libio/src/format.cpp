#include "skelmorph/io/format.h"

#include <cctype>
#include <filesystem>

#include "skelmorph/io/error.h"

namespace skelmorph::io {
namespace {

struct Entry {
  Format format;
  const char* ext;
};
constexpr Entry kFormats[] = {
    {Format::Xyz, "xyz"},   {Format::Obj, "obj"}, {Format::Ply, "ply"}, {Format::Off, "off"},
    {Format::Stl, "stl"},   {Format::Vdb, "vdb"}, {Format::Exr, "exr"}, {Format::Png, "png"},
    {Format::Toml, "toml"}, {Format::Pc2, "pc2"}, {Format::Mdd, "mdd"},
};

}  // namespace

Format formatOf(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  if (ext.size() < 2) return Format::Unknown;
  ext.erase(0, 1);
  for (char& c : ext)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const Entry& e : kFormats)
    if (ext == e.ext) return e.format;
  return Format::Unknown;
}

const char* extension(Format format) {
  for (const Entry& e : kFormats)
    if (e.format == format) return e.ext;
  return "";
}

Format requireFormat(const std::string& path, std::initializer_list<Format> allowed,
                     const std::string& what) {
  const Format f = formatOf(path);
  for (Format a : allowed)
    if (a == f) return f;
  std::string list;
  std::size_t k = 0;
  for (Format a : allowed) {
    list += (k == 0 ? "" : k + 1 == allowed.size() ? " or " : ", ");
    list += std::string(".") + extension(a);
    ++k;
  }
  const std::string ext = std::filesystem::path(path).extension().string();
  throw InputError(path + ": unknown " + what + " format '" + ext + "' (expected " + list + ")");
}

}  // namespace skelmorph::io