// OFF as a template (user_mesh.h): "[ST][C][N]OFF", the counts "V F [E]", one vertex a line
// (x y z, then nx ny nz for NOFF, then colours and texture coordinates, kept), one face a
// line ("n i1 .. in", then a colour, kept). Comments ('#') and blank lines kept.
#include <cstdint>
#include <limits>

#include "skelmorph/io/error.h"
#include "skelmorph/morph/error.h"
#include "user_mesh_file.h"

namespace skelmorph::skin {
namespace {

using morph::ParseError;

// The next line with tokens; the lines without are copied to the template as they are.
bool nextContent(LineWalker& walker, UserMeshFile& f, TextLine& t,
                 std::vector<std::string_view>& tok) {
  while (walker.next(t)) {
    tok = lineTokens(std::string_view(f.bytes.data() + t.begin, t.end - t.begin));
    if (!tok.empty()) return true;
    addCopy(f, t.begin, t.next);
  }
  return false;
}

// "[ST][C][N]OFF": true with normals, refusing the variants skelmorph does not read; `uvs`:
// ST without C (with colours, whose count varies, the texture coordinates are kept as text).
bool offKeyword(std::string_view k, const std::string& path, std::size_t lineNo, bool& uvs) {
  std::string_view rest = k;
  uvs = rest.substr(0, 2) == "ST";
  if (uvs) rest.remove_prefix(2);
  if (rest.substr(0, 1) == "C") rest.remove_prefix(1), uvs = false;
  const bool normals = rest.substr(0, 1) == "N";
  if (normals) rest.remove_prefix(1);
  if (rest != "OFF")
    throw ParseError(path, lineNo,
                     "expected 'OFF' (or NOFF, COFF, STOFF...), got " + quoted(k) +
                         (rest == "4OFF" || rest == "nOFF" ? ": only 3D OFF files are read" : ""));
  return normals;
}

}  // namespace

void readOffMesh(UserMesh& m, UserMeshFile& f) {
  const std::string& path = m.path;
  const std::size_t start = f.bytes.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  addCopy(f, 0, start);
  LineWalker walker(f.bytes, path, start);
  TextLine t;
  std::vector<std::string_view> tok;
  if (!nextContent(walker, f, t, tok)) throw io::InputError(path + ": is empty; no OFF header");
  bool uvs = false;
  const bool normals = offKeyword(tok[0], path, t.number, uvs);
  if (tok.size() > 1 && tok[1] == "BINARY")
    throw ParseError(path, t.number, "binary OFF is not supported; write it as text OFF");
  addCopy(f, t.begin, t.next);
  std::vector<std::string_view> counts(tok.begin() + 1, tok.end());
  if (counts.empty()) {
    if (!nextContent(walker, f, t, tok))
      throw io::InputError(path + ": the OFF ends before its vertex and face counts");
    counts = tok;
    addCopy(f, t.begin, t.next);
  }
  long nv = -1, nf = -1, ne = 0;
  if (counts.size() < 2 || counts.size() > 3 || !parseInteger(counts[0], nv) ||
      !parseInteger(counts[1], nf) || (counts.size() == 3 && !parseInteger(counts[2], ne)) ||
      nv < 0 || nf < 0)
    throw ParseError(path, t.number, "expected the counts 'VERTICES FACES [EDGES]'");
  const std::size_t size = f.bytes.size();
  if (std::uint64_t(nv) > size / 2 || std::uint64_t(nf) > size / 2 ||
      nv > std::numeric_limits<int>::max())
    throw ParseError(path, t.number,
                     "the OFF announces " + std::to_string(nv) + " vertices and " +
                         std::to_string(nf) + " faces, more than a file of " +
                         std::to_string(size) + " bytes holds");
  const int need = (normals ? 6 : 3) + (uvs ? 2 : 0);
  m.positions.resize(std::size_t(nv));
  if (normals) m.normals.resize(std::size_t(nv));
  if (uvs) m.uvs.resize(std::size_t(nv));
  for (long v = 0; v < nv; ++v) {
    if (!nextContent(walker, f, t, tok))
      throw io::InputError(path + ": the OFF ends after vertex " + std::to_string(v) + " of " +
                           std::to_string(nv));
    if (tok.size() < std::size_t(need))
      throw ParseError(path, t.number,
                       "vertex " + std::to_string(v) + " has " + std::to_string(tok.size()) +
                           " numbers; expected " + (normals ? "x y z nx ny nz" : "x y z") +
                           (uvs ? " s t" : ""));
    for (int k = 0; k < need; ++k) {
      double x = 0;
      if (!parseNumber(tok[k], x))
        throw ParseError(path, t.number,
                         "vertex " + std::to_string(v) + " has " +
                             (k < 3                 ? "coordinate "
                              : k < 3 + 3 * normals ? "normal "
                                                    : "texture coordinate ") +
                             quoted(tok[k]) + ", not a finite number");
      if (k < 3)
        m.positions[v][k] = x;
      else if (k < 3 + 3 * normals)
        m.normals[v][k - 3] = x;
      else
        m.uvs[v][k - 3 - 3 * normals] = x;
    }
    f.pieces.push_back({t.begin, t.end, std::uint32_t(v), FilePiece::Vertex});
    addCopy(f, t.end, t.next);
  }
  for (long i = 0; i < nf; ++i) {
    if (!nextContent(walker, f, t, tok))
      throw io::InputError(path + ": the OFF ends after face " + std::to_string(i) + " of " +
                           std::to_string(nf));
    long n = 0;
    if (!parseInteger(tok[0], n) || n < 3 || std::size_t(n) > tok.size() - 1)
      throw ParseError(path, t.number,
                       "face " + std::to_string(i) + ": expected 'N i1 .. iN' with N >= 3, got " +
                           quoted(std::string_view(f.bytes.data() + t.begin, t.end - t.begin)));
    for (long k = 1; k <= n; ++k) {
      long index = -1;
      if (!parseInteger(tok[k], index) || index < 0 || index >= nv)
        throw ParseError(path, t.number,
                         "face " + std::to_string(i) + " corner " + std::to_string(k - 1) +
                             " refers to vertex " + quoted(tok[k]) + ", not one of the " +
                             std::to_string(nv) + " vertices 0 to " + std::to_string(nv - 1));
      m.faceVertices.push_back(int(index));
    }
    m.faceOffsets.push_back(m.faceVertices.size());
    addCopy(f, t.begin, t.next);
  }
  addCopy(f, walker.at(), f.bytes.size());
  f.position = {FileSlot{0}, FileSlot{1}, FileSlot{2}};
  f.normal = {FileSlot{3}, FileSlot{4}, FileSlot{5}};
  f.normalsInVertexLine = normals;
  m.normalVertex.resize(m.normals.size());
  for (std::size_t v = 0; v < m.normals.size(); ++v)
    m.normalVertex[v] = int(v);
  perVertexCorners(m);
}

}  // namespace skelmorph::skin
