// The log handler, its level, and the routing of Cyclone's and protobuf's logs.
#include "log.h"

#include <dds/dds.h>
#include <google/protobuf/stubs/logging.h>

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <utility>

namespace lungstream::sdk::log {
namespace {

std::atomic<int> min_level{static_cast<int>(LogLevel::off)};

// The handler, and who is calling it: removing it waits until no call of it
// is in flight, so what it uses may be freed at once.
std::mutex handler_mutex;
std::condition_variable handler_done;
std::shared_ptr<const LogHandler> handler;  // guarded by handler_mutex
thread_local bool inside_handler = false;

// Cyclone's process-wide log sink points here while a handler is set, or
// while a CycloneCapture needs it (counted).
std::mutex routing_mutex;
bool routed_for_handler = false;
int captures = 0;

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
  if (enabled(LogLevel::debug))
    write(LogLevel::debug, fmt::format("protobuf ({}:{}): {}", file, line, message));
}

// Points Cyclone's sink here when something needs it, back to Cyclone's
// default when nothing does (a host that uses Cyclone itself keeps its log).
// Called with routing_mutex held.
void update_routing(bool was_routed) {
  const bool route = routed_for_handler || captures > 0;
  if (route == was_routed) return;
  dds_set_log_sink(route ? &cyclone_sink : nullptr, nullptr);
}

}  // namespace

bool enabled(LogLevel level) {
  return level != LogLevel::off &&
         static_cast<int>(level) >= min_level.load(std::memory_order_relaxed);
}

void write(LogLevel level, const std::string& message) noexcept {
  std::shared_ptr<const LogHandler> h;
  {
    const std::lock_guard lock(handler_mutex);
    h = handler;
  }
  if (!h) return;
  inside_handler = true;
  try {
    (*h)(level, message);
  } catch (...) {  // the application's handler failed: nowhere left to say so
  }
  inside_handler = false;
  const std::lock_guard lock(handler_mutex);
  h.reset();
  handler_done.notify_all();
}

void quiet_protobuf() {
  static std::once_flag once;
  std::call_once(once, [] { google::protobuf::SetLogHandler(&protobuf_sink); });
}

CycloneCapture::CycloneCapture() : outer_(capture) {
  capture = this;
  const std::lock_guard lock(routing_mutex);
  const bool was = routed_for_handler || captures > 0;
  ++captures;
  update_routing(was);
}

CycloneCapture::~CycloneCapture() {
  capture = outer_;
  const std::lock_guard lock(routing_mutex);
  const bool was = routed_for_handler || captures > 0;
  --captures;
  update_routing(was);
}

void CycloneCapture::append(const std::string& line) {
  if (!text_.empty()) text_ += "; ";
  text_ += line;
}

}  // namespace lungstream::sdk::log

namespace lungstream::sdk {

void set_log_handler(LogHandler handler, LogLevel level) {
  const bool set = static_cast<bool>(handler);
  auto next = set ? std::make_shared<const LogHandler>(std::move(handler)) : nullptr;
  {
    const std::lock_guard lock(log::routing_mutex);
    const bool was = log::routed_for_handler || log::captures > 0;
    log::routed_for_handler = set;
    log::update_routing(was);
  }
  log::min_level.store(static_cast<int>(set ? level : LogLevel::off), std::memory_order_relaxed);
  std::unique_lock lock(log::handler_mutex);
  std::shared_ptr<const LogHandler> old = std::exchange(log::handler, std::move(next));
  // From inside the old handler itself, waiting would be waiting for oneself.
  if (!log::inside_handler) log::handler_done.wait(lock, [&] { return old.use_count() <= 1; });
}

}  // namespace lungstream::sdk
