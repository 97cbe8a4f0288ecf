#include "http_endpoint.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <thread>
#include <vector>

namespace lungstream::server {
namespace {

using Clock = std::chrono::steady_clock;

// Owns a file descriptor.
class Fd {
 public:
  Fd() = default;
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(Fd&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
  Fd& operator=(Fd&& other) noexcept {
    if (this != &other) {
      if (fd_ >= 0) ::close(fd_);
      fd_ = std::exchange(other.fd_, -1);
    }
    return *this;
  }
  int get() const { return fd_; }

 private:
  int fd_ = -1;
};

HttpResponse plain(int status, std::string reason, std::string body) {
  return {status, std::move(reason), "", std::move(body) + "\n", false};
}

std::string_view first_line(std::string_view head) {
  const std::size_t end = head.find('\n');
  std::string_view line = head.substr(0, end);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line;
}

// Where the head ends (just past the blank line), or npos.
std::size_t head_end(std::string_view data) {
  const std::size_t crlf = data.find("\r\n\r\n");
  const std::size_t lf = data.find("\n\n");
  if (crlf == std::string_view::npos && lf == std::string_view::npos) return std::string_view::npos;
  return crlf < lf ? crlf + 4 : lf + 2;
}

}  // namespace

std::string HttpResponse::serialize() const {
  std::string out = "HTTP/1.1 " + std::to_string(status) + " " + reason + "\r\n";
  out += "Content-Type: " +
         (content_type.empty() ? std::string("text/plain; charset=utf-8") : content_type) + "\r\n";
  out += "Content-Length: " + std::to_string(body.size()) + "\r\n";
  if (status == 405) out += "Allow: GET, HEAD\r\n";
  out += "Connection: close\r\n\r\n";
  if (!head_only) out += body;
  return out;
}

HttpResponse respond(std::string_view request_head,
                     const std::function<std::string()>& metrics_body,
                     const ReadinessCheck& not_ready) {
  // Request line: METHOD SP TARGET SP HTTP/1.x, single spaces (RFC 9112).
  const std::string_view line = first_line(request_head);
  const std::size_t a = line.find(' ');
  const std::size_t b = a == std::string_view::npos ? a : line.find(' ', a + 1);
  if (a == 0 || b == std::string_view::npos || b == a + 1 ||
      line.find(' ', b + 1) != std::string_view::npos)
    return plain(400, "Bad Request", "malformed request line");
  const std::string_view method = line.substr(0, a);
  std::string_view target = line.substr(a + 1, b - a - 1);
  const std::string_view version = line.substr(b + 1);
  if (!version.starts_with("HTTP/1.")) return plain(400, "Bad Request", "HTTP/1.x only");
  if (method != "GET" && method != "HEAD")
    return plain(405, "Method Not Allowed", "only GET and HEAD are served");
  target = target.substr(0, target.find('?'));
  const bool head_only = method == "HEAD";
  HttpResponse response;
  if (target == "/metrics") {
    response = {200, "OK", std::string(kPrometheusContentType), metrics_body(), head_only};
  } else if (target == "/healthz") {
    response = plain(200, "OK", "ok");
  } else if (target == "/readyz") {
    const std::string reason = not_ready ? not_ready() : std::string();
    response = reason.empty() ? plain(200, "OK", "ready")
                              : plain(503, "Service Unavailable", "not ready: " + reason);
  } else {
    return plain(404, "Not Found", "only /metrics, /healthz and /readyz are served");
  }
  response.head_only = head_only;
  return response;
}

bool is_loopback_address(std::string_view address) {
  in_addr parsed{};
  const std::string text(address);
  return inet_pton(AF_INET, text.c_str(), &parsed) == 1 && (ntohl(parsed.s_addr) >> 24) == 127;
}

namespace {

// One client connection: read the head, write the response, then drain
// what the client still sends for a moment before closing, so the kernel
// does not answer unread bytes with a reset that could destroy the response
// before the client reads it (an oversized request, say).
struct Connection {
  enum class State { reading, writing, draining };
  Fd fd;
  std::uint32_t peer = 0;  // IPv4 address, host order
  bool refusal = false;    // a 503 on its way out: holds no slot
  State state = State::reading;
  std::string data;  // the request so far, then the response
  std::size_t sent = 0, drained = 0;
  Clock::time_point deadline;
};

constexpr std::chrono::milliseconds kLinger{200};
constexpr std::size_t kMaxDrainBytes = 65536;
// After a failed poll (out of memory, say), before the next try.
constexpr std::chrono::milliseconds kPollErrorBackoff{50};

}  // namespace

struct MetricsEndpoint::Impl {
  Options options;
  std::function<std::string()> body;
  ReadinessCheck not_ready;
  Fd listener;
  std::atomic<bool> stopping{false};
  std::atomic<std::uint64_t> responses{0}, refused{0}, timeouts{0}, oversized{0};
  std::vector<Connection> connections;
  std::thread thread;

