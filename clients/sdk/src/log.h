// The SDK's log: every message goes to the application's handler
// (set_log_handler / lungstream_set_log_callback), never to stdout or stderr.
// While a handler is set, Cyclone DDS's process-wide log is routed to it too
// (and given back to Cyclone's default when it is removed); protobuf's goes
// to it at debug; Cyclone's error lines can be captured on one thread to
// explain a failure.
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

// From the first client or discovery on, protobuf's log (its complaints
// about a hostile peer's strings) goes to the handler at debug, or nowhere,
// never to stderr. Process-wide, and kept: other protobuf users in the
// process are routed too.
void quiet_protobuf();

// While alive, Cyclone's warning and error lines on this thread are kept
// (as well as logged), so a failed DDS call can say what Cyclone objected to
// (a setting, a file). Cyclone's log is routed here meanwhile even without a
// handler.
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
