#include "display_loop.h"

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
    if (!trace || std::fputs("display_time_ns,depicts_time_ns,volume_ml,mode,frames_behind\n", trace.get()) < 0)
      return io_error("--present-trace: cannot write " + o.trace_csv);
  }
  const auto period = std::chrono::duration_cast<Steady::duration>(std::chrono::duration<double>(1.0 / o.hz));
  const auto latency_ns = static_cast<std::int64_t>(o.display_latency_ms * 1e6);
  std::vector<float> positions;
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
    const sdk::Result<sdk::SampleResult> shown = client.sample(display_ns, target);
    if (!shown) continue;  // no frame yet, or a larger stream's frame before stream() says so
    if (trace && std::fprintf(trace.get(), "%lld,%lld,%.6f,%s,%u\n", static_cast<long long>(display_ns),
                              static_cast<long long>(shown->stream_time_ns), shown->volume_ml,
                              sdk::to_string(shown->mode), shown->frames_behind) < 0)
      write_failed = true;
  }
  if (trace && (std::fflush(trace.get()) != 0 || write_failed))
    return io_error("--present-trace: writing " + o.trace_csv + " failed");
  return Ok{};
}

}  // namespace lungstream::client