  void run() {
    std::vector<pollfd> polls;
    while (!stopping.load()) {
      polls.assign(1, pollfd{listener.get(), POLLIN, 0});
      Clock::time_point wake = Clock::now() + options.poll_interval;
      for (const Connection& c : connections) {
        polls.push_back({c.fd.get(), c.state == Connection::State::writing ? short(POLLOUT) : short(POLLIN), 0});
        wake = std::min(wake, c.deadline);
      }
      const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(wake - Clock::now());
      const int ready = ::poll(polls.data(), polls.size(),
                               static_cast<int>(std::max<std::int64_t>(0, wait.count()) + 1));
      if (ready < 0 && errno != EINTR) {
        std::this_thread::sleep_for(kPollErrorBackoff);  // never a busy spin
        continue;
      }
      const Clock::time_point now = Clock::now();
      // Connections first: accepting appends to the vector the polls index.
      for (std::size_t i = 0; i < connections.size(); ++i)
        if (polls[i + 1].revents != 0 || now >= connections[i].deadline) step(connections[i], now);
      std::erase_if(connections, [](const Connection& c) { return c.fd.get() < 0; });
      if ((polls[0].revents & POLLIN) != 0) accept_all(now);
    }
  }

  void accept_all(Clock::time_point now) {
    for (;;) {
      sockaddr_in address{};
      socklen_t length = sizeof address;
      Fd client(::accept4(listener.get(), reinterpret_cast<sockaddr*>(&address), &length,
                          SOCK_CLOEXEC | SOCK_NONBLOCK));
      if (client.get() < 0) return;
      Connection c;
      c.fd = std::move(client);
      c.peer = ntohl(address.sin_addr.s_addr);
      c.deadline = now + options.io_timeout;
      std::size_t serving = 0, from_peer = 0, refusing = 0;
      for (const Connection& other : connections) {
        (other.refusal ? refusing : serving) += 1;
        from_peer += !other.refusal && other.peer == c.peer;
      }
      if (serving < options.max_connections && from_peer < options.max_connections_per_peer) {
        connections.push_back(std::move(c));
        continue;
      }
      // Refused at once, never a wait; the 503 lingers like any response
      // unless so many are lingering already that it is only sent.
      refused.fetch_add(1);
      const HttpResponse busy = plain(503, "Service Unavailable", "too many connections");
      if (refusing >= options.max_connections) {
        const std::string bytes = busy.serialize();
        (void)::send(c.fd.get(), bytes.data(), bytes.size(), MSG_NOSIGNAL);
        continue;
      }
      c.refusal = true;
      respond_with(c, busy, now);
      if (c.fd.get() >= 0) connections.push_back(std::move(c));
    }
  }

  void respond_with(Connection& c, const HttpResponse& response, Clock::time_point now) {
    c.data = response.serialize();
    c.sent = 0;
    c.state = Connection::State::writing;
    c.deadline = now + options.io_timeout;
    responses.fetch_add(1);
    step(c, now);  // most responses fit the socket buffer at once
  }

  void close(Connection& c) { c.fd = Fd(); }

  void step(Connection& c, Clock::time_point now) {
    switch (c.state) {
      case Connection::State::reading:
        return read_head(c, now);
      case Connection::State::writing:
        return write_response(c, now);
      case Connection::State::draining:
        return drain(c, now);
    }
  }

  // Hands what the socket holds now to `take`, a chunk at a time, until it
  // is empty (true) or `take` says stop (false); a closed or failed
  // connection is closed (false).
  template <typename Take>
  bool read_available(Connection& c, Take take) {
    char buffer[4096];
    for (;;) {
      const ssize_t n = ::recv(c.fd.get(), buffer, sizeof buffer, 0);
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && errno == EAGAIN) return true;
      if (n <= 0) {  // the client went away
        close(c);
        return false;
      }
      if (!take(std::string_view(buffer, static_cast<std::size_t>(n)))) return false;
    }
  }

