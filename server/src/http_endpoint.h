// The metrics endpoint: a deliberately small HTTP/1.1 responder that serves
// GET (and HEAD) /metrics on its own thread, one connection at a time, and
// closes each connection after one response.
//
// Contract: safe against hostile clients. A request head is read up to
// max_request_bytes (then 431), for at most io_timeout (then 408); anything
// but GET/HEAD is 405, any other path 404, a malformed request line 400. The
// thread polls with poll_interval, so the destructor returns within about
// that long. The handler is called on the endpoint's thread and must be
// thread-safe; it is called only for GET/HEAD /metrics.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "lungstream/result.h"

namespace lungstream::server {

struct HttpResponse {
  int status = 200;
  std::string reason;        // "OK", "Not Found", ...
  std::string content_type;  // empty: text/plain
  std::string body;
  bool head_only = false;  // HEAD: headers (with the body's length) but no body
  // The whole response, with Content-Length and Connection: close.
  std::string serialize() const;
};

inline constexpr std::string_view kPrometheusContentType =
    "text/plain; version=0.0.4; charset=utf-8";

// The response to one request head (the bytes up to and including the blank
// line). metrics_body makes the 200's body. Pure: no I/O.
HttpResponse respond(std::string_view request_head,
                     const std::function<std::string()>& metrics_body);

class MetricsEndpoint {
 public:
  struct Options {
    std::string address = "0.0.0.0";  // IPv4
    std::uint16_t port = 0;           // 0: an ephemeral port (see port())
    std::size_t max_request_bytes = 8192;
    std::chrono::milliseconds io_timeout{2000};
    std::chrono::milliseconds poll_interval{100};
  };

  // Binds, listens and starts the thread. Errors: invalid_argument for an
  // address that is not IPv4; io when the socket cannot be bound (port in use).
  static Result<std::unique_ptr<MetricsEndpoint>> start(const Options& options,
                                                        std::function<std::string()> metrics_body);
  ~MetricsEndpoint();
  MetricsEndpoint(const MetricsEndpoint&) = delete;
  MetricsEndpoint& operator=(const MetricsEndpoint&) = delete;

  std::uint16_t port() const { return port_; }
  std::uint64_t requests_served() const;

 private:
  struct Impl;
  explicit MetricsEndpoint(std::unique_ptr<Impl> impl, std::uint16_t port);
  std::unique_ptr<Impl> impl_;
  std::uint16_t port_ = 0;
};

}  // namespace lungstream::server
