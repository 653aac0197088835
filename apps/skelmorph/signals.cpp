// SIGINT and SIGTERM: a flag that every long loop of the libraries polls through the
// process's io::Interrupter. Blocking calls are not restarted after the handler.
#include <csignal>
#include <cstdlib>

#include "app.h"

namespace app {
namespace {

volatile std::sig_atomic_t gSignal = 0;

extern "C" void onSignal(int sig) {
  if (gSignal) std::_Exit(128 + sig);  // the second one: stop now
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

bool interrupted() {
  return gSignal != 0;
}

}  // namespace app
