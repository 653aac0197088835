// Numbers and pieces of files in messages: "%g"-style, so that 1e-10 stays 1e-10 (std::to_string
// gives 0.000000) and 1e300 stays short.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

namespace skelmorph::io {

/// `v` with `significant` significant digits, as printf's %g writes it.
inline std::string number(double v, int significant = 6) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", significant, v);
  return buf;
}

/// `v` in the fewest significant digits (at most 17) that read back as `v` exactly: 1.00000001
/// stays 1.00000001 (not "1.000000"), 0.1 stays 0.1, 1e300 stays 1e+300 (never 300 digits).
inline std::string exact(double v) {
  char buf[40];
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

/// A piece of a file in a message: in single quotes, its first 60 characters (then "..."),
/// control characters shown as '?'.
inline std::string quoted(std::string_view s) {
  std::string out = "'";
  for (char c : s.substr(0, 60))
    out += (static_cast<unsigned char>(c) < 32 || c == 127) ? '?' : c;
  if (s.size() > 60) out += "...";
  return out + "'";
}

/// `text` as a JSON string literal (RFC 8259: quote, backslash and control characters
/// escaped). A byte that is not part of well-formed UTF-8 (a path is bytes) is written \udcXX,
/// the lone surrogate of Python's "surrogateescape": the output is always valid JSON, and
/// os.fsencode(json.loads(...)) gives the path's bytes back.
std::string jsonString(const std::string& text);

}  // namespace skelmorph::io