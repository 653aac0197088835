#include "work.h"

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

namespace skelmorph::python {

void runReleased(const std::function<void(PythonInterrupter&)>& work) {
  PythonInterrupter interrupter;
  std::exception_ptr failure;
  std::mutex m;
  std::condition_variable cv;
  bool done = false, signalled = false;
  {
    py::gil_scoped_release release;
    std::thread worker([&] {
      try {
        work(interrupter);
      } catch (...) {
        failure = std::current_exception();
      }
      std::lock_guard<std::mutex> lock(m);
      done = true;
      cv.notify_all();
    });
    std::unique_lock<std::mutex> lock(m);
    while (!done) {
      if (cv.wait_for(lock, std::chrono::milliseconds(50), [&] { return done; })) break;
      lock.unlock();
      {
        py::gil_scoped_acquire acquire;
        // Runs the Python signal handlers (on the main thread only): Ctrl-C's raises.
        if (!signalled && PyErr_CheckSignals() != 0) {
          signalled = true;
          interrupter.requestStop();
        }
      }
      lock.lock();
    }
    lock.unlock();
    worker.join();
  }
  if (signalled && failure) {
    // The work stopped (or failed) after the signal: the library's error is raised, and
    // io::Interrupted becomes KeyboardInterrupt("interrupted") (module.cpp); no file is left.
    PyErr_Clear();
    std::rethrow_exception(failure);
  }
  if (signalled) {
    // The work had passed its last poll and finished: its files are whole. A Ctrl-C is not
    // lost: pending again, Python raises it (a KeyboardInterrupt without a message) once the
    // call has returned. Another handler's exception (SystemExit, ...) is raised as it is.
    if (!PyErr_ExceptionMatches(PyExc_KeyboardInterrupt)) throw py::error_already_set();
    PyErr_Clear();
    PyErr_SetInterrupt();
    return;
  }
  if (failure) std::rethrow_exception(failure);
}

}  // namespace skelmorph::python
