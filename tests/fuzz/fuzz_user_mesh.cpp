// Fuzz target: the user mesh reader (skin::readUserMesh, the deformer's input) on the bytes
// after the first, written to a scratch file whose extension the first byte picks (modulo 3:
// 0 .obj, 1 .ply, 2 .off; seeds: `?` whole OBJ, `3` object "A", `1` PLY, `2` OFF); (first byte / 3)
// modulo 3 picks the OBJ object: none (the whole file), "" (the unnamed one) or "A". Anything but
// an io::InputError is a bug, and so are: face offsets that do not increase by 3 or more from 0 to
// the corners' count, a corner or a normal's vertex out of range, counts that disagree, a whole
// file not written back byte for byte with its positions unchanged (an OBJ whose vn lines are
// shared by several vertices gains vn lines: then the file written reads back as the same mesh
// and is written back byte for byte), and a file written with moved positions and turned normals
// that does not read back with the same faces and counts.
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
  auto corners = [&](const std::vector<int>& c, std::size_t values) {
    if (values > 0 && c.size() != m.faceVertices.size()) fuzz::fail("not one index a corner");
    for (int x : c)
      if (x < -1 || (x >= 0 && std::size_t(x) >= values))
        fuzz::fail("a corner's index is out of range");
  };
  corners(m.cornerUvs, m.uvs.size());
  corners(m.cornerNormals, m.normals.size());
}

// Written into the next format (skin::writeUserMeshAs), refused with a message or read back
// with the same vertices and faces.
void convert(const skin::UserMesh& m, const fuzz::Scratch& scratch, int next) {
  static const char* const kOut[] = {"as.obj", "as.ply", "as.off"};
  const std::string out = scratch.write(kOut[next], nullptr, 0);
  try {
    skin::writeUserMeshAs(m, m.positions, &m.normals, out, morph::UpAxis::Z);
  } catch (const io::InputError&) {  // a vertex PLY or OFF cannot carry, a float overflow
    return;
  }
  try {
    const skin::UserMesh r = skin::readUserMesh(out);
    checkMesh(r);
    if (r.vertexCount() != m.vertexCount() || r.faceVertices != m.faceVertices)
      fuzz::fail("the mesh written in another format reads back other vertices or faces");
  } catch (const io::InputError&) {
    fuzz::fail("the mesh written in another format could not be read back");
  }
}

std::string bytesOf(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The `vn` lines of an OBJ text (a line whose first blank-separated token is "vn").
std::size_t vnLines(const std::string& text) {
  std::size_t count = 0, at = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  while (at < text.size()) {
    while (at < text.size() && (text[at] == ' ' || text[at] == '\t' || text[at] == '\r'))
      ++at;
    const std::size_t end = text.find('\n', at);
    const std::size_t stop = end == std::string::npos ? text.size() : end;
    if (text.compare(at, 2, "vn") == 0 &&
        (at + 2 == stop || text[at + 2] == ' ' || text[at + 2] == '\t' || text[at + 2] == '\r' ||
         text[at + 2] == '#'))
      ++count;
    at = stop + 1;
  }
  return count;
}

bool sameMesh(const skin::UserMesh& a, const skin::UserMesh& b) {
  return a.positions == b.positions && a.normals == b.normals && a.normalVertex == b.normalVertex &&
         a.faceOffsets == b.faceOffsets && a.faceVertices == b.faceVertices;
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
  const std::string input(reinterpret_cast<const char*>(data + 1), size - 1);
  const bool split = whole && data[0] % 3 == 0 && m.normals.size() != vnLines(input);
  if (whole && !split && bytesOf(out) != input)
    fuzz::fail("the whole file was not written back byte for byte");
  if (split) {  // shared vn lines split: the same mesh, and a fixed point of reading and writing
    if (m.normals.size() < vnLines(input)) fuzz::fail("vn lines were lost");
    const std::string first = bytesOf(out);
    skin::UserMesh r;
    try {
      r = skin::readUserMesh(out);
      skin::writeUserMesh(r, r.positions, &r.normals, out, morph::UpAxis::Z);
    } catch (const io::InputError&) {
      fuzz::fail("the file with its normals split could not be read back and written");
    }
    if (!sameMesh(r, m)) fuzz::fail("the file with its normals split reads back another mesh");
    if (bytesOf(out) != first) fuzz::fail("the file with its normals split changed when rewritten");
    if (vnLines(first) != m.normals.size()) fuzz::fail("not one vn line a normal");
  }
  convert(m, scratch, (data[0] % 3 + 1) % 3);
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
