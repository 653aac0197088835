// Fuzz target: the user mesh reader (skin::readUserMesh, the deformer's input) on the bytes
// after the first, written to a scratch file whose extension the first byte picks (modulo 3:
// 0 .obj, 1 .ply, 2 .off; seeds: `?` whole OBJ, `3` object "A", `1` PLY, `2` OFF); (first byte / 3)
// modulo 3 picks the OBJ object: none (the whole file), "" (the unnamed one) or "A". Anything but
// an io::InputError is a bug, and so are: face offsets that do not increase by 3 or more from 0 to
// the corners' count, a corner or a normal's vertex out of range, counts that disagree, a whole
// file not written back byte for byte with its positions unchanged, and a file written with moved
// positions and turned normals that does not read back with the same faces and counts.
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include "fuzz_scratch.h"
#include "skelmorph/io/error.h"
#include "skelmorph/skin/user_mesh.h"

using namespace skelmorph;

namespace {

void checkMesh(const skin::UserMesh& m) {
  const std::size_t nv = m.positions.size();
  if (nv == 0) fuzz::fail("a mesh without vertices was accepted");
  if (m.faceOffsets.empty() || m.faceOffsets.front() != 0 ||
      m.faceOffsets.back() != m.faceVertices.size())
    fuzz::fail("the face offsets do not run from 0 to the corners' count");
  for (std::size_t f = 0; f + 1 < m.faceOffsets.size(); ++f)
    if (m.faceOffsets[f + 1] < m.faceOffsets[f] + 3) fuzz::fail("a face has fewer than 3 corners");
  for (int v : m.faceVertices)
    if (v < 0 || std::size_t(v) >= nv) fuzz::fail("a corner's vertex is out of range");
  if (m.normalVertex.size() != m.normals.size()) fuzz::fail("normalVertex is not one a normal");
  for (int v : m.normalVertex)
    if (v < -1 || (v >= 0 && std::size_t(v) >= nv)) fuzz::fail("a normal's vertex is out of range");
  for (const skin::Vec3& p : m.positions)
    if (!p.allFinite()) fuzz::fail("a position is not finite");
}

std::string bytesOf(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  static const fuzz::Scratch scratch;
  static const char* const kNames[] = {"mesh.obj", "mesh.ply", "mesh.off"};
  const char* name = kNames[data[0] % 3];
  const std::string path = scratch.write(name, data + 1, size - 1);
  const int pick = (data[0] / 3) % 3;
  const std::optional<std::string> object =
      pick == 0 ? std::nullopt : std::optional<std::string>(pick == 1 ? "" : "A");
  skin::UserMesh m;
  try {
    m = skin::readUserMesh(path, data[0] % 3 == 0 ? object : std::nullopt);
  } catch (const io::InputError&) {  // bad input, said so: fine
    return 0;
  }
  checkMesh(m);
  const std::string out = scratch.write(std::string("out.") + (name + 5), nullptr, 0);
  try {
    skin::writeUserMesh(m, m.positions, &m.normals, out, morph::UpAxis::Z);
  } catch (const io::InputError&) {
    fuzz::fail("the mesh as read could not be written back");
  }
  const bool whole = pick == 0 || data[0] % 3 != 0;  // no OBJ object picked
  if (whole && bytesOf(out) != std::string(reinterpret_cast<const char*>(data + 1), size - 1))
    fuzz::fail("the whole file was not written back byte for byte");
  std::vector<skin::Vec3> p = m.positions, n = m.normals;
  for (skin::Vec3& x : p)
    x += skin::Vec3(0.25, -0.5, 1.0);
  for (skin::Vec3& x : n)
    x = skin::Vec3(-x.y(), x.x(), x.z());
  try {
    skin::writeUserMesh(m, p, &n, out, morph::UpAxis::Y);
  } catch (const io::InputError&) {  // a float property moved past single precision: said so
    return 0;
  }
  try {
    const skin::UserMesh r = skin::readUserMesh(out, std::nullopt, morph::UpAxis::Y);
    checkMesh(r);
    if (r.positions.size() != m.positions.size() || r.normals.size() != m.normals.size() ||
        r.faceVertices != m.faceVertices || r.faceOffsets != m.faceOffsets)
      fuzz::fail("the moved mesh does not read back with the same counts and faces");
  } catch (const io::InputError&) {
    fuzz::fail("the moved mesh written could not be read back");
  }
  return 0;
}
