// Wavefront OBJ as a template (user_mesh.h): every line kept, `v` and `vn` lines rewritten
// when their values change; an object picked by its `o` name, its elements renumbered; a `vn`
// shared by the corners of several vertices split into one a vertex.
#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <unordered_map>

#include "skelmorph/io/error.h"
#include "skelmorph/morph/error.h"
#include "user_mesh_file.h"

namespace skelmorph::skin {
namespace {

using morph::ParseError;

enum class LineKind : std::uint8_t { Other, Blank, V, Vt, Vn, Element, Object, Mtllib, State };

struct ObjLine {
  TextLine text;
  std::uint32_t section = 0;
  std::uint32_t index = 0;  // V, Vt, Vn: which one; Element: into ObjFile::elements
  LineKind kind = LineKind::Other;
};

// A corner of an f, l or p element: 0-based indices, -1 where the corner has none.
struct Corner {
  int v = -1, vt = -1, vn = -1;
};

struct Element {
  std::size_t first = 0, count = 0;  // into ObjFile::corners
  char tag = 'f';
  bool relative = false;    // a negative index: relative to the lines before it
  bool relativeVn = false;  // a negative normal index
};

// One `o` object: sections[0] is what comes before any `o`.
struct Section {
  std::string name;
  std::size_t line = 0;  // of its `o`; 0 for the lines before the first
  std::size_t elements = 0, vertices = 0;
  std::size_t unsupported = 0;  // the line of its first free-form statement
  std::string unsupportedTag;
};

struct ObjFile {
  std::vector<ObjLine> lines;
  std::vector<Section> sections{Section{}};
  std::vector<Vec3> v, vn;
  std::vector<std::array<double, 2>> vt;
  std::vector<std::uint32_t> vSection, vtSection, vnSection;
  std::vector<std::size_t> vnLine;  // each vn's line, into `lines`
  std::vector<Element> elements;
  std::vector<Corner> corners;
};

bool freeForm(std::string_view tag) {
  for (const char* t : {"cstype", "deg", "curv", "curv2", "surf", "parm", "trim", "hole", "scrv",
                        "sp", "end", "bmat", "step", "con"})
    if (tag == t) return true;
  return false;
}

// One index of a corner: 1-based, or negative relative to the `count` defined so far.
int resolve(std::string_view part, std::size_t count, const char* what, std::string_view corner,
            const std::string& path, std::size_t lineNo, bool& relative) {
  long index = 0;
  if (part.empty() || !parseInteger(part, index) || index == 0)
    throw ParseError(path, lineNo,
                     std::string("bad ") + what + " index in the corner " + quoted(corner) +
                         " (expected v, v/vt, v//vn or v/vt/vn with indices from 1, or "
                         "negative from the last)");
  const long n = static_cast<long>(count);
  const long r = index > 0 ? index - 1 : n + index;
  relative = relative || index < 0;
  if (r < 0 || r >= n)
    throw ParseError(path, lineNo,
                     std::string(what) + " index " + std::to_string(index) + " in " +
                         quoted(corner) + " refers to no " + what + " defined so far (" +
                         std::to_string(n) + " defined)");
  return static_cast<int>(r);
}

void readElement(ObjFile& o, const std::vector<std::string_view>& tok, std::size_t vt,
                 const std::string& path, std::size_t lineNo) {
  const char tag = tok[0][0];
  const std::size_t least = tag == 'f' ? 3 : tag == 'l' ? 2 : 1;
  if (tok.size() - 1 < least)
    throw ParseError(path, lineNo,
                     std::string("an '") + tag + "' element needs at least " +
                         std::to_string(least) + " corners, got " + std::to_string(tok.size() - 1));
  Element e;
  e.tag = tag;
  e.first = o.corners.size();
  e.count = tok.size() - 1;
  for (std::size_t k = 1; k < tok.size(); ++k) {
    const std::string_view c = tok[k];
    const std::size_t s1 = c.find('/');
    const std::size_t s2 = s1 == std::string_view::npos ? s1 : c.find('/', s1 + 1);
    if (s2 != std::string_view::npos && c.find('/', s2 + 1) != std::string_view::npos)
      throw ParseError(path, lineNo, "the corner " + quoted(c) + " has more than three indices");
    Corner x;
    x.v = resolve(c.substr(0, s1), o.v.size(), "vertex", c, path, lineNo, e.relative);
    if (s1 != std::string_view::npos) {
      const std::string_view t = c.substr(s1 + 1, s2 == std::string_view::npos ? s2 : s2 - s1 - 1);
      if (!t.empty() || s2 == std::string_view::npos)
        x.vt = resolve(t, vt, "texture coordinate", c, path, lineNo, e.relative);
      if (s2 != std::string_view::npos)
        x.vn = resolve(c.substr(s2 + 1), o.vn.size(), "normal", c, path, lineNo, e.relativeVn);
    }
    o.corners.push_back(x);
  }
  e.relative = e.relative || e.relativeVn;
  o.elements.push_back(e);
}

Vec3 readPoint(const std::vector<std::string_view>& tok, const char* what, std::size_t number,
               const std::string& path, std::size_t lineNo) {
  if (tok.size() < 4)
    throw ParseError(path, lineNo,
                     std::string("expected '") + std::string(tok[0]) + " x y z', got " +
                         std::to_string(tok.size() - 1) + " numbers");
  Vec3 p;
  for (int k = 0; k < 3; ++k)
    if (!parseNumber(tok[1 + k], p[k]))
      throw ParseError(path, lineNo,
                       std::string(what) + " " + std::to_string(number) + " has coordinate " +
                           quoted(tok[1 + k]) + ", not a finite number");
  return p;
}

// A `vt u [v [w]]` line's u and v (v 0 when missing; w dropped).
std::array<double, 2> readUv(const std::vector<std::string_view>& tok, std::size_t number,
                             const std::string& path, std::size_t lineNo) {
  if (tok.size() < 2) throw ParseError(path, lineNo, "expected 'vt u [v [w]]', got no number");
  std::array<double, 2> uv{0, 0};
  for (std::size_t k = 0; k < 2 && k + 1 < tok.size(); ++k)
    if (!parseNumber(tok[1 + k], uv[k]))
      throw ParseError(path, lineNo,
                       "texture coordinate " + std::to_string(number) + " has " +
                           quoted(tok[1 + k]) + ", not a finite number");
  return uv;
}

// Reads every line: the vertices, normals and elements of the whole file, by section.
void parse(ObjFile& o, const std::string& bytes, const std::string& path) {
  const std::size_t start = bytes.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;  // UTF-8 BOM
  LineWalker walker(bytes, path, start);
  TextLine t;
  std::size_t vt = 0;
  while (walker.next(t)) {
    ObjLine line{t, static_cast<std::uint32_t>(o.sections.size() - 1), 0, LineKind::Other};
    const std::string_view content(bytes.data() + t.begin, t.end - t.begin);
    const std::vector<std::string_view> tok = lineTokens(content);
    Section& section = o.sections.back();
    if (tok.empty()) {
      line.kind = LineKind::Blank;
    } else if (tok.back().back() == '\\') {
      throw ParseError(path, t.number, "line continuations ('\\') are not supported");
    } else if (tok[0] == "v") {
      if (o.v.size() >= static_cast<std::size_t>(std::numeric_limits<int>::max()))
        throw ParseError(path, t.number, "more vertices than a 32-bit index holds");
      o.v.push_back(readPoint(tok, "vertex", o.v.size() + 1, path, t.number));
      o.vSection.push_back(line.section);
      line.kind = LineKind::V, line.index = std::uint32_t(o.v.size() - 1);
      ++section.vertices;
    } else if (tok[0] == "vn") {
      o.vn.push_back(readPoint(tok, "normal", o.vn.size() + 1, path, t.number));
      o.vnSection.push_back(line.section);
      o.vnLine.push_back(o.lines.size());
      line.kind = LineKind::Vn, line.index = std::uint32_t(o.vn.size() - 1);
    } else if (tok[0] == "vt") {
      o.vt.push_back(readUv(tok, o.vt.size() + 1, path, t.number));
      o.vtSection.push_back(line.section);
      line.kind = LineKind::Vt, line.index = std::uint32_t(vt++);
    } else if (tok[0] == "f" || tok[0] == "l" || tok[0] == "p") {
      readElement(o, tok, vt, path, t.number);
      line.kind = LineKind::Element, line.index = std::uint32_t(o.elements.size() - 1);
      ++section.elements;
    } else if (tok[0] == "o") {
      Section s;
      for (std::size_t k = 1; k < tok.size(); ++k)
        s.name += (k > 1 ? " " : "") + std::string(tok[k]);
      s.line = t.number;
      o.sections.push_back(std::move(s));
      line.kind = LineKind::Object, line.section = std::uint32_t(o.sections.size() - 1);
    } else if (tok[0] == "mtllib") {
      line.kind = LineKind::Mtllib;
    } else if (tok[0] == "usemtl" || tok[0] == "s" || tok[0] == "g") {
      line.kind = LineKind::State;
    } else if (freeForm(tok[0]) && section.unsupported == 0) {
      section.unsupported = t.number, section.unsupportedTag = std::string(tok[0]);
    }
    o.lines.push_back(line);
  }
}

std::string objectList(const std::vector<Section>& sections) {
  std::string list;
  for (const Section& s : sections)
    if (s.line > 0 || s.elements + s.vertices > 0)
      list += (list.empty() ? "'" : ", '") + s.name + (s.name.empty() ? "' (unnamed)" : "'");
  return list;
}

// The section `object` names, as the curve readers pick (curve_io.h): "" the unnamed one.
std::uint32_t pickSection(const ObjFile& o, const std::string& object, const std::string& path) {
  const std::vector<Section>& s = o.sections;
  for (std::size_t i = 1; i < s.size(); ++i)
    for (std::size_t j = 1; j < i; ++j)
      if (s[i].name == s[j].name && !s[i].name.empty())
        throw ParseError(path, s[i].line,
                         "two objects named '" + s[i].name + "' (lines " +
                             std::to_string(s[j].line) + " and " + std::to_string(s[i].line) + ")");
  std::int64_t found = -1;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i].name != object) continue;
    if (object.empty() && s[i].elements == 0 && s.size() > 1) continue;  // unnamed: with faces
    if (found >= 0)
      throw ParseError(
          path, s[i].line,
          (s[found].line == 0
               ? "the lines before the first 'o' (line " + std::to_string(s[1].line) + ")"
               : "the unnamed 'o' of line " + std::to_string(s[found].line)) +
              " and this unnamed 'o' both hold faces; name the objects");
    found = std::int64_t(i);
  }
  if (found < 0 && object.empty())
    throw io::InputError(path +
                         ": has no unnamed object with faces: the lines before its first "
                         "'o' (line " +
                         std::to_string(s[1].line) + ") hold none; objects: " + objectList(s));
  if (found < 0)
    throw io::InputError(path + ": has no object '" + object + "' (objects: " + objectList(s) +
                         ")");
  if (s[found].elements + s[found].vertices == 0)
    throw ParseError(path, s[found].line, "object '" + object + "' holds no vertex and no face");
  return std::uint32_t(found);
}

