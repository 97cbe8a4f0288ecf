#include "display_loop.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <memory>
#include <thread>
#include <vector>

namespace lungstream::client {
namespace {

using Steady = std::chrono::steady_clock;

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

// The buffer a headset would map: grown to the stream's vertex count.
void fit(std::vector<float>& buffer, const sdk::Client& client) {
  if (const auto stream = client.stream(); stream && buffer.size() < 3 * std::size_t{stream->vertex_count})
    buffer.resize(3 * std::size_t{stream->vertex_count});
}

std::array<double, 3> centroid(const std::vector<float>& p, std::size_t vertices) {
  std::array<double, 3> sum{0, 0, 0};
  for (std::size_t i = 0; i < 3 * vertices; ++i) sum[i % 3] += static_cast<double>(p[i]);
  for (double& c : sum) c /= static_cast<double>(std::max<std::size_t>(vertices, 1));
  return sum;
}

// The world columns: the same instant sampled in the model's frame, and the
// mean vertex of each.
bool write_world_columns(std::FILE* trace, sdk::Client& client, std::int64_t display_ns,
                         const DisplayOptions& o, const std::vector<float>& world, std::size_t vertices,
                         std::vector<float>& model) {
  model.resize(world.size());
  sdk::SampleTarget target;
  target.positions = model.data();
  target.position_capacity = model.size();
  const sdk::Result<sdk::SampleResult> shown = client.sample(display_ns, target);
  if (!shown || shown->vertex_count != vertices) return std::fputs(",,,,,,,\n", trace) >= 0;
  const auto m = centroid(model, vertices), w = centroid(world, vertices);
  return std::fprintf(trace, ",%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f\n",
                      static_cast<double>(display_ns - o.pose_epoch_ns) / 1e9, m[0], m[1], m[2], w[0], w[1],
                      w[2]) >= 0;
}

}  // namespace

Status check(const DisplayOptions& o) {
  if (!(o.hz > 0 && o.hz <= 1000)) return invalid_argument("--present-hz must be in (0, 1000]");
  if (!(o.display_latency_ms >= 0 && o.display_latency_ms <= 1000))
    return invalid_argument("--display-latency-ms must be in [0, 1000]");
  return Ok{};
}

Status run_display_loop(sdk::Client& client, const sdk::ClientClock& now_ns,
                        const DisplayOptions& o, std::stop_token stop) {
  File trace;
  if (!o.trace_csv.empty()) {
    trace.reset(std::fopen(o.trace_csv.c_str(), "w"));
    const std::string header =
        std::string("display_time_ns,depicts_time_ns,volume_ml,mode,frames_behind") +
        (o.model_to_world ? ",pose_time_s,model_centroid_x_mm,model_centroid_y_mm,model_centroid_z_mm,"
                            "world_centroid_x_mm,world_centroid_y_mm,world_centroid_z_mm\n"
                          : "\n");
    if (!trace || std::fputs(header.c_str(), trace.get()) < 0)
      return io_error("--present-trace: cannot write " + o.trace_csv);
  }
  const auto period = std::chrono::duration_cast<Steady::duration>(std::chrono::duration<double>(1.0 / o.hz));
  const auto latency_ns = static_cast<std::int64_t>(o.display_latency_ms * 1e6);
  std::vector<float> positions, model_positions;
  bool write_failed = false;
  auto next = Steady::now();
  while (!stop.stop_requested()) {
    next += period;
    std::this_thread::sleep_until(next);
    // A late wake-up drops the ticks it missed, as vsync does, rather than
    // displaying them all at once.
    if (const auto now = Steady::now(); now - next > period / 2) next = now;
    fit(positions, client);
    if (positions.empty()) continue;
    sdk::SampleTarget target;
    target.positions = positions.data();
    target.position_capacity = positions.size();
    const std::int64_t display_ns = now_ns() + latency_ns;
    std::optional<sdk::RigidTransform> world;
    if (o.model_to_world) {
      world = o.model_to_world(display_ns);
      if (!world) continue;  // not registered yet: the lung has no place to be shown
      target.model_to_world = &*world;
    }
    const sdk::Result<sdk::SampleResult> shown = client.sample(display_ns, target);
    if (!shown) continue;  // no frame yet, or a larger stream's frame before stream() says so
    if (!trace) continue;
    if (std::fprintf(trace.get(), "%lld,%lld,%.6f,%s,%u%s", static_cast<long long>(display_ns),
                     static_cast<long long>(shown->stream_time_ns), shown->volume_ml, sdk::to_string(shown->mode),
                     shown->frames_behind, world ? "" : "\n") < 0)
      write_failed = true;
    if (world && !write_world_columns(trace.get(), client, display_ns, o, positions,
                                      static_cast<std::size_t>(shown->vertex_count), model_positions))
      write_failed = true;
  }
  if (trace && (std::fflush(trace.get()) != 0 || write_failed))
    return io_error("--present-trace: writing " + o.trace_csv + " failed");
  return Ok{};
}

}  // namespace lungstream::client
