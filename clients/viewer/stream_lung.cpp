#include "stream_lung.h"

#include <ctime>
#include <thread>
#include <vector>

namespace lungstream::viewer {
namespace {

using Clock = std::chrono::steady_clock;

// The SDK's default client clock: CLOCK_REALTIME in ns.
std::int64_t realtime_ns() {
  timespec t{};
  clock_gettime(CLOCK_REALTIME, &t);
  return std::int64_t(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

}  // namespace

Result<std::unique_ptr<StreamLung>> StreamLung::open(const StreamSourceOptions& options) {
  sdk::ClientOptions client_options;
  client_options.stream_id = options.stream_id;
  client_options.domain = options.domain;
  client_options.dds_config = options.dds_config;
  client_options.client_id = "lungstream-view";
  auto client = sdk::Client::create(client_options);
  if (!client) return io_error("stream: " + client.error().message);
  std::unique_ptr<StreamLung> lung(new StreamLung());
  lung->options_ = options;
  lung->client_ = std::move(client).value();
  const auto deadline = Clock::now() + std::chrono::duration<double>(options.wait_s);
  std::shared_ptr<const sdk::Frame> first;
  while (!(first = lung->client_->latest()) && Clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  if (!first)
    return io_error("stream " + (options.stream_id.empty() ? std::string("(any)") : options.stream_id) + " on domain " +
                    std::to_string(options.domain) + ": no verified frame within " + std::to_string(options.wait_s) +
                    " s");
  lung->first_bounds_ = mesh::bounds(first->positions_mm);
  lung->start_ = Clock::now();
  return lung;
}

std::optional<std::int64_t> StreamLung::now_on_stream_clock() const {
  return client_->to_server_time(realtime_ns());
}

void StreamLung::wait_until_due(int seq) {
  std::this_thread::sleep_until(start_ + std::chrono::duration_cast<Clock::duration>(
                                             std::chrono::duration<double>(seq * options_.every_s)));
}

bool StreamLung::follow_generation(const sdk::StreamDescription& stream, MeshBuffers& buffers) {
  std::vector<Point> fiducials_mm;
  for (const sdk::Fiducial& f : stream.fiducials) fiducials_mm.push_back(f.position_mm);
  const bool changed = buffers.set_topology(stream.vertex_count, stream.indices, fiducials_mm) && generation_ != 0;
  topology_changes_ += changed;
  generation_ = stream.generation;
  rest_volume_ml_.reset();
  return changed;
}

Result<DepictedBreath> StreamLung::sample(int, std::optional<std::int64_t> display_ns, MeshBuffers& buffers) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(options_.wait_s);
  DepictedBreath depicted;
  sdk::Result<sdk::SampleResult> sampled = sdk::Error{sdk::ErrorCode::no_data, "no frame yet"};
  for (;;) {
    // The buffers follow the newest stream; a sample still of another
    // generation (a restart in between) is retried.
    if (auto stream = client_->stream(); stream && stream->generation != generation_)
      depicted.topology_changed |= follow_generation(*stream, buffers);
    sdk::SampleTarget target;
    target.positions = buffers.positions().data();
    target.position_capacity = buffers.positions().size();
    target.normals = buffers.normals().data();
    target.normal_capacity = buffers.normals().size();
    sampled = client_->sample(display_ns.value_or(realtime_ns()), target);
    if (sampled && sampled->stream && sampled->stream->generation == generation_) break;
    if (Clock::now() >= deadline)
      return io_error("stream: no frame to show for " + std::to_string(options_.wait_s) + " s (" +
                      (sampled ? std::string("topology changing") : sampled.error().message) + ")");
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (!rest_volume_ml_ || sampled->volume_ml < *rest_volume_ml_) {
    buffers.set_rest(buffers.positions());
    rest_volume_ml_ = sampled->volume_ml;
  }
  depicted.stream_time_ns = sampled->stream_time_ns;
  depicted.time_s = double(sampled->stream_time_ns) * 1e-9;
  depicted.volume_ml = sampled->volume_ml;
  const auto latest = client_->latest();
  depicted.phase = !latest || latest->phase == sdk::BreathingPhase::unknown ? -1
                   : latest->phase == sdk::BreathingPhase::inhalation   ? 0
                                                                          : 1;
  return depicted;
}

}  // namespace lungstream::viewer
