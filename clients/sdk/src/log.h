// The SDK's log: every message goes to the application's handler
// (set_log_handler / lungstream_set_log_callback), never to stdout or stderr.
// Cyclone DDS's and protobuf's process-wide logs are routed here too, and
// Cyclone's error lines can be captured on one thread to explain a failure.
#pragma once

#include <fmt/format.h>

#include <string>
#include <utility>

#include "lungstream/sdk/client.h"

namespace lungstream::sdk::log {

bool enabled(LogLevel level);
// Hands the message to the handler; an exception from it is swallowed.
void write(LogLevel level, const std::string& message) noexcept;

template <class... Args>
void at(LogLevel level, fmt::format_string<Args...> format, Args&&... args) noexcept {
  if (!enabled(level)) return;
  try {
    write(level, fmt::format(format, std::forward<Args>(args)...));
  } catch (...) {  // formatting ran out of memory: the message is lost, nothing else
  }
}
template <class... Args>
void debug(fmt::format_string<Args...> f, Args&&... a) noexcept {
  at(LogLevel::debug, f, std::forward<Args>(a)...);
}
template <class... Args>
void info(fmt::format_string<Args...> f, Args&&... a) noexcept {
  at(LogLevel::info, f, std::forward<Args>(a)...);
}
template <class... Args>
void warn(fmt::format_string<Args...> f, Args&&... a) noexcept {
  at(LogLevel::warn, f, std::forward<Args>(a)...);
}
template <class... Args>
void error(fmt::format_string<Args...> f, Args&&... a) noexcept {
  at(LogLevel::error, f, std::forward<Args>(a)...);
}

// Routes Cyclone's and protobuf's logs here (once per process; later calls
// do nothing).
void route_library_logs();

// While alive, Cyclone's warning and error lines on this thread are kept
// (as well as logged), so a failed DDS call can say what Cyclone objected to
// (a setting, a file).
class CycloneCapture {
 public:
  CycloneCapture();
  ~CycloneCapture();
  CycloneCapture(const CycloneCapture&) = delete;
  CycloneCapture& operator=(const CycloneCapture&) = delete;
  // The lines, joined with "; " (empty if none).
  const std::string& text() const { return text_; }
  void append(const std::string& line);

 private:
  CycloneCapture* outer_;
  std::string text_;
};

}  // namespace lungstream::sdk::log