  void read_head(Connection& c, Clock::time_point now) {
    const bool waiting = read_available(c, [&](std::string_view chunk) {
      c.data.append(chunk);
      const std::size_t end = head_end(c.data);
      if (end != std::string::npos && end <= options.max_request_bytes) {
        respond_with(c, respond(std::string_view(c.data).substr(0, end), body, not_ready), now);
        return false;
      }
      if (c.data.size() > options.max_request_bytes) {
        oversized.fetch_add(1);
        respond_with(c, plain(431, "Request Header Fields Too Large", "request head too large"), now);
        return false;
      }
      return true;
    });
    if (waiting && now >= c.deadline) {
      timeouts.fetch_add(1);
      respond_with(c, plain(408, "Request Timeout", "request head not received in time"), now);
    }
  }

  void write_response(Connection& c, Clock::time_point now) {
    while (c.sent < c.data.size()) {
      const ssize_t n = ::send(c.fd.get(), c.data.data() + c.sent, c.data.size() - c.sent, MSG_NOSIGNAL);
      if (n > 0) {
        c.sent += static_cast<std::size_t>(n);
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      if (n < 0 && errno == EAGAIN) {
        if (now >= c.deadline) {
          timeouts.fetch_add(1);
          close(c);
        }
        return;
      }
      return close(c);
    }
    ::shutdown(c.fd.get(), SHUT_WR);
    c.state = Connection::State::draining;
    c.deadline = std::min(c.deadline, now + kLinger);
  }

  void drain(Connection& c, Clock::time_point now) {
    const bool open = read_available(c, [&](std::string_view chunk) {
      c.drained += chunk.size();
      if (c.drained <= kMaxDrainBytes) return true;
      close(c);
      return false;
    });
    if (open && now >= c.deadline) close(c);
  }
};

Result<std::unique_ptr<MetricsEndpoint>> MetricsEndpoint::start(
    const Options& options, std::function<std::string()> metrics_body, ReadinessCheck not_ready) {
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(options.port);
  if (inet_pton(AF_INET, options.address.c_str(), &address.sin_addr) != 1)
    return invalid_argument("metrics endpoint: '" + options.address + "' is not an IPv4 address");
  Fd listener(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0));
  const std::string where = options.address + ":" + std::to_string(options.port);
  if (listener.get() < 0)
    return io_error("metrics endpoint: socket: " + std::string(std::strerror(errno)));
  const int yes = 1;
  ::setsockopt(listener.get(), SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  if (::bind(listener.get(), reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0)
    return io_error("metrics endpoint: cannot bind " + where + ": " + std::strerror(errno));
  if (::listen(listener.get(), 64) != 0)
    return io_error("metrics endpoint: cannot listen on " + where + ": " + std::strerror(errno));
  sockaddr_in bound{};
  socklen_t length = sizeof bound;
  ::getsockname(listener.get(), reinterpret_cast<sockaddr*>(&bound), &length);

  auto impl = std::make_unique<Impl>();
  impl->options = options;
  impl->body = std::move(metrics_body);
  impl->not_ready = std::move(not_ready);
  impl->listener = std::move(listener);
  Impl* raw = impl.get();
  impl->thread = std::thread([raw] { raw->run(); });
  return std::unique_ptr<MetricsEndpoint>(
      new MetricsEndpoint(std::move(impl), ntohs(bound.sin_port)));
}

MetricsEndpoint::MetricsEndpoint(std::unique_ptr<Impl> impl, std::uint16_t port)
    : impl_(std::move(impl)), port_(port) {}

MetricsEndpoint::~MetricsEndpoint() {
  impl_->stopping = true;
  if (impl_->thread.joinable()) impl_->thread.join();
}

std::uint64_t MetricsEndpoint::requests_served() const { return impl_->responses.load(); }

MetricsEndpoint::Counters MetricsEndpoint::counters() const {
  return {impl_->responses.load(), impl_->refused.load(), impl_->timeouts.load(),
          impl_->oversized.load()};
}

}  // namespace lungstream::server
