// JSON string literals (text.h).
#include <cstdio>
#include <string>

#include "skelmorph/io/text.h"

namespace skelmorph::io {
namespace {

// The length of the well-formed UTF-8 sequence at text[i] (1 to 4), or 0 when the byte there
// starts none (a stray byte, an overlong form, a surrogate, past U+10FFFF).
std::size_t utf8Length(const std::string& text, std::size_t i) {
  const auto at = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char b = at(i);
  if (b < 0x80) return 1;
  const std::size_t n = b >= 0xc2 && b <= 0xdf   ? 2
                        : b >= 0xe0 && b <= 0xef ? 3
                        : b >= 0xf0 && b <= 0xf4 ? 4
                                                 : 0;
  if (n == 0 || i + n > text.size()) return 0;
  for (std::size_t k = 1; k < n; ++k)
    if ((at(i + k) & 0xc0) != 0x80) return 0;
  const unsigned char c = at(i + 1);
  if ((b == 0xe0 && c < 0xa0) || (b == 0xed && c >= 0xa0) || (b == 0xf0 && c < 0x90) ||
      (b == 0xf4 && c >= 0x90))
    return 0;
  return n;
}

}  // namespace

std::string jsonString(const std::string& text) {
  std::string out = "\"";
  for (std::size_t i = 0; i < text.size();) {
    const char c = text[i];
    const auto u = static_cast<unsigned char>(c);
    const std::size_t n = utf8Length(text, i);
    char buf[8];
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20 || n == 0) {
      if (u < 0x20)
        std::snprintf(buf, sizeof buf, "\\u%04x", u);
      else
        std::snprintf(buf, sizeof buf, "\\udc%02x", u);
      out += buf;
    } else {
      out.append(text, i, n);
      i += n;
      continue;
    }
    ++i;
  }
  return out + "\"";
}

}  // namespace skelmorph::io
