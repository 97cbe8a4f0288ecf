// Lifetime and logging: a client destroyed from its own callback, callbacks
// that throw, and messages that go to the log handler (never to stderr),
// with DDS failures explained in the error text.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <fstream>
#include <future>
#include <mutex>
#include <sstream>

#include "publisher.h"

namespace lungstream::sdk {
namespace {

class Lifetime : public ::testing::Test {
 protected:
  void SetUp() override { setenv("CYCLONEDDS_URI", loopback_config().c_str(), 1); }
  void TearDown() override { set_log_handler(nullptr); }
};

// Another client on the same stream: frames it verifies show that frames
// still flow while a test waits for something not to happen.
void wait_for_frames(Publisher& p, Client& witness, std::uint64_t more) {
  const std::uint64_t target = witness.stats().frames_verified + more;
  ASSERT_TRUE(eventually([&] {
    p.step();
    return witness.stats().frames_verified >= target;
  }));
}

TEST_F(Lifetime, AClientDestroyedFromItsOwnFrameCallbackStopsCleanly) {
  Publisher p(204, "lung");
  auto witness = Client::create(options_for(204)).value();
  std::atomic<int> calls{0};
  std::promise<void> destroyed;
  std::unique_ptr<Client> client = Client::create(options_for(204)).value();
  ASSERT_TRUE(eventually([&] { return p.frame_writer().matched_readers() == 2; }));
  client->on_frame([&](const std::shared_ptr<const Frame>&) {
    if (calls++ == 0) {
      client.reset();  // on the worker thread, inside the callback
      destroyed.set_value();
    }
  });
  run_frames(p, 10);
  ASSERT_EQ(destroyed.get_future().wait_for(std::chrono::seconds(20)), std::future_status::ready);
  // The worker finished and freed the client: its participant left the domain.
  ASSERT_TRUE(eventually([&] { return p.frame_writer().matched_readers() == 1; }));
  wait_for_frames(p, *witness, 20);
  EXPECT_EQ(calls.load(), 1);  // no callback after the destruction
}

TEST_F(Lifetime, TheCApiDestroyedFromItsFrameCallbackStopsCleanly) {
  Publisher p(205, "lung");
  auto witness = Client::create(options_for(205)).value();
  struct State {
    lungstream_client* client = nullptr;
    std::atomic<int> calls{0};
    std::promise<void> destroyed;
  } state;
  lungstream_client_options o;
  lungstream_client_options_init(&o);
  o.stream_id = "lung";
  o.domain = 205;
  ASSERT_EQ(lungstream_client_create(&o, &state.client), LUNGSTREAM_OK) << lungstream_last_error();
  ASSERT_EQ(lungstream_client_set_frame_callback(
                state.client,
                [](const lungstream_frame_info*, void* user) {
                  auto* s = static_cast<State*>(user);
                  if (s->calls++ == 0) {
                    lungstream_client_destroy(s->client);
                    s->destroyed.set_value();
                  }
                },
                &state),
            LUNGSTREAM_OK);
  ASSERT_TRUE(eventually([&] { return p.frame_writer().matched_readers() == 2; }));
  run_frames(p, 10);
  ASSERT_EQ(state.destroyed.get_future().wait_for(std::chrono::seconds(20)),
            std::future_status::ready);
  ASSERT_TRUE(eventually([&] { return p.frame_writer().matched_readers() == 1; }));
  wait_for_frames(p, *witness, 20);
  EXPECT_EQ(state.calls.load(), 1);
}

TEST_F(Lifetime, CallbacksThatThrowAreCountedAndTheStreamGoesOn) {
  Publisher p(206, "lung");
  auto client = Client::create(options_for(206)).value();
  client->on_frame([](const std::shared_ptr<const Frame>&) { throw std::runtime_error("app bug"); });
  client->on_state([](const StateEvent&) { throw 42; });
  run_frames(p, 20);
  ASSERT_TRUE(eventually([&] {
    p.step();
    return client->stats().frames_verified >= 20 && client->stats().internal_errors >= 20;
  }));
  // The C API's callbacks are called through the same guard: a C++ function
  // pointer that throws does not take the worker (or the application) down.
  lungstream_client_options o;
  lungstream_client_options_init(&o);
  o.stream_id = "lung";
  o.domain = 206;
  lungstream_client* c = nullptr;
  ASSERT_EQ(lungstream_client_create(&o, &c), LUNGSTREAM_OK) << lungstream_last_error();
  ASSERT_EQ(lungstream_client_set_frame_callback(
                c, [](const lungstream_frame_info*, void*) { throw std::bad_alloc(); }, nullptr),
            LUNGSTREAM_OK);
  lungstream_stats stats{};
  stats.struct_size = sizeof stats;
  ASSERT_TRUE(eventually([&] {
    p.step();
    return lungstream_client_stats(c, &stats) == LUNGSTREAM_OK && stats.frames_verified >= 10 &&
           stats.internal_errors >= 10;
  }));
  lungstream_client_destroy(c);
}

// Collects what the SDK logs, from the handler it installs.
struct Collected {
  std::mutex mutex;
  std::vector<std::pair<LogLevel, std::string>> lines;
  void install(LogLevel level) {
    set_log_handler(
        [this](LogLevel at, const std::string& line) {
          const std::lock_guard lock(mutex);
          lines.emplace_back(at, line);
        },
        level);
  }
  bool contains(const std::string& text) {
    const std::lock_guard lock(mutex);
    for (const auto& [level, line] : lines)
      if (line.find(text) != std::string::npos) return true;
    return false;
  }
};

TEST_F(Lifetime, MessagesGoToTheLogHandlerAtItsLevel) {
  Collected log;
  log.install(LogLevel::info);
  Publisher p(207, "lung");
  auto client = Client::create(options_for(207)).value();
  run_frames(p, 5);
  ASSERT_TRUE(eventually([&] { return log.contains("following stream 'lung'"); }));
  EXPECT_TRUE(log.contains("joined domain 207"));
  {
    const std::lock_guard lock(log.mutex);
    for (const auto& [level, line] : log.lines) EXPECT_GE(level, LogLevel::info) << line;
  }
  // Replacing the handler waits for calls in flight: `log` is no longer used after this.
  set_log_handler([](LogLevel, const std::string&) { throw std::runtime_error("handler bug"); });
  run_frames(p, 5);  // a throwing handler is swallowed
  ASSERT_TRUE(eventually([&] { return client->stats().frames_verified >= 8; }));
  EXPECT_EQ(client->stats().internal_errors, 0u);
}

std::string read_all(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST_F(Lifetime, ABadDdsConfigurationIsExplainedAndNothingReachesStderr) {
  Collected log;
  log.install(LogLevel::debug);
  ClientOptions o = options_for(208);
  o.dds_config =
      "<CycloneDDS><Domain><General><NoSuchSetting>1</NoSuchSetting></General></Domain>"
      "</CycloneDDS>";
  // Whatever Cyclone says goes to the handler, not to this process's stderr.
  const std::string captured = ::testing::TempDir() + "lungstream-stderr.txt";
  std::fflush(stderr);
  const int saved = dup(2);
  std::FILE* file = std::fopen(captured.c_str(), "w");
  ASSERT_NE(file, nullptr);
  dup2(fileno(file), 2);
  auto client = Client::create(o);
  std::fflush(stderr);
  dup2(saved, 2);
  close(saved);
  std::fclose(file);
  ASSERT_FALSE(client.ok());
  EXPECT_EQ(client.error().code, ErrorCode::io);
  EXPECT_NE(client.error().message.find("NoSuchSetting"), std::string::npos)
      << client.error().message;
  EXPECT_TRUE(log.contains("NoSuchSetting"));
  EXPECT_EQ(read_all(captured), "");
  set_log_handler(nullptr);  // returns once no call is in flight: `log` may go
}

TEST_F(Lifetime, ASecurityFolderThatDoesNotValidateFailsCreationNeverAnUnsecuredRun) {
  const std::string missing = ::testing::TempDir() + "lungstream-no-such-pki";
  ClientOptions o = options_for(225);
  o.security_dir = missing;
  auto client = Client::create(o);
  ASSERT_FALSE(client.ok()) << "an unsecured client was created";
  EXPECT_EQ(client.error().code, ErrorCode::io);
  EXPECT_EQ(client.error().message.find('\n'), std::string::npos) << client.error().message;

  lungstream_client_options c;
  lungstream_client_options_init(&c);
  c.domain = 225;
  c.security_dir = missing.c_str();
  lungstream_client* handle = nullptr;
  EXPECT_EQ(lungstream_client_create(&c, &handle), LUNGSTREAM_ERROR_IO);
  EXPECT_EQ(handle, nullptr);
  EXPECT_STRNE(lungstream_last_error(), "");
}

}  // namespace
}  // namespace lungstream::sdk
