// Typed exceptions of the skin library; every one is also a morph::Error (bad input), so a
// caller can catch both libraries' failures in one place. Files: io::InputError, io::OutputError.
#pragma once

#include <string>

#include "skelmorph/morph/error.h"

namespace skelmorph::skin {

/// Base of every exception thrown by libskin.
class Error : public morph::Error {
 public:
  explicit Error(const std::string& what) : morph::Error(what) {}
};

/// A cross-section that cannot be swept: too few points, repeated points, self-crossing.
class InvalidProfile : public Error {
 public:
  explicit InvalidProfile(const std::string& what) : Error(what) {}
};

/// Options out of range (radius <= 0, sides < 3, ...); the message names the option.
class InvalidOptions : public Error {
 public:
  explicit InvalidOptions(const std::string& what) : Error(what) {}
};

}  // namespace skelmorph::skin