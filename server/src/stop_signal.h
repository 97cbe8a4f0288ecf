// Clean shutdown on SIGINT and SIGTERM: the handlers (installed with
// sigaction) set an atomic flag and write one byte to a self-pipe, so a
// thread sleeping in sleep_until() wakes at once, whichever thread the kernel
// delivered the signal to.
//
// This is the one piece of process-global state the server keeps (a signal
// handler can reach nothing else); install() may be called once per process.
#pragma once

#include <chrono>

#include "lungstream/result.h"

namespace lungstream::server {

class StopSignal {
 public:
  // Installs the handlers. Error (io): the pipe or sigaction failed, or the
  // handlers are installed already.
  static Result<StopSignal> install();
  ~StopSignal();  // restores the previous handlers
  StopSignal(StopSignal&& other) noexcept;
  StopSignal& operator=(StopSignal&&) = delete;
  StopSignal(const StopSignal&) = delete;
  StopSignal& operator=(const StopSignal&) = delete;

  // A signal arrived or request() was called.
  bool requested() const;
  // The number of the signal that arrived (0 for none or request()).
  int signal_number() const;
  // Stops as a signal would (for --duration-s and tests). Async-signal-safe.
  void request();
  // Sleeps until `deadline` on the steady clock or until a stop is requested,
  // whichever is first. Returns false when a stop was requested.
  bool sleep_until(std::chrono::steady_clock::time_point deadline) const;

 private:
  StopSignal() = default;
  bool owner_ = false;
};

}  // namespace lungstream::server
