// Child processes for the multi-process tests and benchmarks: spawn a program
// with its output in a log file, signal it, wait for it with a deadline. A
// Process still running when it goes is killed, so a failing test leaves no
// server behind.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace lungstream::testing {

class Process {
 public:
  // Starts argv[0] with the given arguments and this process's environment;
  // stdout and stderr go to log_path. Throws std::runtime_error if it cannot.
  static Process spawn(const std::vector<std::string>& argv, const std::string& log_path);

  Process(Process&& other) noexcept;
  Process& operator=(Process&& other) noexcept;
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;
  ~Process();

  pid_t pid() const { return pid_; }
  void signal(int signal_number) const;
  // The exit code, or 128 + the signal that ended it; nullopt when it is
  // still running at the deadline (it is left running).
  std::optional<int> wait(std::chrono::milliseconds timeout);
  bool running();  // false for a moved-from Process
  const std::string& log_path() const { return log_path_; }

 private:
  Process(pid_t pid, std::string log_path) : pid_(pid), log_path_(std::move(log_path)) {}
  void kill_and_reap();
  pid_t pid_ = -1;
  std::string log_path_;
  std::optional<int> status_;
};

// The whole file, or "" when it cannot be read.
std::string read_file(const std::string& path);

}  // namespace lungstream::testing
