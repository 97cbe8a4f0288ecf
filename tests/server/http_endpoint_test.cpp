// The metrics endpoint through a real socket, with friendly and hostile
// clients. Labelled `untrusted`.
#include "http_endpoint.h"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <string>
#include <vector>

namespace lungstream::server {
namespace {

// Connects to 127.0.0.1:port, sends `request`, reads until the server closes.
std::string exchange(std::uint16_t port, const std::string& request) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  EXPECT_GE(fd, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(port);
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  timeval timeout{10, 0};  // a broken server fails the test instead of hanging it
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  EXPECT_EQ(::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address), 0);
  std::size_t sent = 0;
  while (sent < request.size()) {
    const ssize_t n = ::send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += static_cast<std::size_t>(n);
  }
  std::string response;
  char buffer[4096];
  while (true) {
    const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
    if (n <= 0) break;
    response.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return response;
}

std::string status_line(const std::string& response) {
  return response.substr(0, response.find("\r\n"));
}

class MetricsEndpointTest : public ::testing::Test {
 protected:
  void SetUp() override {
    MetricsEndpoint::Options options;
    options.address = "127.0.0.1";
    options.port = 0;  // ephemeral: tests run in parallel
    options.max_request_bytes = 1024;
    options.io_timeout = std::chrono::milliseconds(500);
    auto started = MetricsEndpoint::start(options, [] {
      return std::string(
          "# TYPE lungstream_server_frames_published_total counter\n"
          "lungstream_server_frames_published_total 42\n");
    });
    ASSERT_TRUE(started) << started.error().message;
    endpoint_ = std::move(started).value();
  }
  std::unique_ptr<MetricsEndpoint> endpoint_;
};

TEST_F(MetricsEndpointTest, GetMetricsIs200WithThePrometheusContentType) {
  const std::string r = exchange(endpoint_->port(), "GET /metrics HTTP/1.1\r\nHost: x\r\n\r\n");
  EXPECT_EQ(status_line(r), "HTTP/1.1 200 OK");
  EXPECT_NE(r.find("\r\nContent-Type: text/plain; version=0.0.4; charset=utf-8\r\n"),
            std::string::npos);
  EXPECT_NE(r.find("\r\nContent-Length: "), std::string::npos);
  EXPECT_NE(r.find("\r\n\r\n# TYPE lungstream_server_frames_published_total counter\n"
                   "lungstream_server_frames_published_total 42\n"),
            std::string::npos);
  // A query string and bare LF line ends are fine; so is a second request.
  EXPECT_EQ(status_line(exchange(endpoint_->port(), "GET /metrics?x=1 HTTP/1.0\n\n")),
            "HTTP/1.1 200 OK");
  EXPECT_EQ(endpoint_->requests_served(), 2u);
}

TEST_F(MetricsEndpointTest, HeadHasNoBody) {
  const std::string r = exchange(endpoint_->port(), "HEAD /metrics HTTP/1.1\r\n\r\n");
  EXPECT_EQ(status_line(r), "HTTP/1.1 200 OK");
  EXPECT_EQ(r.substr(r.find("\r\n\r\n") + 4), "");
}

TEST_F(MetricsEndpointTest, OtherPathsAre404AndOtherMethods405) {
  EXPECT_EQ(status_line(exchange(endpoint_->port(), "GET / HTTP/1.1\r\n\r\n")),
            "HTTP/1.1 404 Not Found");
  EXPECT_EQ(status_line(exchange(endpoint_->port(), "GET /metricsx HTTP/1.1\r\n\r\n")),
            "HTTP/1.1 404 Not Found");
  const std::string post =
      exchange(endpoint_->port(), "POST /metrics HTTP/1.1\r\nContent-Length: 0\r\n\r\n");
  EXPECT_EQ(status_line(post), "HTTP/1.1 405 Method Not Allowed");
  EXPECT_NE(post.find("\r\nAllow: GET, HEAD\r\n"), std::string::npos);
}

TEST_F(MetricsEndpointTest, MalformedRequestsAre400) {
  for (const char* request :
       {"GARBAGE\r\n\r\n", "GET /metrics\r\n\r\n", "GET  /metrics HTTP/1.1\r\n\r\n",
        "GET /metrics HTTP/2\r\n\r\n", "\r\n\r\n", "GET /metrics HTTP/1.1 extra\r\n\r\n"})
    EXPECT_EQ(status_line(exchange(endpoint_->port(), request)), "HTTP/1.1 400 Bad Request")
        << request;
}

TEST_F(MetricsEndpointTest, OversizedRequestsAre431) {
  const std::string huge = "GET /metrics HTTP/1.1\r\nX-Junk: " + std::string(64 * 1024, 'a');
  EXPECT_EQ(status_line(exchange(endpoint_->port(), huge)),
            "HTTP/1.1 431 Request Header Fields Too Large");
  // A complete head that is merely too long is refused the same way.
  EXPECT_EQ(status_line(exchange(endpoint_->port(), "GET /metrics HTTP/1.1\r\nX: " +
                                                        std::string(2000, 'b') + "\r\n\r\n")),
            "HTTP/1.1 431 Request Header Fields Too Large");
  // And the endpoint still serves afterwards.
  EXPECT_EQ(status_line(exchange(endpoint_->port(), "GET /metrics HTTP/1.1\r\n\r\n")),
            "HTTP/1.1 200 OK");
}

TEST_F(MetricsEndpointTest, ASilentClientTimesOutWith408) {
  EXPECT_EQ(status_line(exchange(endpoint_->port(), "GET /metr")), "HTTP/1.1 408 Request Timeout");
}

TEST_F(MetricsEndpointTest, BinaryJunkIsAnsweredNotCrashedOn) {
  std::string junk;
  for (int i = 0; i < 900; ++i) junk += static_cast<char>((i * 131 + 7) % 256);
  junk += "\r\n\r\n";
  const std::string r = exchange(endpoint_->port(), junk);
  EXPECT_EQ(r.substr(0, 9), "HTTP/1.1 ");
}

// A connected socket that sends nothing (or what the test drips into it),
// from 127.0.0.1 or the loopback address `from` (host order).
int connect_silently(std::uint16_t port, std::uint32_t from = INADDR_LOOPBACK) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in source{};
  source.sin_family = AF_INET;
  source.sin_addr.s_addr = htonl(from);
  EXPECT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&source), sizeof source), 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(port);
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  EXPECT_EQ(::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address), 0);
  return fd;
}