// New 0-based numbers of the kept ones (-1: dropped), counting in file order.
std::vector<int> renumber(const std::vector<char>& keep) {
  std::vector<int> out(keep.size(), -1);
  int next = 0;
  for (std::size_t i = 0; i < keep.size(); ++i)
    if (keep[i]) out[i] = next++;
  return out;
}

struct Kept {
  std::vector<char> section, v, vt, vn;
  std::vector<int> newV, newVt;
};

Kept keptParts(const ObjFile& o, std::optional<std::uint32_t> picked) {
  Kept k;
  k.section.assign(o.sections.size(), !picked);
  if (picked) k.section[*picked] = 1;
  auto mark = [&](std::vector<char>& keep, const std::vector<std::uint32_t>& section) {
    keep.resize(section.size());
    for (std::size_t i = 0; i < section.size(); ++i)
      keep[i] = k.section[section[i]];
  };
  mark(k.v, o.vSection);
  mark(k.vt, o.vtSection);
  mark(k.vn, o.vnSection);
  for (const ObjLine& line : o.lines)
    if (line.kind == LineKind::Element && k.section[line.section]) {
      const Element& e = o.elements[line.index];
      for (std::size_t c = e.first; c < e.first + e.count; ++c) {
        const Corner& x = o.corners[c];
        k.v[x.v] = 1;
        if (x.vt >= 0) k.vt[x.vt] = 1;
        if (x.vn >= 0) k.vn[x.vn] = 1;
      }
    }
  k.newV = renumber(k.v), k.newVt = renumber(k.vt);
  return k;
}

