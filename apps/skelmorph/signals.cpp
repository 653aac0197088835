// SIGINT and SIGTERM: a flag that every long loop of the libraries polls through the
// process's io::Interrupter. Blocking calls are not restarted after the handler.
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

#include "skelmorph/io/atomic_file.h"
#include "skelmorph/io/heap.h"

#include "app.h"

namespace skelmorph::app {
namespace {

volatile std::sig_atomic_t gSignal = 0;

// The second signal stops the process now (`timeout` signals the child and then its group:
// two TERMs may come at once), but first removes the temporaries of the files being written
// and says so; only async-signal-safe calls.
extern "C" void onSignal(int sig) {
  if (gSignal) {
    io::removeLiveTemporaries();
    static const char kSaid[] =
        "skelmorph: a second signal: stopped at once; the files being written were removed "
        "(rerun with --skip-existing to complete)\n";
    [[maybe_unused]] const ssize_t n = ::write(STDERR_FILENO, kSaid, sizeof kSaid - 1);
    std::_Exit(128 + sig);
  }
  gSignal = sig;
}

class SignalInterrupter final : public io::Interrupter {
 public:
  bool stopRequested() const override { return gSignal != 0; }
  int signal() const override { return gSignal; }
};

}  // namespace

void installSignalHandlers() {
  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  // No SA_RESTART: a call blocked on a file (a FIFO opened by a library that does not check
  // first) returns EINTR and the work stops, instead of the call resuming for ever.
  // skelmorph's own reads and writes retry EINTR.
  sa.sa_flags = 0;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

io::Interrupter* signalInterrupter() {
  static SignalInterrupter interrupter;
  return &interrupter;
}

// A sanitizer's checks run at exit (the leak check from atexit): SKELMORPH_SANITIZED.
#ifdef SKELMORPH_SANITIZED
constexpr bool kQuickExit = false;
#else
constexpr bool kQuickExit = true;
#endif

void keepUntilExit(std::shared_ptr<const void> memory) {
  if (!kQuickExit) return;
  static auto* kept = new std::vector<std::shared_ptr<const void>>;  // never freed, on purpose
  kept->push_back(std::move(memory));
}

void endProcess(int code) {
  // What a command printed (a scene's report, a summary) is its output too: one that could
  // not be written all (a full disk, a closed terminal) is a failure, not a silent loss.
  errno = 0;
  std::cout.flush();
  const bool lost = !std::cout || std::fflush(stdout) != 0 || std::ferror(stdout);
  const int err = errno;  // known when this last flush failed; an earlier write's is gone
  if (lost && code == 0) {
    if (gSignal != 0) {  // a write cut short by SIGINT or SIGTERM (no SA_RESTART): a stop
      code = 128 + gSignal;
      std::cerr << "skelmorph: interrupted; what it printed is incomplete\n";
    } else {
      std::cerr << "skelmorph: cannot write the standard output"
                << (err != 0 && err != EINTR ? std::string(": ") + std::strerror(err)
                                             : std::string())
                << "; what it printed is incomplete\n";
      code = 1;
    }
  }
  std::cerr.flush();
  std::fflush(nullptr);
  if (kQuickExit) std::_Exit(code);
  std::exit(code);
}

}  // namespace skelmorph::app
