#include "stop_signal.h"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <ctime>

namespace lungstream::server {
namespace {

// Shared with the signal handler, which can see nothing else.
std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
std::atomic<int> g_wake_write_fd{-1};
int g_wake_read_fd = -1;
std::atomic<bool> g_installed{false};
struct sigaction g_previous_int {};
struct sigaction g_previous_term {};

void wake() {
  const int fd = g_wake_write_fd.load();
  if (fd < 0) return;
  const char byte = 1;
  // A full pipe already holds a wake-up; nothing to do about a failure here.
  [[maybe_unused]] const ssize_t n = ::write(fd, &byte, 1);
}

extern "C" void on_stop_signal(int number) {
  const int saved_errno = errno;
  g_signal.store(number);
  g_stop.store(true);
  wake();
  errno = saved_errno;
}

}  // namespace

Result<StopSignal> StopSignal::install() {
  if (g_installed.exchange(true)) return io_error("stop signal handlers are installed already");
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC | O_NONBLOCK) != 0) {
    g_installed = false;
    return io_error(std::string("pipe2: ") + std::strerror(errno));
  }
  g_wake_read_fd = fds[0];
  g_wake_write_fd = fds[1];
  g_stop = false;
  g_signal = 0;
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;  // other threads' system calls carry on; we poll the pipe
  // From here the destructor of `stop` undoes whatever was done.
  StopSignal stop;
  stop.owner_ = true;
  if (sigaction(SIGINT, &action, &g_previous_int) != 0 ||
      sigaction(SIGTERM, &action, &g_previous_term) != 0)
    return io_error(std::string("sigaction: ") + std::strerror(errno));
  return stop;
}

StopSignal::StopSignal(StopSignal&& other) noexcept : owner_(other.owner_) { other.owner_ = false; }

StopSignal::~StopSignal() {
  if (!owner_) return;
  sigaction(SIGINT, &g_previous_int, nullptr);
  sigaction(SIGTERM, &g_previous_term, nullptr);
  const int write_fd = g_wake_write_fd.exchange(-1);
  ::close(write_fd);
  ::close(g_wake_read_fd);
  g_wake_read_fd = -1;
  g_installed = false;
}

bool StopSignal::requested() const { return g_stop.load(); }
int StopSignal::signal_number() const { return g_signal.load(); }

void StopSignal::request() {
  g_stop.store(true);
  wake();
}

bool StopSignal::sleep_until(std::chrono::steady_clock::time_point deadline) const {
  using namespace std::chrono;
  while (!g_stop.load()) {
    const auto left = deadline - steady_clock::now();
    if (left <= nanoseconds::zero()) return true;
    const auto ns = duration_cast<nanoseconds>(left).count();
    const timespec timeout{static_cast<time_t>(ns / 1'000'000'000),
                           static_cast<long>(ns % 1'000'000'000)};
    pollfd fd{g_wake_read_fd, POLLIN, 0};
    // ppoll, not poll: a millisecond timeout would jitter a 60 Hz clock.
    const int ready = ::ppoll(&fd, 1, &timeout, nullptr);
    if (ready > 0) {
      char drain[64];
      while (::read(g_wake_read_fd, drain, sizeof drain) > 0) {
      }
    }
  }
  return false;
}

}  // namespace lungstream::server