// The normals as written: each kept `vn` in file order, each followed by the copies it gains
// for the vertices of its corners but the first (one a vertex; user_mesh.h).
struct Normals {
  std::vector<int> vertex;  // each vn read: the (new) vertex of its first corner, -1 none
  // The copies, in the order of their first corners: the vn copied, the vertex it belongs to,
  // the kept vn line it is written after (the last one before its first corner).
  std::vector<std::uint32_t> source, after;
  std::vector<int> copyVertex;
  std::vector<int> number;  // its number in the file written: vn j at j, copy c at vn.size() + c
  std::vector<int> corner;  // each corner's normal in the file written, -1 none
};

Normals splitNormals(const ObjFile& o, const Kept& k) {
  Normals s;
  const std::size_t nvn = o.vn.size();
  s.vertex.assign(nvn, -1);
  s.corner.assign(o.corners.size(), -1);
  std::unordered_map<std::uint64_t, int> copies;  // (vn, vertex) -> its normal, not the first
  std::uint32_t lastVn = 0;
  for (const ObjLine& line : o.lines) {
    if (line.kind == LineKind::Vn && k.vn[line.index]) lastVn = line.index;
    if (line.kind != LineKind::Element || !k.section[line.section]) continue;
    const Element& e = o.elements[line.index];
    for (std::size_t c = e.first; c < e.first + e.count; ++c) {
      const Corner& x = o.corners[c];
      if (x.vn < 0) continue;
      const int v = k.newV[x.v];
      int& first = s.vertex[x.vn];
      if (first < 0 || first == v) {
        first = v, s.corner[c] = x.vn;
        continue;
      }
      const std::uint64_t key = (std::uint64_t(x.vn) << 32) | std::uint32_t(v);
      const auto [at, made] = copies.emplace(key, int(nvn + s.source.size()));
      if (made) {  // the vn lines before this element include x.vn's: lastVn >= x.vn
        s.source.push_back(std::uint32_t(x.vn)), s.copyVertex.push_back(v);
        s.after.push_back(lastVn);
      }
      s.corner[c] = at->second;
    }
  }
  // Numbered in the order written: `after` grows with the file, as the copies were made.
  s.number.assign(nvn + s.source.size(), -1);
  int next = 0;
  std::size_t c = 0;
  for (std::size_t j = 0; j < nvn; ++j) {
    if (!k.vn[j]) continue;
    s.number[j] = next++;
    for (; c < s.source.size() && s.after[c] == j; ++c)
      s.number[nvn + c] = next++;
  }
  for (int& x : s.corner)
    if (x >= 0) x = s.number[x];
  return s;
}