// An endpoint serving "up 1" whose slow clients may hold their slot for a
// whole minute, so only the bounds under test end a connection.
std::unique_ptr<MetricsEndpoint> patient_endpoint(MetricsEndpoint::Options options = {}) {
  options.io_timeout = std::chrono::seconds(60);
  auto endpoint = MetricsEndpoint::start(options, [] { return std::string("up 1\n"); });
  EXPECT_TRUE(endpoint) << endpoint.error().message;
  return endpoint ? std::move(endpoint).value() : nullptr;
}

TEST(MetricsEndpoint, TenSlowClientsDoNotSilenceMetrics) {
  // A scrape must not queue behind slow clients (the exchange gives up after 10 s).
  const auto endpoint = patient_endpoint();
  ASSERT_TRUE(endpoint);
  const std::uint16_t port = endpoint->port();
  std::vector<int> slow;
  // Ten clients, each from an address of its own (the per-peer cap is not what is tested).
  for (std::uint32_t i = 0; i < 10; ++i) slow.push_back(connect_silently(port, INADDR_LOOPBACK + 1 + i));
  for (std::size_t i = 0; i < 5; ++i) ASSERT_EQ(::send(slow[i], "G", 1, MSG_NOSIGNAL), 1);  // one byte, then quiet
  for (int round = 0; round < 3; ++round) {
    const std::string response = exchange(port, "GET /metrics HTTP/1.1\r\n\r\n");
    EXPECT_EQ(status_line(response), "HTTP/1.1 200 OK") << "round " << round;
    EXPECT_NE(response.find("up 1"), std::string::npos);
    for (std::size_t i = 0; i < 5; ++i) (void)::send(slow[i], "E", 1, MSG_NOSIGNAL);
  }
  for (const int fd : slow) ::close(fd);
}

TEST(MetricsEndpoint, BeyondMaxConnectionsAClientGets503AtOnce) {
  MetricsEndpoint::Options options;
  options.max_connections = 4;
  const auto endpoint = patient_endpoint(options);
  ASSERT_TRUE(endpoint);
  std::vector<int> slow;
  for (std::uint32_t i = 0; i < 4; ++i)
    slow.push_back(connect_silently(endpoint->port(), INADDR_LOOPBACK + 1 + i));
  // The four are accepted before the fifth arrives (accept runs in order).
  // Its request is large and never read: the 503 must still arrive whole
  // (closing on unread bytes would send a reset that can destroy it).
  const std::string request = "GET /metrics HTTP/1.1\r\nX-Filler: " + std::string(32768, 'a') + "\r\n\r\n";
  const std::string response = exchange(endpoint->port(), request);
  EXPECT_EQ(status_line(response), "HTTP/1.1 503 Service Unavailable");
  EXPECT_NE(response.find("too many connections"), std::string::npos) << response;
  EXPECT_GE(endpoint->counters().connections_refused, 1u);
  for (const int fd : slow) ::close(fd);
}

