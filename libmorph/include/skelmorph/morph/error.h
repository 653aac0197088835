// Typed exceptions of the morph library. The library never prints or exits:
// every failure is one of these, with a message that says what and where.
#pragma once

#include <cstddef>
#include <string>

#include "skelmorph/io/error.h"

namespace skelmorph::morph {

/// Base of every exception thrown by libmorph: all are bad input (a curve, an option), so
/// they are io::InputError; files that cannot be read or written throw io's own errors.
class Error : public io::InputError {
 public:
  explicit Error(const std::string& what) : io::InputError(what) {}
};

/// A curve that cannot be blended: too few points, non-finite or coincident points.
class InvalidCurve : public Error {
 public:
  static constexpr std::size_t kNoIndex = static_cast<std::size_t>(-1);
  explicit InvalidCurve(const std::string& what, std::size_t pointIndex = kNoIndex)
      : Error(what), pointIndex_(pointIndex) {}
  /// Index of the offending point, or kNoIndex when no single point is at fault.
  std::size_t pointIndex() const { return pointIndex_; }

 private:
  std::size_t pointIndex_;
};

/// Options or arguments out of their documented range (t, samples, field values, ...).
class InvalidArgument : public Error {
 public:
  explicit InvalidArgument(const std::string& what) : Error(what) {}
};

/// A malformed line of a curve file; the message starts with "file:line:".
class ParseError : public Error {
 public:
  ParseError(const std::string& file, std::size_t line, const std::string& what)
      : Error(file + ":" + std::to_string(line) + ": " + what), file_(file), line_(line) {}
  const std::string& file() const { return file_; }
  std::size_t line() const { return line_; }

 private:
  std::string file_;
  std::size_t line_;
};

}  // namespace skelmorph::morph