// An element's line with its corners renumbered (positive indices), or "" when the numbers
// it has are the new ones. `moved`: lines were dropped before it (an object picked: its
// relative indices are wrong); `movedVn`: vn lines were added before it.
std::string renumbered(const ObjFile& o, const Element& e, const Kept& k, const Normals& n,
                       std::string_view line, bool moved, bool movedVn) {
  bool same = !(e.relative && moved) && !(e.relativeVn && movedVn);
  for (std::size_t c = e.first; same && c < e.first + e.count; ++c) {
    const Corner& x = o.corners[c];
    same = k.newV[x.v] == x.v && (x.vt < 0 || k.newVt[x.vt] == x.vt) && n.corner[c] == x.vn;
  }
  if (same) return {};
  std::string out(1, e.tag);
  for (std::size_t c = e.first; c < e.first + e.count; ++c) {
    const Corner& x = o.corners[c];
    out += " " + std::to_string(k.newV[x.v] + 1);
    if (x.vt >= 0 || x.vn >= 0) out += "/";
    if (x.vt >= 0) out += std::to_string(k.newVt[x.vt] + 1);
    if (x.vn >= 0) out += "/" + std::to_string(n.corner[c] + 1);
  }
  const std::size_t hash = line.find('#');
  if (hash != std::string_view::npos) out += " " + std::string(line.substr(hash));
  return out;
}

