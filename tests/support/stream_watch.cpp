#include "stream_watch.h"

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
