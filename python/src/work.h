// Long calls from Python: the work runs on a thread of its own with the GIL released, while
// the calling (main) thread checks for signals every 50 ms. Ctrl-C (SIGINT through Python's
// handler, a KeyboardInterrupt pending) asks the work to stop through its io::Interrupter; the
// work stops at its next poll, leaving no file, and the KeyboardInterrupt is raised.
#pragma once

#include <atomic>
#include <exception>
#include <functional>

#include <pybind11/pybind11.h>

#include "skelmorph/io/interrupter.h"

namespace skelmorph::python {

namespace py = pybind11;

/// Stops the work when asked from Python (a signal, an exception in a callback).
class PythonInterrupter final : public io::Interrupter {
 public:
  bool stopRequested() const override { return stop_.load(std::memory_order_relaxed); }
  int signal() const override { return 2; }  // SIGINT: what Ctrl-C sends
  void requestStop() { stop_ = true; }

 private:
  std::atomic<bool> stop_{false};
};

/// Runs `work(interrupter)` as described above; rethrows what it throws (a stop:
/// io::Interrupted, KeyboardInterrupt("interrupted")). A Ctrl-C that came too late to stop
/// the work (it finished, its files whole) is left pending: Python raises it, without a
/// message, once the call has returned. Called with the GIL held.
void runReleased(const std::function<void(PythonInterrupter&)>& work);

}  // namespace skelmorph::python
