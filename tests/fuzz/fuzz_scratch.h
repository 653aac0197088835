// For fuzz targets whose reader takes a path, not bytes: each input is written to one file
// in a folder of this process's own (mkdtemp), removed at exit. The folder is private so
// that a reader that opens files next to its input (an OBJ's mtllib) sees nothing but the
// input. It is made in /dev/shm when there is one: rewriting a file on a disk mounted with
// `discard` took 2.6 ms (256 inputs a second at most), in memory 0.02 ms.
#pragma once

#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <signal.h>  // kill
#include <stdlib.h>  // mkdtemp
#include <unistd.h>  // access, getpid

namespace fuzz {

class Scratch {
 public:
  Scratch() {
    std::error_code ec;
    const std::filesystem::path shm("/dev/shm");
    const std::filesystem::path base =
        std::filesystem::is_directory(shm, ec) && access(shm.c_str(), W_OK) == 0
            ? shm
            : std::filesystem::temp_directory_path();
    // Named after the process: the folders of processes that ended without their
    // destructors (libFuzzer's fork mode, a signal) are removed here.
    for (const auto& entry : std::filesystem::directory_iterator(base, ec)) {
      const std::string name = entry.path().filename().string();
      const std::string prefix = "skelmorph-fuzz-";
      if (name.compare(0, prefix.size(), prefix) != 0) continue;
      const long pid = std::strtol(name.c_str() + prefix.size(), nullptr, 10);
      if (pid > 0 && kill(pid_t(pid), 0) != 0 && errno == ESRCH)
        std::filesystem::remove_all(entry.path(), ec);
    }
    std::string pattern =
        (base / ("skelmorph-fuzz-" + std::to_string(getpid()) + "-XXXXXX")).string();
    if (!mkdtemp(pattern.data())) {
      std::perror("mkdtemp");
      std::abort();
    }
    dir_ = pattern;
  }
  ~Scratch() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;

  /// Writes the bytes to `name` in the folder (replacing the last input) and returns its path.
  std::string write(const std::string& name, const std::uint8_t* data, std::size_t size) const {
    const std::string path = (dir_ / name).string();
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    out.close();
    if (!out) {
      std::fprintf(stderr, "%s: cannot write the fuzz input\n", path.c_str());
      std::abort();
    }
    return path;
  }

 private:
  std::filesystem::path dir_;
};

/// A broken invariant: says which, then aborts (libFuzzer saves the input).
[[noreturn]] inline void fail(const char* what) {
  std::fprintf(stderr, "fuzz invariant broken: %s\n", what);
  std::abort();
}

}  // namespace fuzz
