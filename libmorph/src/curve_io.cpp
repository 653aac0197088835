#include "skelmorph/morph/curve_io.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string_view>
#include <unordered_map>

#include "skelmorph/io/atomic_file.h"
#include "skelmorph/io/format.h"
#include "skelmorph/io/input.h"
#include "skelmorph/io/text.h"
#include "skelmorph/morph/error.h"

namespace skelmorph::morph {
namespace {

std::vector<std::string_view> tokens(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t'))
      ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t')
      ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

bool parseDouble(std::string_view token, double& value) {
  const char* end = token.data() + token.size();
  // from_chars takes no '+'; one is allowed, not before another sign ("+-1" is not a number)
  if (!token.empty() && token.front() == '+') {
    token.remove_prefix(1);
    if (!token.empty() && (token.front() == '-' || token.front() == '+')) return false;
  }
  const auto result = std::from_chars(token.data(), end, value);
  return result.ec == std::errc() && result.ptr == end;
}

bool parseLong(std::string_view token, long& value) {
  const char* end = token.data() + token.size();
  const auto result = std::from_chars(token.data(), end, value);
  return result.ec == std::errc() && result.ptr == end;
}

// A line without its comment, carriage return and surrounding blanks.
std::string_view content(const std::string& raw) {
  std::string_view line(raw);
  const std::size_t hash = line.find('#');
  if (hash != std::string_view::npos) line = line.substr(0, hash);
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t'))
    line.remove_suffix(1);
  return line;
}

using io::quoted;

Vec3 parsePoint(const std::vector<std::string_view>& tok, std::size_t first,
                const std::string& name, std::size_t lineNo, std::string_view line) {
  Vec3 p;
  for (int k = 0; k < 3; ++k) {
    if (!parseDouble(tok[first + k], p[k]))
      throw ParseError(name, lineNo,
                       "expected a number, got " + quoted(tok[first + k]) + " in " + quoted(line));
    if (!std::isfinite(p[k]))
      throw ParseError(name, lineNo, "coordinate " + quoted(tok[first + k]) + " is not finite");
  }
  return p;
}

void requireTwoPoints(const std::vector<Vec3>& points, const std::string& name) {
  if (points.size() < 2)
    throw InvalidCurve(name + ": has " + std::to_string(points.size()) +
                       " point(s); a curve needs at least 2");
}

// The longest line read: an 'l' element joining kMaxCurvePoints vertices fits easily.
constexpr std::size_t kMaxLineBytes = std::size_t(1) << 28;

// std::getline with a bound, so that a file without line breaks cannot take all memory.
bool readLine(std::istream& in, std::string& line, const std::string& name, std::size_t lineNo) {
  line.clear();
  std::streambuf* buf = in.rdbuf();
  for (;;) {
    const int c = buf->sbumpc();
    if (c == std::char_traits<char>::eof()) {
      in.setstate(std::ios::eofbit);
      return !line.empty();
    }
    if (c == '\n') return true;
    line.push_back(static_cast<char>(c));
    if (line.size() > kMaxLineBytes)
      throw ParseError(name, lineNo,
                       "line is longer than " + std::to_string(kMaxLineBytes >> 20) +
                           " MiB; is this a curve file?");
  }
}

void requireRoomForPoint(std::size_t count, const std::string& name, std::size_t lineNo) {
  if (count >= static_cast<std::size_t>(kMaxCurvePoints))
    throw ParseError(name, lineNo,
                     "more than " + std::to_string(kMaxCurvePoints) +
                         " points; the largest curve accepted has " +
                         std::to_string(kMaxCurvePoints));
}

// Calls f(lineNo, line, tokens) for every line that has content after comments are cut.
template <class F>
void forEachContentLine(std::istream& in, const std::string& name, F&& f) {
  std::string raw;
  std::size_t lineNo = 0;
  while (readLine(in, raw, name, lineNo + 1)) {
    ++lineNo;
    if (lineNo == 1 && raw.compare(0, 3, "\xEF\xBB\xBF") == 0) raw.erase(0, 3);  // UTF-8 BOM
    const std::string_view line = content(raw);
    const std::vector<std::string_view> tok = tokens(line);
    if (!tok.empty()) f(lineNo, line, tok);
  }
  if (in.bad()) throw io::InputError(name + ": read error");
}

}  // namespace

bool snapClosure(std::vector<Vec3>& points) {
  if (points.size() < 4 || points.front() == points.back()) return false;
  Vec3 lo = points.front(), hi = points.front();
  for (const Vec3& p : points)
    lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double size = (hi - lo).norm();
  if (!std::isfinite(size) ||
      !((points.back() - points.front()).norm() <= kClosureTolerance * size))
    return false;
  points.back() = points.front();
  return true;
}

std::vector<Vec3> readXyz(std::istream& in, const std::string& name) {
  std::vector<Vec3> points;
  forEachContentLine(in, name, [&](std::size_t lineNo, std::string_view line, const auto& tok) {
    if (tok.size() != 3)
      throw ParseError(name, lineNo, "expected three numbers 'x y z', got " + quoted(line));
    requireRoomForPoint(points.size(), name, lineNo);
    points.push_back(parsePoint(tok, 0, name, lineNo, line));
  });
  requireTwoPoints(points, name);
  snapClosure(points);
  return points;
}

namespace {

// Parameter values a free-form curve is evaluated at, per non-empty knot span (B-spline) or
// per segment (Bezier), span ends included (docs/scene-format.md, "Curves from DCC tools").
constexpr int kSamplesPerSpan = 16;

// Homogeneous control point (w x, w y, w z, w).
using Vec4 = Eigen::Vector4d;

// One free-form curve of an OBJ file: 'cstype', 'deg', 'curv', 'parm u', 'end'.
struct FreeForm {
  bool bezier = false, rational = false;
  int degree = -1;
  double u0 = 0, u1 = 1;
  std::vector<long> controls;          // 0-based vertex indices
  std::vector<double> knots;           // 'parm u'
  std::vector<std::size_t> knotLines;  // the 'parm' line of each knot
  std::size_t line = 0;                // of 'curv'
};

// The point of a B-spline at u by de Boor's algorithm (knots U, degree p, span k with
// U[k] <= u < U[k+1]), in homogeneous coordinates.
Vec4 deBoor(const std::vector<Vec4>& P, const std::vector<double>& U, int p, std::size_t k,
            double u) {
  std::vector<Vec4> d(std::size_t(p) + 1);
  for (int j = 0; j <= p; ++j)
    d[j] = P[k - p + j];
  for (int r = 1; r <= p; ++r)
    for (int j = p; j >= r; --j) {
      const std::size_t i = k - p + j;
      const double den = U[i + p - r + 1] - U[i];
      const double a = den > 0 ? (u - U[i]) / den : 0.0;
      d[j] = (1 - a) * d[j - 1] + a * d[j];
    }
  return d[p];
}

std::vector<Vec3> evaluateFreeForm(const FreeForm& c, const std::vector<Vec3>& vertices,
                                   const std::vector<double>& weights, const std::string& name) {
  const int p = c.degree;
  const std::size_t n = c.controls.size();
  std::vector<Vec4> P(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double w = c.rational ? weights[c.controls[i]] : 1.0;
    if (!(w > 0) || !std::isfinite(w))
      throw ParseError(name, c.line,
                       "control point " + std::to_string(c.controls[i] + 1) + " has weight " +
                           io::number(w) + "; expected > 0");
    P[i] << w * vertices[c.controls[i]], w;
  }
  std::vector<Vec3> out;
  auto emit = [&](const Vec4& q) {
    const Vec3 x = q.head<3>() / q[3];
    if (out.empty() || (x - out.back()).norm() > 0) out.push_back(x);
  };
  if (c.bezier) {
    if (p < 1 || n < std::size_t(p) + 1 || (n - 1) % std::size_t(p) != 0)
      throw ParseError(name, c.line,
                       "a Bezier curve of degree " + std::to_string(p) + " needs " + "1 + k * " +
                           std::to_string(p) + " control points, got " + std::to_string(n));
    for (std::size_t s = 0; s + 1 < n; s += std::size_t(p))
      for (int k = s == 0 ? 0 : 1; k <= kSamplesPerSpan; ++k) {
        const double t = double(k) / kSamplesPerSpan;
        std::vector<Vec4> d(P.begin() + long(s), P.begin() + long(s) + p + 1);
        for (int r = 1; r <= p; ++r)  // de Casteljau
          for (int j = 0; j + r <= p; ++j)
            d[j] = (1 - t) * d[j] + t * d[j + 1];
        emit(d[0]);
      }
    return out;
  }
  const std::vector<double>& U = c.knots;
  if (p < 1 || n < std::size_t(p) + 1)
    throw ParseError(name, c.line,
                     "a B-spline of degree " + std::to_string(p) + " needs at least " +
                         std::to_string(p + 1) + " control points, got " + std::to_string(n));
  if (U.size() != n + std::size_t(p) + 1)
    throw ParseError(name, c.line,
                     "a B-spline of degree " + std::to_string(p) + " with " + std::to_string(n) +
                         " control points needs " + std::to_string(n + p + 1) +
                         " knots in 'parm u', got " + std::to_string(U.size()));
  for (std::size_t i = 1; i < U.size(); ++i)
    if (U[i] < U[i - 1]) {
      int digits = 6;  // enough to tell the two apart
      while (digits < 17 && io::number(U[i], digits) == io::number(U[i - 1], digits))
        ++digits;
      throw ParseError(name, c.knotLines[i],
                       "the knots of 'parm u' decrease: knot " + std::to_string(i + 1) + " is " +
                           io::number(U[i], digits) + ", after " + io::number(U[i - 1], digits) +
                           " (the 'curv' of line " + std::to_string(c.line) + ")");
    }
  if (!(c.u0 < c.u1) || c.u0 < U[p] || c.u1 > U[n])
    throw ParseError(name, c.line,
                     "the parameter range of 'curv' (" + io::number(c.u0) + " to " +
                         io::number(c.u1) + ") must lie in [" + io::number(U[p]) + ", " +
                         io::number(U[n]) + "] and increase");
  // Every non-empty knot span that meets [u0, u1], sampled uniformly, its ends included.
  for (std::size_t k = std::size_t(p); k < n; ++k) {
    const double a = std::max(U[k], c.u0), b = std::min(U[k + 1], c.u1);
    if (!(b > a)) continue;
    for (int j = out.empty() ? 0 : 1; j <= kSamplesPerSpan; ++j)
      emit(deBoor(P, U, p, k, a + (b - a) * j / kSamplesPerSpan));
  }
  return out;
}

// What one 'o' object of an OBJ file holds.
struct ObjObject {
  std::string name;
  std::size_t line = 0;
  std::vector<std::vector<long>> lines;  // 0-based vertex indices of each 'l' element
  std::vector<std::size_t> lineNos;
  std::vector<std::vector<Vec3>> curves;  // free-form curves, evaluated
  std::vector<std::size_t> curveLines;
  bool faces = false;
  bool hasCurves() const { return !lines.empty() || !curves.empty(); }
};

// Chains 'l' elements (one long line or one per edge) into one path: open, or closed (every
// vertex on two edges, one loop), returned with its first point repeated at the end.
std::vector<Vec3> chainPolylines(const ObjObject& o, const std::vector<Vec3>& vertices,
                                 const std::string& name) {
  const auto& lines = o.lines;
  const auto& lineNos = o.lineNos;
  const std::size_t nv = vertices.size();
  std::vector<std::vector<long>> adjacent(nv);
  std::vector<std::size_t> adjacentLine(nv, 0);
  std::unordered_map<std::uint64_t, std::size_t> edgeLine;  // edge (min, max) -> its line
  for (std::size_t e = 0; e < lines.size(); ++e)
    for (std::size_t k = 0; k + 1 < lines[e].size(); ++k) {
      const long a = lines[e][k], b = lines[e][k + 1];
      if (a == b)
        throw ParseError(name, lineNos[e],
                         "the 'l' element joins vertex " + std::to_string(a + 1) +
                             " to itself (a zero-length edge)");
      const std::uint64_t key = std::uint64_t(std::min(a, b)) << 32 | std::uint64_t(std::max(a, b));
      if (const auto [it, fresh] = edgeLine.emplace(key, lineNos[e]); !fresh)
        throw ParseError(name, lineNos[e],
                         "the edge " + std::to_string(a + 1) + "-" + std::to_string(b + 1) +
                             " is given twice (first on line " + std::to_string(it->second) + ")");
      for (long v : {a, b}) {
        adjacent[v].push_back(v == a ? b : a);
        adjacentLine[v] = lineNos[e];
        if (adjacent[v].size() > 2)
          throw ParseError(name, lineNos[e],
                           "vertex " + std::to_string(v + 1) +
                               " joins more than two polyline edges; expected one "
                               "polyline, open or closed");
      }
    }
  long start = lines[0][0];
  bool closed = false;
  if (adjacent[start].size() == 2) {
    start = -1;
    for (std::size_t v = 0; v < nv && start < 0; ++v)
      if (adjacent[v].size() == 1) start = static_cast<long>(v);
    closed = start < 0;  // no free end: a loop (one, if it uses every edge; checked below)
    if (closed) start = lines[0][0];
  }
  std::vector<Vec3> points;
  std::vector<bool> used(nv, false);
  long prev = -1, cur = start;
  std::size_t edges = 0;
  for (const auto& element : lines)
    edges += element.size() - 1;
  while (cur >= 0) {
    if (used[cur]) {
      if (closed && cur == start) break;
      throw ParseError(name, adjacentLine[cur],
                       "the polyline revisits vertex " + std::to_string(cur + 1));
    }
    used[cur] = true;
    points.push_back(vertices[cur]);
    long next = -1;
    for (long v : adjacent[cur])
      if (v != prev) next = v;
    if (closed && prev < 0) next = adjacent[cur][0];  // a loop: on along the first edge given
    prev = cur;
    cur = next;
  }
  if (points.size() != (closed ? edges : edges + 1))
    throw ParseError(name, lineNos.back(),
                     "the 'l' lines " +
                         std::string(o.name.empty() ? "" : "of object '" + o.name + "' ") +
                         "do not form one connected polyline");
  if (closed) points.push_back(points.front());
  return points;
}

// A name picks one object (--object, object = "NAME"): two objects of one name are refused.
void requireNewName(const std::vector<ObjObject>& objects, const ObjObject& o,
                    const std::string& name) {
  for (const ObjObject& other : objects)
    if (other.line > 0 && other.name == o.name)
      throw ParseError(name, o.line,
                       "two objects named '" + o.name + "' (lines " + std::to_string(other.line) +
                           " and " + std::to_string(o.line) + ")");
}

std::string objectList(const std::vector<ObjObject>& objects) {
  std::string list;
  for (const ObjObject& o : objects)
    if (o.hasCurves())
      list += (list.empty() ? "'" : ", '") + o.name + (o.name.empty() ? "' (unnamed)" : "'");
  return list;
}

// The unnamed object (--object '', object = ""): the lines before the first 'o', or an 'o'
// without a name, whichever holds a curve. Null for a file without 'o' lines that holds no
// curve (its bare vertices are then the curve, as when no object is asked for).
const ObjObject* unnamedObject(const std::vector<ObjObject>& objects, const std::string& name) {
  const ObjObject* found = nullptr;
  for (const ObjObject& o : objects)
    if (o.name.empty() && o.hasCurves()) {
      if (found)
        throw ParseError(name, o.line,
                         "the lines before the first 'o' (line " + std::to_string(objects[1].line) +
                             ") and this unnamed 'o' both hold curves; name the objects");
      found = &o;
    }
  if (!found && objects.size() > 1) {
    const std::string list = objectList(objects);
    throw io::InputError(name +
                         ": has no unnamed object with a curve ('l' or 'curv'): the lines "
                         "before its first 'o' (line " +
                         std::to_string(objects[1].line) + ") hold none" +
                         (list.empty() ? "" : "; objects with curves: " + list));
  }
  return found;
}

// 'cstype [rat] bspline|bezier' or 'deg N' into the state the next 'curv' takes.
template <class Tokens>
void readCurveState(const Tokens& tok, std::string_view line, const std::string& name,
                    std::size_t lineNo, FreeForm& state) {
  if (tok[0] == "deg") {
    long d = 0;
    if (tok.size() < 2 || !parseLong(tok[1], d) || d < 1 || d > 32)
      throw ParseError(name, lineNo, "expected 'deg N' with N from 1 to 32, got " + quoted(line));
    state.degree = int(d);
    return;
  }
  std::size_t k = 1;
  state.rational = tok.size() > 2 && tok[1] == "rat";
  if (state.rational) ++k;
  if (tok.size() != k + 1 || (tok[k] != "bspline" && tok[k] != "bezier"))
    throw ParseError(name, lineNo,
                     "unsupported curve type " + quoted(line) +
                         "; expected 'cstype [rat] bspline' or 'cstype [rat] bezier'");
  state.bezier = tok[k] == "bezier";
}

// The curve of the object asked for (or of the only object with a curve; else the bare
// vertices), once the whole file is read.
std::vector<Vec3> pickObject(const std::vector<ObjObject>& objects, std::vector<Vec3>& vertices,
                             bool anyFaces, std::size_t lastLine, const std::string& name,
                             const std::optional<std::string>& object) {
  std::size_t withCurves = 0;
  for (const ObjObject& o : objects)
    withCurves += o.hasCurves();
  const ObjObject* chosen = nullptr;
  if (object && object->empty()) {
    chosen = unnamedObject(objects, name);
  } else if (object) {
    for (const ObjObject& o : objects)
      if (o.line > 0 && o.name == *object) chosen = &o;
    if (!chosen)
      throw io::InputError(
          name + ": has no object '" + *object + "'" +
          (withCurves ? " (objects with curves: " + objectList(objects) + ")" : ""));
    if (!chosen->hasCurves())
      throw ParseError(name, chosen->line,
                       "object '" + *object + "' holds no curve ('l' or 'curv')");
  } else if (withCurves > 1) {
    throw io::InputError(name + ": holds " + std::to_string(withCurves) + " objects with curves (" +
                         objectList(objects) +
                         "); pick one with object = \"NAME\" in a scene or --object NAME");
  } else {
    for (const ObjObject& o : objects)
      if (o.hasCurves()) chosen = &o;
  }
  if (!chosen) {
    if (anyFaces)
      throw ParseError(name, lastLine, "has faces or surfaces but no polyline ('l' line)");
    requireTwoPoints(vertices, name);
    snapClosure(vertices);
    return vertices;  // bare vertex list: the points in file order
  }
  const std::string what = chosen->name.empty() ? "" : "object '" + chosen->name + "' ";
  if (chosen->curves.size() + (chosen->lines.empty() ? 0 : 1) > 1)
    throw ParseError(name,
                     chosen->curves.empty() ? chosen->lineNos.back() : chosen->curveLines.back(),
                     what + "holds more than one curve; expected one open curve");
  std::vector<Vec3> points =
      chosen->curves.empty() ? chainPolylines(*chosen, vertices, name) : chosen->curves[0];
  requireTwoPoints(points, name);
  snapClosure(points);
  return points;
}

}  // namespace

std::vector<Vec3> readObj(std::istream& in, const std::string& name,
                          const std::optional<std::string>& object) {
  std::vector<Vec3> vertices;
  std::vector<double> weights;
  std::vector<ObjObject> objects(1);  // objects[0]: what comes before any 'o'
  bool anyFaces = false;
  std::size_t lastLine = 0;
  FreeForm state;  // cstype and deg carry over from curve to curve
  bool haveCstype = false;
  FreeForm* open = nullptr;  // a 'curv' waiting for its 'end'
  FreeForm current;
  auto resolve = [&](std::string_view token, std::size_t lineNo) {
    long index = 0;
    const std::string_view head = token.substr(0, token.find('/'));
    if (!parseLong(head, index) || index == 0)
      throw ParseError(name, lineNo, "bad vertex index " + quoted(token));
    const long n = static_cast<long>(vertices.size());
    const long resolved = index > 0 ? index - 1 : n + index;
    if (resolved < 0 || resolved >= n)
      throw ParseError(name, lineNo,
                       "vertex index " + std::to_string(index) +
                           " refers to no vertex defined so far (" + std::to_string(n) +
                           " defined)");
    return resolved;
  };
  auto number = [&](std::string_view token, std::size_t lineNo, std::string_view line) {
    double v = 0;
    if (!parseDouble(token, v) || !std::isfinite(v))
      throw ParseError(name, lineNo,
                       "expected a number, got " + quoted(token) + " in " + quoted(line));
    return v;
  };
  std::size_t skipping = 0;  // the line of a 'surf' or 'curv2' whose block is skipped
  std::string skipTag;
  forEachContentLine(in, name, [&](std::size_t lineNo, std::string_view line, const auto& tok) {
    lastLine = lineNo;
    const std::string_view tag = tok[0];
    if (skipping) {  // surfaces, like faces, are not curves: their blocks are stepped over
      if (tag == "end") skipping = 0;
      return;
    }
    if (line.back() == '\\')
      throw ParseError(name, lineNo, "line continuations ('\\') are not supported");
    if (open && tag != "parm" && tag != "end" && tag != "curv")
      throw ParseError(name, lineNo,
                       "expected 'parm u' or 'end' after the 'curv' of line " +
                           std::to_string(open->line) + ", got " + quoted(line));
    if (tag == "v") {
      if (tok.size() != 4 && tok.size() != 5)
        throw ParseError(name, lineNo, "expected 'v x y z [w]', got " + quoted(line));
      requireRoomForPoint(vertices.size(), name, lineNo);
      vertices.push_back(parsePoint(tok, 1, name, lineNo, line));
      weights.push_back(tok.size() == 5 ? number(tok[4], lineNo, line) : 1.0);
    } else if (tag == "o") {
      ObjObject o;
      for (std::size_t k = 1; k < tok.size(); ++k)
        o.name += (k > 1 ? " " : "") + std::string(tok[k]);
      o.line = lineNo;
      requireNewName(objects, o, name);
      objects.push_back(std::move(o));
    } else if (tag == "l") {
      if (tok.size() < 3)
        throw ParseError(name, lineNo, "a polyline 'l' needs at least two vertex indices");
      std::vector<long> element;
      for (std::size_t k = 1; k < tok.size(); ++k)
        element.push_back(resolve(tok[k], lineNo));
      objects.back().lines.push_back(std::move(element));
      objects.back().lineNos.push_back(lineNo);
    } else if (tag == "f") {
      objects.back().faces = anyFaces = true;
    } else if (tag == "cstype" || tag == "deg") {
      readCurveState(tok, line, name, lineNo, state);
      haveCstype = haveCstype || tag == "cstype";
    } else if (tag == "curv") {
      if (open)
        throw ParseError(
            name, lineNo,
            "a 'curv' before the 'end' of the one on line " + std::to_string(open->line));
      if (!haveCstype || state.degree < 0)
        throw ParseError(name, lineNo, "a 'curv' needs 'cstype' and 'deg' before it");
      if (tok.size() < 5)
        throw ParseError(name, lineNo, "expected 'curv u0 u1 v1 v2 ...', got " + quoted(line));
      current = state;
      current.line = lineNo;
      current.u0 = number(tok[1], lineNo, line);
      current.u1 = number(tok[2], lineNo, line);
      for (std::size_t k = 3; k < tok.size(); ++k)
        current.controls.push_back(resolve(tok[k], lineNo));
      open = &current;
    } else if (tag == "parm") {
      if (!open) throw ParseError(name, lineNo, "a 'parm' outside a 'curv' ... 'end' block");
      if (tok.size() < 2 || tok[1] != "u")
        throw ParseError(name, lineNo, "expected 'parm u k0 k1 ...', got " + quoted(line));
      for (std::size_t k = 2; k < tok.size(); ++k) {
        open->knots.push_back(number(tok[k], lineNo, line));
        open->knotLines.push_back(lineNo);
      }
    } else if (tag == "end") {
      if (!open) throw ParseError(name, lineNo, "an 'end' without a 'curv'");
      objects.back().curves.push_back(evaluateFreeForm(*open, vertices, weights, name));
      objects.back().curveLines.push_back(open->line);
      open = nullptr;
    } else if (tag == "surf" || tag == "curv2") {  // a surface or a trimming curve
      if (tag == "surf") objects.back().faces = anyFaces = true;
      skipping = lineNo, skipTag = std::string(tag);
    } else if (tag == "con") {  // connectivity between surfaces
    } else if (tag == "bmat" || tag == "step" || tag == "trim" || tag == "hole" || tag == "scrv" ||
               tag == "sp") {
      throw ParseError(name, lineNo,
                       "unsupported free-form statement " + quoted(line) +
                           "; skelmorph reads polylines ('l') and 'curv' curves");
    }
  });
  if (open || skipping)
    throw ParseError(name, lastLine,
                     "the '" + (open ? std::string("curv") : skipTag) + "' of line " +
                         std::to_string(open ? open->line : skipping) + " has no 'end'");
  return pickObject(objects, vertices, anyFaces, lastLine, name, object);
}

std::vector<Vec3> readPolyline(const std::string& path, const std::optional<std::string>& object) {
  const io::Format f = io::requireFormat(path, {io::Format::Xyz, io::Format::Obj}, "curve");
  if (f == io::Format::Xyz && object)
    throw io::InputError(path + ": an .xyz file holds one curve; object '" + *object +
                         "' applies to .obj files only");
  io::InputFile file(path, "curve");  // a regular file, or refused before it is opened
  return f == io::Format::Xyz ? readXyz(file.stream(), path) : readObj(file.stream(), path, object);
}

void writePolyline(const std::string& path, const std::vector<Vec3>& points, UpAxis up) {
  if (up != UpAxis::Z) return writePolyline(path, toUpAxis(points, up), UpAxis::Z);
  const bool obj =
      io::requireFormat(path, {io::Format::Xyz, io::Format::Obj}, "curve") == io::Format::Obj;
  // A closed curve (last point = first) is a loop in OBJ: its vertices once, the last edge
  // back to vertex 1. In .xyz its first point is repeated at the end, as it is read.
  const bool loop = obj && isClosed(points);
  const std::size_t vertices = loop ? points.size() - 1 : points.size();
  io::AtomicFile file(path);
  file.write(obj ? "# skelmorph polyline\n" : "# skelmorph polyline: x y z\n");
  char line[128];
  for (std::size_t v = 0; v < vertices; ++v) {
    const Vec3& p = points[v];
    char* out = line;
    if (obj) *out++ = 'v', *out++ = ' ';
    for (int k = 0; k < 3; ++k) {
      out = std::to_chars(out, line + sizeof line, p[k]).ptr;  // shortest exact form
      *out++ = k < 2 ? ' ' : '\n';
    }
    file.write(line, static_cast<std::size_t>(out - line));
  }
  // One 'l' per edge: every OBJ importer reads that whole (Blender 3.4's default importer
  // keeps only the first edge of a long 'l' line).
  if (obj)
    for (std::size_t i = 1; i < points.size(); ++i)
      file.write("l " + std::to_string(i) + " " +
                 std::to_string(loop && i == vertices ? 1 : i + 1) + "\n");
  file.commit();
}

}  // namespace skelmorph::morph