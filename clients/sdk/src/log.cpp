// The log handler, its level, and the routing of Cyclone's and protobuf's logs.
#include "log.h"

#include <dds/dds.h>
#include <google/protobuf/stubs/logging.h>

#include <atomic>
#include <memory>
#include <mutex>

namespace lungstream::sdk::log {
namespace {

std::atomic<int> min_level{static_cast<int>(LogLevel::off)};
std::mutex handler_mutex;
std::shared_ptr<const LogHandler> handler;  // guarded by handler_mutex
thread_local CycloneCapture* capture = nullptr;

std::string trimmed(const char* text, std::size_t size) {
  std::string s(text, size);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  return s;
}

void cyclone_sink(void*, const dds_log_data_t* data) {
  const LogLevel level = (data->priority & (DDS_LC_FATAL | DDS_LC_ERROR)) != 0 ? LogLevel::error
                         : (data->priority & DDS_LC_WARNING) != 0              ? LogLevel::warn
                                                                               : LogLevel::debug;
  try {
    const std::string line = trimmed(data->message, data->size);
    if (capture != nullptr && level >= LogLevel::warn) capture->append(line);
    if (enabled(level)) write(level, "cyclonedds: " + line);
  } catch (...) {  // never into Cyclone's C
  }
}

// Hostile strings (invalid UTF-8) make protobuf log; a peer must not be
// able to flood the application's log, so these go to debug.
void protobuf_sink(google::protobuf::LogLevel, const char* file, int line,
                   const std::string& message) {
  if (enabled(LogLevel::debug)) write(LogLevel::debug, fmt::format("protobuf ({}:{}): {}", file, line, message));
}

}  // namespace

bool enabled(LogLevel level) {
  return level != LogLevel::off && static_cast<int>(level) >= min_level.load(std::memory_order_relaxed);
}

void write(LogLevel level, const std::string& message) noexcept {
  std::shared_ptr<const LogHandler> h;
  {
    const std::lock_guard lock(handler_mutex);
    h = handler;
  }
  if (!h) return;
  try {
    (*h)(level, message);
  } catch (...) {  // the application's handler failed: nowhere left to say so
  }
}

void route_library_logs() {
  static std::once_flag once;
  std::call_once(once, [] {
    dds_set_log_sink(&cyclone_sink, nullptr);
    google::protobuf::SetLogHandler(&protobuf_sink);
  });
}

CycloneCapture::CycloneCapture() : outer_(capture) { capture = this; }
CycloneCapture::~CycloneCapture() { capture = outer_; }

void CycloneCapture::append(const std::string& line) {
  if (!text_.empty()) text_ += "; ";
  text_ += line;
}

}  // namespace lungstream::sdk::log

namespace lungstream::sdk {

void set_log_handler(LogHandler handler, LogLevel level) {
  const LogLevel effective = handler ? level : LogLevel::off;
  auto next = handler ? std::make_shared<const LogHandler>(std::move(handler)) : nullptr;
  {
    const std::lock_guard lock(log::handler_mutex);
    log::handler = std::move(next);
  }
  log::min_level.store(static_cast<int>(effective), std::memory_order_relaxed);
  log::route_library_logs();
}

}  // namespace lungstream::sdk