TEST(MetricsEndpoint, OneAddressCannotHoldEverySlot) {
  const MetricsEndpoint::Options options;
  const auto endpoint = patient_endpoint(options);
  ASSERT_TRUE(endpoint);
  const std::uint16_t port = endpoint->port();
  constexpr std::uint32_t kHog = INADDR_LOOPBACK + 7;  // 127.0.0.8
  std::vector<int> held;
  for (std::size_t i = 0; i < options.max_connections_per_peer; ++i)
    held.push_back(connect_silently(port, kHog));
  // Its next connection is refused at once, while another address is served.
  const int extra = connect_silently(port, kHog);
  std::string refused;
  char buffer[512];
  timeval timeout{10, 0};
  ::setsockopt(extra, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  for (ssize_t n; (n = ::recv(extra, buffer, sizeof buffer, 0)) > 0;)
    refused.append(buffer, static_cast<std::size_t>(n));
  EXPECT_EQ(status_line(refused), "HTTP/1.1 503 Service Unavailable");
  EXPECT_EQ(status_line(exchange(port, "GET /metrics HTTP/1.1\r\n\r\n")), "HTTP/1.1 200 OK");
  EXPECT_EQ(endpoint->counters().connections_refused, 1u);
  ::close(extra);
  for (const int fd : held) ::close(fd);
}

TEST(MetricsEndpoint, BindsLoopbackByDefault) {
  EXPECT_EQ(MetricsEndpoint::Options{}.address, "127.0.0.1");
  EXPECT_TRUE(is_loopback_address("127.0.0.1"));
  EXPECT_TRUE(is_loopback_address("127.1.2.3"));
  EXPECT_FALSE(is_loopback_address("0.0.0.0"));
  EXPECT_FALSE(is_loopback_address("192.168.1.10"));
  EXPECT_FALSE(is_loopback_address("not an address"));
}

TEST(MetricsEndpoint, ABusyPortOrABadAddressIsAnError) {
  MetricsEndpoint::Options options;
  options.address = "127.0.0.1";
  auto first = MetricsEndpoint::start(options, [] { return std::string(); });
  ASSERT_TRUE(first);
  options.port = (*first)->port();
  auto second = MetricsEndpoint::start(options, [] { return std::string(); });
  ASSERT_FALSE(second);
  EXPECT_EQ(second.error().code, Error::Code::io);
  options.address = "not-an-address";
  auto bad = MetricsEndpoint::start(options, [] { return std::string(); });
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, Error::Code::invalid_argument);
}

TEST(Respond, DecidesWithoutSockets) {
  const auto body = [] { return std::string("m 1\n"); };
  HttpResponse ok = respond("GET /metrics HTTP/1.1\r\n\r\n", body);
  EXPECT_EQ(ok.status, 200);
  EXPECT_EQ(ok.content_type, kPrometheusContentType);
  EXPECT_EQ(ok.body, "m 1\n");
  EXPECT_EQ(respond("DELETE /metrics HTTP/1.1\r\n\r\n", body).status, 405);
  EXPECT_EQ(respond("GET /other HTTP/1.1\r\n\r\n", body).status, 404);
  EXPECT_EQ(respond("", body).status, 400);
}

TEST(Respond, HealthIsAlwaysUpAndReadinessFollowsItsCheck) {
  const auto body = [] { return std::string(); };
  std::string reason = "no frame published yet";
  const ReadinessCheck check = [&] { return reason; };
  const HttpResponse health = respond("GET /healthz HTTP/1.1\r\n\r\n", body, check);
  EXPECT_EQ(health.status, 200);
  EXPECT_EQ(health.body, "ok\n");
  const HttpResponse waiting = respond("GET /readyz HTTP/1.1\r\n\r\n", body, check);
  EXPECT_EQ(waiting.status, 503);
  EXPECT_EQ(waiting.body, "not ready: no frame published yet\n");
  reason.clear();
  EXPECT_EQ(respond("GET /readyz?verbose HTTP/1.1\r\n\r\n", body, check).status, 200);
  const HttpResponse head = respond("HEAD /readyz HTTP/1.1\r\n\r\n", body, check);
  EXPECT_TRUE(head.head_only);
  EXPECT_EQ(head.serialize().find("ready\n"), std::string::npos);
  EXPECT_EQ(respond("POST /healthz HTTP/1.1\r\n\r\n", body, check).status, 405);
  EXPECT_EQ(respond("GET /readyz HTTP/1.1\r\n\r\n", body).status, 200);  // no check
}

}  // namespace
}  // namespace lungstream::server
