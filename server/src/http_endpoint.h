// The metrics endpoint: a deliberately small HTTP/1.1 responder that serves
// GET (and HEAD) /metrics, /healthz and /readyz on its own thread, up to max_connections at once
// (one poll loop, non-blocking sockets), and closes each connection after one
// response. It binds loopback unless told otherwise.
//
// Contract: safe against hostile clients. A request head is read up to
// max_request_bytes (then 431), and a connection lives at most io_timeout
// from its accept for its request and as long again for the response (a
// head not complete in time gets 408; slow or silent clients hold a slot no
// longer than that); a connection beyond max_connections, or beyond
// max_connections_per_peer from one address, gets 503 at once (then its
// request is drained briefly, so no reset destroys the 503);
// anything but GET/HEAD is 405, any other path 404, a malformed request line
// 400. Every refusal is counted (counters()). The thread polls with at most
// poll_interval, so the destructor returns within about that long. The
// handler is called on the endpoint's thread and must be thread-safe; it is
// called only for GET/HEAD /metrics. /healthz is 200 while the thread runs
// (the process is up); /readyz is 200 when the readiness check returns an
// empty reason and 503 with the reason otherwise (no check: always 200).
// Nothing here touches the frame loop.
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

// What /readyz asks: empty when ready, else why not (one line).
using ReadinessCheck = std::function<std::string()>;

// The response to one request head (the bytes up to and including the blank
// line). metrics_body makes /metrics' body. Pure: no I/O.
HttpResponse respond(std::string_view request_head,
                     const std::function<std::string()>& metrics_body,
                     const ReadinessCheck& not_ready = {});

// Whether an IPv4 address in dotted form is on the loopback net (127/8).
bool is_loopback_address(std::string_view address);

class MetricsEndpoint {
 public:
  struct Options {
    std::string address = "127.0.0.1";  // IPv4
    std::uint16_t port = 0;             // 0: an ephemeral port (see port())
    std::size_t max_request_bytes = 8192;
    std::size_t max_connections = 32;
    std::size_t max_connections_per_peer = 8;  // one client cannot hold every slot
    std::chrono::milliseconds io_timeout{2000};
    std::chrono::milliseconds poll_interval{100};
  };

  // What the endpoint served and refused so far.
  struct Counters {
    std::uint64_t responses = 0;            // every response sent, errors included
    std::uint64_t connections_refused = 0;  // 503: max_connections (or per peer) were open
    std::uint64_t timeouts = 0;             // 408 or a response not taken in time
    std::uint64_t oversized = 0;            // 431
  };

  // Binds, listens and starts the thread. Errors: invalid_argument for an
  // address that is not IPv4; io when the socket cannot be bound (port in use).
  static Result<std::unique_ptr<MetricsEndpoint>> start(const Options& options,
                                                        std::function<std::string()> metrics_body,
                                                        ReadinessCheck not_ready = {});
  ~MetricsEndpoint();
  MetricsEndpoint(const MetricsEndpoint&) = delete;
  MetricsEndpoint& operator=(const MetricsEndpoint&) = delete;

  std::uint16_t port() const { return port_; }
  std::uint64_t requests_served() const;
  Counters counters() const;

 private:
  struct Impl;
  explicit MetricsEndpoint(std::unique_ptr<Impl> impl, std::uint16_t port);
  std::unique_ptr<Impl> impl_;
  std::uint16_t port_ = 0;
};

}  // namespace lungstream::server
