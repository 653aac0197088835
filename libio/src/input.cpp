#include "io/input.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "io/error.h"

namespace io {

void requireRegularFile(const std::string& path, const std::string& what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || st.type() == fs::file_type::not_found) {
    if (st.type() == fs::file_type::not_found || ec == std::errc::no_such_file_or_directory)
      throw InputError(path + ": no such file");
    throw InputError(path + ": cannot read the " + what + ": " + ec.message());
  }
  if (st.type() == fs::file_type::directory)
    throw InputError(path + ": is a directory, not a " + what + " file");
  if (st.type() != fs::file_type::regular)
    throw InputError(path + ": is not a regular file (a pipe or a device); give a " + what +
                     " file");
}

std::string readFile(const std::string& path, std::uintmax_t maxBytes, const std::string& what) {
  requireRegularFile(path, what);
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(path + ": cannot open the " + what + " for reading: " + std::strerror(errno));
  std::string data;
  char buf[1 << 16];
  while (in) {
    in.read(buf, sizeof buf);
    data.append(buf, std::size_t(in.gcount()));
    if (data.size() > maxBytes)
      throw InputError(path + ": the " + what + " is larger than " +
                       std::to_string(maxBytes >> 20) + " MiB, the largest accepted");
  }
  if (in.bad()) throw InputError(path + ": read error");
  return data;
}

}  // namespace io
