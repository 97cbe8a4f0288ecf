#include "stream_watch.h"

#include <thread>

namespace lungstream::testing {

Result<std::unique_ptr<sdk::Client>> watch_stream(const sdk::ClientOptions& options,
                                                   std::chrono::seconds limit) {
  Result<std::unique_ptr<sdk::Client>> watcher = sdk::Client::create(options);
  if (!watcher) return watcher;
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (!(*watcher)->latest() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  return watcher;
}

}  // namespace lungstream::testing
