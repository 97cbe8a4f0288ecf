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

// Waits for fd to be ready for `events` in slices, so a stop is seen promptly.
// Returns false on timeout, stop or error.
bool wait_for(int fd, short events, Clock::time_point deadline, std::chrono::milliseconds slice,
              const std::atomic<bool>& stopping) {
  while (!stopping.load()) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) return false;
    pollfd p{fd, events, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(std::min(left, slice).count()));
    if (ready > 0) return (p.revents & (events | POLLHUP | POLLERR)) != 0;
    if (ready < 0 && errno != EINTR) return false;
  }
  return false;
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
                     const std::function<std::string()>& metrics_body) {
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
  if (target != "/metrics") return plain(404, "Not Found", "only /metrics is served");
  HttpResponse ok{200, "OK", std::string(kPrometheusContentType), metrics_body(), method == "HEAD"};
  return ok;
}

struct MetricsEndpoint::Impl {
  Options options;
  std::function<std::string()> body;
  Fd listener;
  std::atomic<bool> stopping{false};
  std::atomic<std::uint64_t> served{0};
  std::thread thread;

  void run() {
    while (!stopping.load()) {
      pollfd p{listener.get(), POLLIN, 0};
      const int ready = ::poll(&p, 1, static_cast<int>(options.poll_interval.count()));
      if (ready <= 0) continue;
      Fd client(::accept4(listener.get(), nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK));
      if (client.get() < 0) continue;
      serve(client.get());
    }
  }

  void serve(int fd) {
    const Clock::time_point deadline = Clock::now() + options.io_timeout;
    std::string data;
    std::size_t end = std::string::npos;
    HttpResponse response;
    char buffer[4096];
    while (true) {
      if (!wait_for(fd, POLLIN, deadline, options.poll_interval, stopping)) {
        if (stopping.load()) return;
        response = plain(408, "Request Timeout", "request head not received in time");
        break;
      }
      const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
      if (n < 0 && (errno == EAGAIN || errno == EINTR)) continue;
      if (n <= 0) return;  // the client went away
      data.append(buffer, static_cast<std::size_t>(n));
      end = head_end(data);
      if (end != std::string::npos && end <= options.max_request_bytes) {
        response = respond(std::string_view(data).substr(0, end), body);
        break;
      }
      if (data.size() > options.max_request_bytes) {
        response = plain(431, "Request Header Fields Too Large", "request head too large");
        break;
      }
    }
    send_all(fd, response.serialize(), deadline);
    served.fetch_add(1);
    finish(fd, deadline);
  }

  void send_all(int fd, const std::string& bytes, Clock::time_point deadline) {
    std::size_t sent = 0;
    while (sent < bytes.size()) {
      const ssize_t n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
      if (n > 0) {
        sent += static_cast<std::size_t>(n);
        continue;
      }
      if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
        if (!wait_for(fd, POLLOUT, deadline, options.poll_interval, stopping)) return;
        continue;
      }
      return;
    }
  }

  // Half-closes and reads what the client still sends for a moment, so the
  // kernel does not answer unread bytes with a reset that could destroy the
  // response before the client reads it (an oversized request, say).
  void finish(int fd, Clock::time_point deadline) {
    ::shutdown(fd, SHUT_WR);
    const Clock::time_point linger =
        std::min(deadline, Clock::now() + std::chrono::milliseconds(200));
    char buffer[4096];
    std::size_t drained = 0;
    while (drained < 65536 && wait_for(fd, POLLIN, linger, options.poll_interval, stopping)) {
      const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
      if (n < 0 && (errno == EAGAIN || errno == EINTR)) continue;
      if (n <= 0) break;
      drained += static_cast<std::size_t>(n);
    }
  }
};

Result<std::unique_ptr<MetricsEndpoint>> MetricsEndpoint::start(
    const Options& options, std::function<std::string()> metrics_body) {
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
  if (::listen(listener.get(), 8) != 0)
    return io_error("metrics endpoint: cannot listen on " + where + ": " + std::strerror(errno));
  sockaddr_in bound{};
  socklen_t length = sizeof bound;
  ::getsockname(listener.get(), reinterpret_cast<sockaddr*>(&bound), &length);

  auto impl = std::make_unique<Impl>();
  impl->options = options;
  impl->body = std::move(metrics_body);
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

std::uint64_t MetricsEndpoint::requests_served() const { return impl_->served.load(); }

}  // namespace lungstream::server
