// skelmorph's launcher: starts the program itself (skelmorph-core) with glibc's heap on
// transparent huge pages, the one memory setting that cannot be made from inside a process.
//
// glibc reads GLIBC_TUNABLES once, while loading a program, so the launcher sets
// glibc.malloc.hugetlb=1 (malloc asks the kernel for 2 MiB pages, madvise(MADV_HUGEPAGE))
// and replaces itself with the core (execv: the same process, the same PID for SLURM and
// signals, the arguments as given). A tunable the user set is kept; one naming hugetlb
// already, 0 too, wins. What it gains, measured as whole processes, is in
// docs/performance.md ("Huge pages: the launcher"). The launcher uses the C library only: it
// must cost next to nothing to load. After execv nothing of the launcher is left to check the
// program's work (a skelmorph-mesh that exits 0 writing nothing gives exit 0): forking to wait
// would give the program another PID and put a process between it and the signals; what the
// cores write they check themselves (docs/reliability.md).
#include <limits.h>
#include <stdlib.h>
#include <sys/auxv.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#ifndef SKELMORPH_CORE_FROM_BIN
#define SKELMORPH_CORE_FROM_BIN "../libexec/skelmorph"
#endif

namespace {

constexpr const char kTunable[] = "glibc.malloc.hugetlb=1";

// A program that is this launcher (a link to it, or a copy of it installed as skelmorph-mesh
// or skelmorph-core) would start the launcher again, for ever. Two guards: a candidate that is
// this very file (st_dev, st_ino) is skipped; and the launcher marks what it starts with this
// variable (the cores remove it), so that a launcher started by a launcher knows it stands in
// for a program: it starts only skelmorph-core, and one started a third time stops.
constexpr const char kDepth[] = "SKELMORPH_LAUNCHER_DEPTH";
constexpr int kIsSelf = -1;  // an `error`: the candidate is this launcher's own file

// This program's own path, links resolved (the core is beside the real file, not beside a
// link to it): /proc/self/exe, or without /proc the path execve was given (AT_EXECFN).
bool ownPath(char (&self)[PATH_MAX]) {
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self);
  if (n > 0 && std::size_t(n) < sizeof self) {
    self[n] = '\0';
    return true;
  }
  const char* given = reinterpret_cast<const char*>(getauxval(AT_EXECFN));
  return given != nullptr && realpath(given, self) != nullptr;
}

// `dir` (with its last slash) + `name` into out; false when it does not fit.
bool join(char (&out)[PATH_MAX], const char* dir, std::size_t dirLength, const char* name) {
  const std::size_t nameLength = std::strlen(name);
  if (dirLength + nameLength + 1 > sizeof out) return false;
  std::memcpy(out, dir, dirLength);
  std::memcpy(out + dirLength, name, nameLength + 1);
  return true;
}

void addTunable() {
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  if (tunables == nullptr || *tunables == '\0') {
    setenv("GLIBC_TUNABLES", kTunable, 1);
  } else if (std::strstr(tunables, "glibc.malloc.hugetlb=") == nullptr) {
    const std::size_t length = std::strlen(tunables);
    char* joined = static_cast<char*>(std::malloc(length + sizeof kTunable + 1));
    if (joined == nullptr) return;  // the core then runs without it
    std::memcpy(joined, tunables, length);
    joined[length] = ':';
    std::memcpy(joined + length + 1, kTunable, sizeof kTunable);
    setenv("GLIBC_TUNABLES", joined, 1);
  }
}

// Starts `program` from one place (execv: returns only when it could not): k 0 beside the
// launcher (the build folder), 1 where `cmake --install` puts it; `tried` and `error` say
// where and why not.
void start(const char* program, int k, const char* self, std::size_t dirLength, char** argv,
           const struct stat& own, char (&tried)[PATH_MAX], int& error) {
  char name[PATH_MAX];
  const int n =
      std::snprintf(name, sizeof name, "%s%s", k == 0 ? "" : SKELMORPH_CORE_FROM_BIN "/", program);
  const bool absolute = name[0] == '/';
  if (n < 0 || std::size_t(n) >= sizeof name ||
      !join(tried, self, absolute ? 0 : dirLength, name)) {
    std::snprintf(tried, sizeof tried, "%s", name);
    error = ENAMETOOLONG;
    return;
  }
  struct stat st {};
  if (stat(tried, &st) == 0 && st.st_dev == own.st_dev && st.st_ino == own.st_ino) {
    error = kIsSelf;
    return;
  }
  execv(tried, argv);  // returns only when it failed
  error = errno;
}

const char* describe(int error) {
  return error == kIsSelf ? "it is this launcher itself (a link to it or the same file)"
                          : std::strerror(error);
}

// `tube` and `blend` need no OpenVDB: their program, skelmorph-mesh, does not load it (its
// 69,000 symbol relocations are 40 ms of every start of skelmorph-core). Any other first
// argument (a command, an option, a typo) goes to skelmorph-core, which has every command.
bool meshCommand(const char* command) {
  return command != nullptr &&
         (std::strcmp(command, "tube") == 0 || std::strcmp(command, "blend") == 0 ||
          std::strcmp(command, "deform") == 0);
}

}  // namespace

int main(int, char** argv) {
  char self[PATH_MAX];
  if (!ownPath(self)) {
    std::fprintf(stderr, "skelmorph: cannot find its own program (/proc/self/exe): %s\n",
                 std::strerror(errno));
    return 1;
  }
  addTunable();
  // Started by a launcher in place of a program: this file is a copy of the launcher.
  const char* depthText = std::getenv(kDepth);
  const int depth = depthText != nullptr ? std::atoi(depthText) : 0;
  if (depth >= 2) {
    std::fprintf(stderr,
                 "skelmorph: %s is a copy of the launcher installed in place of skelmorph-core "
                 "or skelmorph-mesh (launchers started each other %d times): reinstall "
                 "skelmorph\n",
                 self, depth);
    return 1;
  }
  setenv(kDepth, depth == 0 ? "1" : "2", 1);
  struct stat own {};
  if (stat(self, &own) != 0) own.st_ino = 0, own.st_dev = 0;
  const std::size_t dirLength = std::size_t(std::strrchr(self, '/') - self) + 1;
  char tried[2][PATH_MAX];
  int error[2];
  // Place by place, so that both programs come from one installation: beside the launcher
  // skelmorph-mesh for tube and blend, then skelmorph-core; then the installed ones. Without
  // skelmorph-mesh (or one that cannot run) the core runs those commands too.
  // A launcher standing in for a program (depth 1) starts only skelmorph-core: its
  // skelmorph-mesh may be what started it.
  const bool mesh = argv[0] != nullptr && meshCommand(argv[1]) && depth == 0;
  for (int k = 0; k < 2; ++k) {  // what the core's start says is what the message names
    if (mesh) start("skelmorph-mesh", k, self, dirLength, argv, own, tried[k], error[k]);
    start("skelmorph-core", k, self, dirLength, argv, own, tried[k], error[k]);
  }
  const auto gone = [](int e) { return e == ENOENT || e == kIsSelf; };
  const bool missing = (gone(error[0]) && gone(error[1])) || depth > 0;
  std::fprintf(stderr, "skelmorph: cannot start the program skelmorph-core: %s: %s; %s: %s%s\n",
               tried[0], describe(error[0]), tried[1], describe(error[1]),
               missing ? " (reinstall skelmorph)" : "");
  return 1;
}
