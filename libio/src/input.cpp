#include "skelmorph/io/input.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <ext/stdio_filebuf.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "skelmorph/io/error.h"

namespace skelmorph::io {

void requireNoNulByte(const std::string& path, const std::string& what) {
  const std::size_t at = path.find('\0');
  if (at != std::string::npos)
    throw InputError(what + ": embedded null byte (byte " + std::to_string(at) + " of '" +
                     path.substr(0, at) + "...')");
}

void requireRegularFile(const std::string& path, const std::string& what) {
  requireNoNulByte(path, what);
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

bool isRegularFile(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

InputFile::InputFile(const std::string& path, const std::string& what) {
  requireRegularFile(path, what);  // stat first: a FIFO or a device is never opened
  do
    fd_ = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  while (fd_ < 0 && errno == EINTR);
  if (fd_ < 0)
    throw InputError(path + ": cannot open the " + what + " for reading: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd_);
    throw InputError(path + ": is not a regular file (a pipe or a device); give a " + what +
                     " file");
  }
  ::fcntl(fd_, F_SETFL, ::fcntl(fd_, F_GETFL) & ~O_NONBLOCK);
  size_ = static_cast<std::uintmax_t>(st.st_size);
  // The buffer reads the descriptor (libstdc++'s, which retries reads cut short by signals)
  // and closes it when destroyed.
  buf_ = std::make_unique<__gnu_cxx::stdio_filebuf<char>>(fd_, std::ios::in | std::ios::binary,
                                                          std::size_t(1) << 16);
  fd_ = -1;
  in_ = std::make_unique<std::istream>(buf_.get());
}

InputFile::~InputFile() {
  in_.reset();
  buf_.reset();
  if (fd_ >= 0) ::close(fd_);
}

std::string readFile(const std::string& path, std::uintmax_t maxBytes, const std::string& what) {
  InputFile file(path, what);
  std::istream& in = file.stream();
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

}  // namespace skelmorph::io