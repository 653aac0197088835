// Numbers in messages: "%g"-style, so that 1e-10 stays 1e-10 (std::to_string gives 0.000000)
// and 1e300 stays short.
#pragma once

#include <cstdio>
#include <string>

namespace skelmorph::io {

/// `v` with `significant` significant digits, as printf's %g writes it.
inline std::string number(double v, int significant = 6) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", significant, v);
  return buf;
}

}  // namespace skelmorph::io