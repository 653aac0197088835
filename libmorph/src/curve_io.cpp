#include "morph/curve_io.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string_view>

#include "io/atomic_file.h"
#include "io/format.h"
#include "io/input.h"
#include "morph/error.h"

namespace morph {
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
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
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

std::string quoted(std::string_view s) {
  std::string out = "'";
  for (char c : s.substr(0, 60))
    out += (static_cast<unsigned char>(c) < 32 || c == 127) ? '?' : c;
  if (s.size() > 60) out += "...";
  return out + "'";
}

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
    const std::string_view line = content(raw);
    const std::vector<std::string_view> tok = tokens(line);
    if (!tok.empty()) f(lineNo, line, tok);
  }
  if (in.bad()) throw io::InputError(name + ": read error");
}

}  // namespace

std::vector<Vec3> readXyz(std::istream& in, const std::string& name) {
  std::vector<Vec3> points;
  forEachContentLine(in, name, [&](std::size_t lineNo, std::string_view line, const auto& tok) {
    if (tok.size() != 3)
      throw ParseError(name, lineNo, "expected three numbers 'x y z', got " + quoted(line));
    requireRoomForPoint(points.size(), name, lineNo);
    points.push_back(parsePoint(tok, 0, name, lineNo, line));
  });
  requireTwoPoints(points, name);
  return points;
}

std::vector<Vec3> readObj(std::istream& in, const std::string& name) {
  std::vector<Vec3> vertices;
  std::vector<std::vector<long>> lines;  // 0-based vertex indices of each 'l' element
  std::vector<std::size_t> lineNos;
  bool faces = false;
  std::size_t lastLine = 0;
  forEachContentLine(in, name, [&](std::size_t lineNo, std::string_view line, const auto& tok) {
    lastLine = lineNo;
    if (tok[0] == "v") {
      if (tok.size() != 4 && tok.size() != 5)
        throw ParseError(name, lineNo, "expected 'v x y z', got " + quoted(line));
      requireRoomForPoint(vertices.size(), name, lineNo);
      vertices.push_back(parsePoint(tok, 1, name, lineNo, line));
    } else if (tok[0] == "l") {
      if (tok.size() < 3)
        throw ParseError(name, lineNo, "a polyline 'l' needs at least two vertex indices");
      std::vector<long> element;
      for (std::size_t k = 1; k < tok.size(); ++k) {
        long index = 0;
        const std::string_view head = tok[k].substr(0, tok[k].find('/'));
        if (!parseLong(head, index) || index == 0)
          throw ParseError(name, lineNo, "bad vertex index " + quoted(tok[k]));
        const long n = static_cast<long>(vertices.size());
        const long resolved = index > 0 ? index - 1 : n + index;
        if (resolved < 0 || resolved >= n)
          throw ParseError(name, lineNo,
                           "vertex index " + std::to_string(index) +
                               " refers to no vertex defined so far (" + std::to_string(n) +
                               " defined)");
        element.push_back(resolved);
      }
      lines.push_back(std::move(element));
      lineNos.push_back(lineNo);
    } else if (tok[0] == "f") {
      faces = true;
    }
  });
  if (lines.empty()) {
    if (faces) throw ParseError(name, lastLine, "has faces but no polyline ('l' line)");
    requireTwoPoints(vertices, name);
    return vertices;  // bare vertex list: the points in file order
  }
  // Chain every 'l' element into one open path (exporters often write one edge a line).
  const std::size_t nv = vertices.size();
  std::vector<std::vector<long>> adjacent(nv);
  std::vector<std::size_t> adjacentLine(nv, 0);
  for (std::size_t e = 0; e < lines.size(); ++e)
    for (std::size_t k = 0; k + 1 < lines[e].size(); ++k) {
      const long a = lines[e][k], b = lines[e][k + 1];
      for (long v : {a, b}) {
        adjacent[v].push_back(v == a ? b : a);
        adjacentLine[v] = lineNos[e];
        if (adjacent[v].size() > 2)
          throw ParseError(name, lineNos[e],
                           "vertex " + std::to_string(v + 1) +
                               " joins more than two polyline edges; expected one "
                               "open polyline");
      }
    }
  long start = lines[0][0];
  if (adjacent[start].size() == 2) {
    start = -1;
    for (std::size_t v = 0; v < nv && start < 0; ++v)
      if (adjacent[v].size() == 1) start = static_cast<long>(v);
    if (start < 0)
      throw ParseError(name, lineNos[0], "the polyline is closed; expected an open curve");
  }
  std::vector<Vec3> points;
  std::vector<bool> used(nv, false);
  long prev = -1, cur = start;
  std::size_t edges = 0;
  for (const auto& element : lines)
    edges += element.size() - 1;
  while (cur >= 0) {
    if (used[cur])
      throw ParseError(name, adjacentLine[cur],
                       "the polyline revisits vertex " + std::to_string(cur + 1));
    used[cur] = true;
    points.push_back(vertices[cur]);
    long next = -1;
    for (long v : adjacent[cur])
      if (v != prev) next = v;
    prev = cur;
    cur = next;
  }
  if (points.size() != edges + 1)
    throw ParseError(name, lineNos.back(), "the 'l' lines do not form one connected polyline");
  return points;
}

std::vector<Vec3> readPolyline(const std::string& path) {
  const io::Format f = io::requireFormat(path, {io::Format::Xyz, io::Format::Obj}, "curve");
  io::requireRegularFile(path, "curve");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw io::InputError(path + ": cannot open for reading: " + std::strerror(errno));
  return f == io::Format::Xyz ? readXyz(in, path) : readObj(in, path);
}

void writePolyline(const std::string& path, const std::vector<Vec3>& points) {
  const bool obj =
      io::requireFormat(path, {io::Format::Xyz, io::Format::Obj}, "curve") == io::Format::Obj;
  io::AtomicFile file(path);
  file.write(obj ? "# skelmorph polyline\n" : "# skelmorph polyline: x y z\n");
  char line[128];
  for (const Vec3& p : points) {
    char* out = line;
    if (obj) *out++ = 'v', *out++ = ' ';
    for (int k = 0; k < 3; ++k) {
      out = std::to_chars(out, line + sizeof line, p[k]).ptr;  // shortest exact form
      *out++ = k < 2 ? ' ' : '\n';
    }
    file.write(line, static_cast<std::size_t>(out - line));
  }
  if (obj) {
    file.write("l");
    for (std::size_t i = 0; i < points.size(); ++i) {
      char* out = line;
      *out++ = ' ';
      out = std::to_chars(out, line + sizeof line, i + 1).ptr;
      file.write(line, static_cast<std::size_t>(out - line));
    }
    file.write("\n");
  }
  file.commit();
}

}  // namespace morph
