// skelmorph's launcher: starts the program itself (skelmorph-core) with glibc's heap on
// transparent huge pages, the one memory setting that cannot be made from inside a process.
//
// glibc reads GLIBC_TUNABLES once, while loading a program, so the launcher sets
// glibc.malloc.hugetlb=1 (malloc asks the kernel for 2 MiB pages, madvise(MADV_HUGEPAGE))
// and replaces itself with the core (execv: the same process, the same PID for SLURM and
// signals, the arguments as given). A tunable the user set is kept; one naming hugetlb
// already, 0 too, wins. What it gains, measured as whole processes, is in
// docs/performance.md ("Huge pages"). The launcher uses the C library only: it must cost
// next to nothing to load.
#include <limits.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace {

constexpr const char kTunable[] = "glibc.malloc.hugetlb=1";

// `dir` + `name` into out (size PATH_MAX); false when it does not fit.
bool join(char* out, const char* dir, std::size_t dirLength, const char* name) {
  const std::size_t nameLength = std::strlen(name);
  if (dirLength + nameLength + 1 > PATH_MAX) return false;
  std::memcpy(out, dir, dirLength);
  std::memcpy(out + dirLength, name, nameLength + 1);
  return true;
}

}  // namespace

int main(int, char** argv) {
  char self[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  if (n <= 0) {
    std::fprintf(stderr, "skelmorph: cannot find its own program (/proc/self/exe): %s\n",
                 std::strerror(errno));
    return 1;
  }
  self[n] = '\0';
  const std::size_t dirLength = std::size_t(std::strrchr(self, '/') - self) + 1;
  // Beside the launcher (the build folder), or where `cmake --install` puts it.
  char core[PATH_MAX], installed[PATH_MAX];
  const bool fits = join(core, self, dirLength, "skelmorph-core") &&
                    join(installed, self, dirLength, "../libexec/skelmorph/skelmorph-core");
  if (fits && access(core, X_OK) != 0 && access(installed, X_OK) == 0)
    std::memcpy(core, installed, sizeof core);

  const char* tunables = std::getenv("GLIBC_TUNABLES");
  if (tunables == nullptr || *tunables == '\0') {
    setenv("GLIBC_TUNABLES", kTunable, 1);
  } else if (std::strstr(tunables, "glibc.malloc.hugetlb=") == nullptr) {
    const std::size_t length = std::strlen(tunables);
    char* joined = static_cast<char*>(std::malloc(length + sizeof kTunable + 1));
    if (joined != nullptr) {
      std::memcpy(joined, tunables, length);
      joined[length] = ':';
      std::memcpy(joined + length + 1, kTunable, sizeof kTunable);
      setenv("GLIBC_TUNABLES", joined, 1);
    }
  }
  if (fits) execv(core, argv);
  const int error = fits ? errno : ENAMETOOLONG;
  std::fprintf(stderr,
               "skelmorph: cannot start the program skelmorph-core, looked for beside %s and in "
               "../libexec/skelmorph/ from there: %s (reinstall skelmorph)\n",
               self, std::strerror(error));
  return 1;
}
