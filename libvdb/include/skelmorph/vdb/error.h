// Typed exceptions of libvdb (convolution surfaces, velocity grids, .vdb files); like skin's, every one is a morph::Error and so an
// io::InputError (bad input, exit 2). Files that cannot be read or written: io::InputError,
// io::OutputError.
#pragma once

#include <string>

#include "skelmorph/morph/error.h"

namespace skelmorph::vdb {

/// Base of every exception thrown by libvdb for bad values.
class Error : public morph::Error {
 public:
  explicit Error(const std::string& what) : morph::Error(what) {}
};

/// Options or inputs out of range; the message names the option or the curve.
class InvalidOptions : public Error {
 public:
  explicit InvalidOptions(const std::string& what) : Error(what) {}
};

}  // namespace skelmorph::vdb
