// A C++17 headset app: discovers the stream, follows it through a frame
// callback until `frames` verified frames arrived, logging through the SDK's
// handler to stdout. Usage: cpp_consumer DOMAIN STREAM_ID FRAMES TIMEOUT_S.
#include <lungstream/sdk/client.h>

#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <mutex>

int main(int argc, char** argv) {
  namespace sdk = lungstream::sdk;
  if (argc != 5) {
    std::fprintf(stderr, "usage: cpp_consumer DOMAIN STREAM_ID FRAMES TIMEOUT_S\n");
    return 2;
  }
  const auto domain = static_cast<std::uint32_t>(std::atoi(argv[1]));
  const std::string stream_id = argv[2];
  const auto wanted = static_cast<std::uint64_t>(std::atoll(argv[3]));
  const std::chrono::seconds timeout(std::atoi(argv[4]));
  sdk::set_log_handler([](sdk::LogLevel level, const std::string& message) {
    std::printf("log %d: %s\n", static_cast<int>(level), message.c_str());
  });

  sdk::DiscoveryOptions discovery;
  discovery.domain = domain;
  discovery.wait = std::chrono::seconds(2);
  const sdk::Result<std::vector<sdk::StreamSummary>> found = sdk::discover_streams(discovery);
  if (!found) {
    std::printf("discovery: %s\n", found.error().message.c_str());
    return 1;
  }
  for (const sdk::StreamSummary& s : *found)
    std::printf("discovered '%s': %u vertices at %g Hz, %zu fiducials, server %s\n",
                s.stream_id.c_str(), s.vertex_count, s.frame_rate_hz, s.fiducials.size(),
                s.server_id.c_str());

  std::mutex mutex;
  std::condition_variable done;
  std::uint64_t frames = 0;
  sdk::ClientOptions options;
  options.domain = domain;
  options.stream_id = stream_id;
  sdk::Result<std::unique_ptr<sdk::Client>> client = sdk::Client::create(options);
  if (!client) {
    std::printf("create: %s\n", client.error().message.c_str());
    return 1;
  }
  (*client)->on_frame([&](const std::shared_ptr<const sdk::Frame>& f) {
    if (f->positions_mm.size() != 3 * std::size_t{f->stream->vertex_count} ||
        f->stream->indices.empty() || f->generation != f->stream->generation)
      return;
    const std::lock_guard<std::mutex> lock(mutex);
    ++frames;
    done.notify_all();
  });
  {
    std::unique_lock<std::mutex> lock(mutex);
    done.wait_for(lock, timeout, [&] { return frames >= wanted; });
  }
  (*client)->on_frame(nullptr);
  const sdk::Stats stats = (*client)->stats();
  std::printf("cpp_consumer: %llu frames, %llu verified, %llu checksum failures, state %s\n",
              static_cast<unsigned long long>(frames),
              static_cast<unsigned long long>(stats.frames_verified),
              static_cast<unsigned long long>(stats.checksum_failures),
              sdk::to_string((*client)->state()));
  client.value().reset();
  sdk::set_log_handler(nullptr);
  return frames >= wanted && stats.checksum_failures == 0 && !found->empty() ? 0 : 1;
}