// Lines outside the picked object that stay: mtllib, and the comments and blank lines
// before the first `o`.
bool keptOutside(const ObjLine& line, const std::string& bytes) {
  if (line.kind == LineKind::Mtllib) return true;
  if (line.section != 0) return false;
  const std::string_view c(bytes.data() + line.text.begin, line.text.end - line.text.begin);
  return line.kind == LineKind::Blank || lineTokens(c).empty();
}

// A kept vn line's piece, then those of its copies: its source's text as read (without its
// comment), then this line's end (so CRLF stays CRLF). Returns the count of copies written.
std::size_t normalPieces(const ObjFile& o, const Normals& n, const ObjLine& line,
                         std::size_t copies, UserMeshFile& f) {
  const TextLine& t = line.text;
  f.pieces.push_back({t.begin, t.end, std::uint32_t(n.number[line.index]), FilePiece::Normal});
  addCopy(f, t.end, t.next);
  for (; copies < n.source.size() && n.after[copies] == line.index; ++copies) {
    const TextLine& source = o.lines[o.vnLine[n.source[copies]]].text;
    std::string_view text =
        withoutComment({f.bytes.data() + source.begin, source.end - source.begin});
    while (isBlank(text.back()))  // "vn" and its numbers are there
      text.remove_suffix(1);
    const int number = n.number[o.vn.size() + copies];
    f.pieces.push_back(
        {source.begin, source.begin + text.size(), std::uint32_t(number), FilePiece::Normal});
    f.pieces.push_back({t.end, t.next, 0, FilePiece::Copy});
  }
  return copies;
}

void buildPieces(const ObjFile& o, const Kept& k, const Normals& n,
                 std::optional<std::uint32_t> picked, UserMeshFile& f) {
  std::string carried;  // the last usemtl, s and g of the lines dropped before the object
  std::string lastState[3];
  std::size_t copies = 0;  // the vn lines added so far
  for (const ObjLine& line : o.lines) {
    const TextLine& t = line.text;
    const std::string_view content(f.bytes.data() + t.begin, t.end - t.begin);
    const bool in = k.section[line.section];
    if (line.kind == LineKind::V) {
      if (!k.v[line.index]) continue;
      f.pieces.push_back({t.begin, t.end, std::uint32_t(k.newV[line.index]), FilePiece::Vertex});
      addCopy(f, t.end, t.next);
    } else if (line.kind == LineKind::Vn) {
      if (k.vn[line.index]) copies = normalPieces(o, n, line, copies, f);
    } else if (line.kind == LineKind::Vt) {
      if (k.vt[line.index]) addCopy(f, t.begin, t.next);
    } else if (line.kind == LineKind::Element) {
      if (!in) continue;
      // The whole file without copies: every index, relative ones too, is still right.
      const std::string text =
          renumbered(o, o.elements[line.index], k, n, content, picked.has_value(), copies > 0);
      if (text.empty()) {
        addCopy(f, t.begin, t.next);
      } else {
        f.texts.push_back(text);
        f.pieces.push_back({0, 0, std::uint32_t(f.texts.size() - 1), FilePiece::Text});
        addCopy(f, t.end, t.next);
      }
    } else if (in || keptOutside(line, f.bytes)) {
      addCopy(f, t.begin, t.next);
      if (picked && line.kind == LineKind::Object && !carried.empty()) {
        f.texts.push_back(carried);
        f.pieces.push_back({0, 0, std::uint32_t(f.texts.size() - 1), FilePiece::Text});
      }
    } else if (line.kind == LineKind::State) {
      const std::string_view tag = lineTokens(content)[0];
      const int which = tag == "usemtl" ? 0 : tag == "s" ? 1 : 2;
      lastState[which] = std::string(content) + "\n";
      carried = lastState[0] + lastState[1] + lastState[2];
    }
  }
}

