#include "stream_watch.h"

#include <algorithm>
#include <condition_variable>
#include <mutex>

namespace lungstream::testing {

sdk::Result<std::unique_ptr<sdk::Client>> watch_stream(const sdk::ClientOptions& options,
                                                        std::chrono::seconds limit) {
  sdk::Result<std::unique_ptr<sdk::Client>> watcher = sdk::Client::create(options);
  if (!watcher) return watcher;
  struct Seen {
    std::mutex mutex;
    std::condition_variable cv;
    bool frame = false;
  } seen;
  (*watcher)->on_frame([&seen](const std::shared_ptr<const sdk::Frame>&) {
    const std::lock_guard lock(seen.mutex);
    seen.frame = true;
    seen.cv.notify_all();
  });
  {
    std::unique_lock lock(seen.mutex);
    seen.cv.wait_for(lock, limit, [&] { return seen.frame; });
  }
  (*watcher)->on_frame(nullptr);  // returns once the callback is done with `seen`
  return watcher;
}

}  // namespace lungstream::testing

namespace lungstream::testing {

bool wait_for_seq(sdk::Client& client, std::uint64_t seq, std::chrono::seconds limit) {
  struct Seen {
    std::mutex mutex;
    std::condition_variable cv;
    std::uint64_t newest = 0;
  } seen;
  client.on_frame([&seen](const std::shared_ptr<const sdk::Frame>& f) {
    const std::lock_guard lock(seen.mutex);
    seen.newest = std::max(seen.newest, f->seq);
    seen.cv.notify_all();
  });
  if (const auto f = client.latest()) {
    const std::lock_guard lock(seen.mutex);
    seen.newest = std::max(seen.newest, f->seq);
  }
  bool reached = false;
  {
    std::unique_lock lock(seen.mutex);
    reached = seen.cv.wait_for(lock, limit, [&] { return seen.newest >= seq; });
  }
  client.on_frame(nullptr);
  return reached;
}

bool wait_for_state(sdk::Client& client, sdk::ConnectionState state, std::chrono::seconds limit) {
  struct Seen {
    std::mutex mutex;
    std::condition_variable cv;
    bool reached = false;
  } seen;
  client.on_state([&seen, state](const sdk::StateEvent& e) {
    const std::lock_guard lock(seen.mutex);
    if (e.state == state) seen.reached = true;
    seen.cv.notify_all();
  });
  if (client.state() == state) {
    const std::lock_guard lock(seen.mutex);
    seen.reached = true;
  }
  bool reached = false;
  {
    std::unique_lock lock(seen.mutex);
    reached = seen.cv.wait_for(lock, limit, [&] { return seen.reached; });
  }
  client.on_state(nullptr);
  return reached;
}

}  // namespace lungstream::testing
