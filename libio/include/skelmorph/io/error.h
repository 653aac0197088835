// The exception roots of every skelmorph library. A failure is bad input (the user's file or
// value: exit 2), a failed output (the disk, a folder, a size limit: exit 1), or a stop asked
// for by a signal (exit 128 + signal); the program maps the three to exit codes in one place.
#pragma once

#include <stdexcept>
#include <string>

namespace skelmorph::io {

/// Base of every exception thrown by skelmorph's libraries; the message says what and where.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

/// Bad input: a file that cannot be read or holds what it should not, a value out of range,
/// an unknown format. The message names the file (and line, column or point) at fault.
class InputError : public Error {
 public:
  explicit InputError(const std::string& what) : Error(what) {}
};

/// An output that could not be written: cannot create, disk full, size limit, rename. The
/// message names the file; no partial file is left under its name.
class OutputError : public Error {
 public:
  explicit OutputError(const std::string& what) : Error(what) {}
};

/// The work stopped because an Interrupter asked it to (SIGINT, SIGTERM): nothing half
/// written is left. `signal()` is the signal number, or 0 when no signal was involved.
class Interrupted : public Error {
 public:
  explicit Interrupted(int signal = 0, const std::string& what = "interrupted")
      : Error(what), signal_(signal) {}
  int signal() const { return signal_; }

 private:
  int signal_;
};

}  // namespace skelmorph::io