void fillMesh(const ObjFile& o, const Kept& k, const Normals& n, UserMesh& m) {
  for (std::size_t i = 0; i < o.v.size(); ++i)
    if (k.v[i]) m.positions.push_back(o.v[i]);
  std::size_t count = 0;
  for (std::size_t i = 0; i < o.vn.size(); ++i)
    count += k.vn[i] ? 1 : 0;
  count += n.source.size();
  m.normals.resize(count);
  m.normalVertex.assign(count, -1);
  for (std::size_t i = 0; i < o.vn.size(); ++i)
    if (k.vn[i]) m.normals[n.number[i]] = o.vn[i], m.normalVertex[n.number[i]] = n.vertex[i];
  for (std::size_t c = 0; c < n.source.size(); ++c) {
    const int at = n.number[o.vn.size() + c];
    m.normals[at] = o.vn[n.source[c]], m.normalVertex[at] = n.copyVertex[c];
  }
  for (std::size_t i = 0; i < o.vt.size(); ++i)
    if (k.vt[i]) m.uvs.push_back(o.vt[i]);
  for (const ObjLine& line : o.lines) {
    if (line.kind != LineKind::Element || !k.section[line.section]) continue;
    const Element& e = o.elements[line.index];
    if (e.tag != 'f') continue;
    for (std::size_t c = e.first; c < e.first + e.count; ++c) {
      const Corner& x = o.corners[c];
      m.faceVertices.push_back(k.newV[x.v]);
      m.cornerUvs.push_back(x.vt < 0 ? -1 : k.newVt[x.vt]);
      m.cornerNormals.push_back(n.corner[c]);
    }
    m.faceOffsets.push_back(m.faceVertices.size());
  }
  if (m.uvs.empty()) m.cornerUvs.clear();
  if (m.normals.empty()) m.cornerNormals.clear();
}

}  // namespace

void readObjMesh(UserMesh& m, UserMeshFile& f, const std::optional<std::string>& object) {
  ObjFile o;
  parse(o, f.bytes, m.path);
  std::optional<std::uint32_t> picked;
  if (object && (o.sections.size() > 1 || !object->empty()))
    picked = pickSection(o, *object, m.path);
  for (std::size_t s = 0; s < o.sections.size(); ++s)
    if ((!picked || s == *picked) && o.sections[s].unsupported)
      throw ParseError(m.path, o.sections[s].unsupported,
                       "free-form geometry ('" + o.sections[s].unsupportedTag +
                           "') is not supported in a mesh; convert it to polygons");
  const Kept k = keptParts(o, picked);
  const Normals n = splitNormals(o, k);
  if (o.lines.empty() || o.lines.front().text.begin > 0)
    addCopy(f, 0, std::min<std::size_t>(3, f.bytes.size()));
  buildPieces(o, k, n, picked, f);
  fillMesh(o, k, n, m);
  f.position = {FileSlot{1}, FileSlot{2}, FileSlot{3}};
  f.normal = {FileSlot{1}, FileSlot{2}, FileSlot{3}};
}

}  // namespace skelmorph::skin
