// Progress and cancellation of long work (the idea of OpenVDB's InterruptT): the work reports
// the fraction it has done and polls whether it should stop; the caller decides both.
#pragma once

#include "skelmorph/io/error.h"

namespace skelmorph::io {

/// Passed as a pointer (nullptr: run to the end, report nothing). Polled from worker threads:
/// both calls must be thread-safe and cheap.
class Interrupter {
 public:
  virtual ~Interrupter() = default;
  /// The fraction in [0, 1] of the current piece of work that is done.
  virtual void progress(double /*fraction*/) {}
  /// True once the work should stop; it then throws Interrupted as soon as it can.
  virtual bool stopRequested() const = 0;
  /// The signal number carried by Interrupted (0: none).
  virtual int signal() const { return 0; }
};

/// Throws Interrupted when `interrupter` asks to stop.
inline void checkInterrupt(const Interrupter* interrupter) {
  if (interrupter && interrupter->stopRequested()) throw Interrupted(interrupter->signal());
}

/// Reports progress when there is an interrupter.
inline void reportProgress(Interrupter* interrupter, double fraction) {
  if (interrupter) interrupter->progress(fraction);
}

}  // namespace skelmorph::io