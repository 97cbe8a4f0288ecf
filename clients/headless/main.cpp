// lungstream-client: a headless headset. Follows one stream through the SDK,
// prints a line of stats a second, records frames as PLY, and writes a JSON
// summary at exit (what the integration tests and the benchmark read).
#include <spdlog/spdlog.h>

#include <atomic>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "clock_report.h"
#include "display_loop.h"
#include "latency.h"
#include "lungstream/program/program.h"
#include "lungstream/sdk/client.h"
#include "ply_writer.h"
#include "marker_replay.h"
#include "world_registration.h"
#include "trace_csv.h"

namespace lungstream::client {
namespace {

using Clock = std::chrono::steady_clock;
std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop = true; }

struct Options {
  std::string stream_id;
  std::int64_t domain = -1;
  std::string dds_config;
  double duration_s = 0;
  std::string stats_json;
  std::string record_dir;
  double record_every_s = 1.0;
  std::string register_fiducials;  // WORLD.csv
  std::string marker_poses;        // POSES.csv: the registration moves with the marker
  std::string client_id;
  std::string security_dir;
  std::string trace_csv;
  double clock_offset_ms = 0;  // the client's clock runs this far ahead of the system clock
  DisplayOptions display;  // --present-hz, --display-latency-ms, --present-trace
  double target_delay_ms = 0;  // 0: adaptive
  std::string frame_delivery = "reliable";
  std::uint32_t frame_history = sdk::kDefaultFrameHistory;
};

// What the frame callback gathers on the SDK's worker thread.
struct Observed {
  std::mutex mutex;
  std::vector<double> latency_ms;
  // Live frames from one second after the first verified frame on: the
  // client's own start-up (decoding a multi-megabyte StreamInfo) left out.
  std::vector<double> steady_latency_ms;
  std::optional<std::int64_t> first_verified_ns;
  std::optional<double> first_frame_ms;
  std::uint32_t vertices = 0;
  std::optional<std::uint64_t> first_seq;
  std::uint64_t last_seq = 0;
  // Verified frames per stream generation followed (a restarted server
  // starts a new one).
  struct Generation {
    std::uint64_t generation = 0;
    std::int64_t stream_start_time_ns = 0;
    std::string server_id;
    std::uint64_t frames_verified = 0;
  };
  std::vector<Generation> streams;
  std::optional<TraceCsv> trace;  // --trace-csv, written under the mutex
};

Error as_error(const sdk::Error& e) {
  return e.code == sdk::ErrorCode::invalid_argument ? invalid_argument(e.message)
                                                     : io_error(e.message);
}

double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

nlohmann::ordered_json summary(const sdk::Stats& s, Observed& seen, double seconds) {
  const std::lock_guard lock(seen.mutex);
  std::vector<double> latency = seen.latency_ms, steady = seen.steady_latency_ms;
  const Percentiles p = percentiles(latency), ps = percentiles(steady);
  nlohmann::ordered_json j;
  j["frames_received"] = s.frames_received;
  j["frames_decoded"] = s.frames_decoded;
  j["frames_verified"] = s.frames_verified;
  j["checksum_failures"] = s.checksum_failures;
  j["gaps"] = s.gaps;
  j["keyframe_requests"] = s.keyframe_requests;
  j["first_frame_ms"] = seen.first_frame_ms ? nlohmann::json(*seen.first_frame_ms) : nullptr;
  j["latency_ms"] = {{"p50", p.p50}, {"p99", p.p99}, {"max", p.max}};
  j["bytes_per_frame_mean"] =
      s.frames_received > 0 ? static_cast<double>(s.bytes_received) / double(s.frames_received) : 0.0;
  j["vertices"] = seen.vertices;
  j["steady_latency_ms"] = {{"p50", ps.p50}, {"p99", ps.p99}, {"max", ps.max}};
  j["first_seq"] = seen.first_seq ? nlohmann::json(*seen.first_seq) : nullptr;
  j["last_seq"] = seen.last_seq;
  j["streams"] = nlohmann::json::array();
  for (const Observed::Generation& g : seen.streams)
    j["streams"].push_back({{"stream_start_time_ns", g.stream_start_time_ns},
                            {"frames_verified", g.frames_verified},
                            {"generation", g.generation},
                            {"server_id", g.server_id}});
  // Beyond the keys: what else a test or an operator wants to see.
  j["decode_errors"] = s.decode_errors;
  j["rejected_messages"] = s.rejected_messages;
  j["stream_changes"] = s.stream_changes;
  j["internal_errors"] = s.internal_errors;
  j["foreign_samples"] = s.foreign_samples;
  j["stale_periods"] = s.stale_periods;
  j["rival_stream_infos"] = s.rival_stream_infos;
  j["replays_refused"] = s.replays_refused;
  j["frames_too_far_ahead"] = s.frames_too_far_ahead;
  j["frames_unchained"] = s.frames_unchained;
  j["keys_refused"] = s.keys_refused;
  j["seconds"] = seconds;
  return j;
}

// The frame topic's QoS this client asked for (ClientOptions).
nlohmann::ordered_json frame_qos_summary(const sdk::ClientOptions& o) {
  return {{"delivery", sdk::to_string(o.frame_delivery)}, {"history", o.frame_history}};
}

// What sample() did for the display loop (--present-hz).
nlohmann::ordered_json presentation_summary(const sdk::PresentationStats& p) {
  return {{"delay_ms", p.delay_ms},         {"samples", p.samples},
          {"interpolated", p.interpolated}, {"extrapolated", p.extrapolated},
          {"held", p.held},                 {"late_frames", p.late_frames},
          {"extrapolated_ms", static_cast<double>(p.extrapolated_ns) / 1e6}};
}

// In world coordinates by `model_to_world` when given, else the model's.
Status record(const sdk::Frame& frame, const std::string& dir, const sdk::RigidTransform* model_to_world) {
  char name[64];
  std::snprintf(name, sizeof name, "frame-%08llu.ply", static_cast<unsigned long long>(frame.seq));
  // The stream id came from the network: keep the PLY header one line.
  std::string id = frame.stream->stream_id;
  for (char& ch : id)
    if (static_cast<unsigned char>(ch) < 33 || static_cast<unsigned char>(ch) > 126) ch = '_';
  const std::string comment = "lungstream stream " + id + " seq " +
                              std::to_string(frame.seq) + " volume_ml " +
                              std::to_string(frame.volume_ml);
  const std::string path = (std::filesystem::path(dir) / name).string();
  if (model_to_world)
    return write_ply(path, WorldRegistration::place(frame.positions_mm, *model_to_world), frame.stream->indices,
                     comment + " world");
  return write_ply(path, frame.positions_mm, frame.stream->indices, comment);
}

int run(const Options& o) {
  if (o.duration_s < 0 || o.record_every_s <= 0)
    return program::report(invalid_argument("--duration-s must be >= 0 and --record-every-s > 0"));
  if (!(o.target_delay_ms >= 0 && o.target_delay_ms <= 10'000))
    return program::report(invalid_argument("--target-delay-ms must be in [0, 10000] (0: adaptive)"));
  if (o.display.hz != 0 || !o.display.trace_csv.empty())
    if (Status s = check(o.display); !s) return program::report(s.error());
  if (!o.record_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(o.record_dir, ec);
    if (ec) return program::report(io_error("cannot create " + o.record_dir + ": " + ec.message()));
  }
  std::optional<WorldRegistration> world;
  if (!o.register_fiducials.empty()) {
    auto opened = WorldRegistration::open(o.register_fiducials);
    if (!opened) return program::report(opened.error());
    world.emplace(std::move(opened).value());
  }
  if (!o.marker_poses.empty() && !world)
    return program::report(invalid_argument("--marker-poses needs --register-fiducials (the registration it moves)"));
  // The SDK's messages join the program's log (the SDK never prints itself).
  sdk::set_log_handler(
      [](sdk::LogLevel level, const std::string& message) {
        spdlog::log(static_cast<spdlog::level::level_enum>(level), "sdk: {}", message);
      },
      static_cast<sdk::LogLevel>(std::min<int>(spdlog::get_level(), static_cast<int>(sdk::LogLevel::off))));
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  sdk::ClientOptions co;
  co.stream_id = o.stream_id;
  co.domain = o.domain < 0 ? sdk::kDefaultDomain : static_cast<std::uint32_t>(o.domain);
  co.dds_config = o.dds_config;
  co.client_id = o.client_id;
  co.security_dir = o.security_dir;
  if (o.clock_offset_ms != 0)
    co.clock = [shift = static_cast<std::int64_t>(o.clock_offset_ms * 1e6)] {
      return std::chrono::duration_cast<std::chrono::nanoseconds>(
                 std::chrono::system_clock::now().time_since_epoch())
                 .count() +
             shift;
    };
  co.presentation.target_delay_ms = o.target_delay_ms;
  co.frame_delivery = o.frame_delivery == "best-effort" ? sdk::FrameDelivery::best_effort
                                                        : sdk::FrameDelivery::reliable;
  co.frame_history = o.frame_history;
  // The display loop samples on the client's clock, the one the SDK maps.
  const sdk::ClientClock display_clock = co.clock ? co.clock : [] {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
  };
  std::unique_ptr<MarkerReplay> replay;
  if (!o.marker_poses.empty()) {
    auto opened = MarkerReplay::open(o.marker_poses, display_clock());
    if (!opened) return program::report(opened.error());
    replay = std::move(opened).value();
  }
  const auto start = Clock::now();
  Observed seen;  // before the client: its callback writes here until the client is gone
  if (!o.trace_csv.empty()) {
    auto trace = TraceCsv::open(o.trace_csv);
    if (!trace) return program::report(trace.error());
    seen.trace.emplace(std::move(trace).value());
  }
  sdk::Result<std::unique_ptr<sdk::Client>> client = sdk::Client::create(co);
  if (!client) return program::report(as_error(client.error()));
  spdlog::info("waiting for stream {} on domain {}", o.stream_id.empty() ? "(any)" : o.stream_id,
               o.domain < 0 ? std::string("(default)") : std::to_string(o.domain));

  // Latency is that of live frames: the newest keyframe a late joiner gets
  // at once was published before this client started, however long ago.
  const std::int64_t start_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                    std::chrono::system_clock::now().time_since_epoch())
                                    .count();
  (*client)->on_frame([&seen, start, start_ns](const std::shared_ptr<const sdk::Frame>& f) {
    const double latency = static_cast<double>(f->decoded_time_ns - f->published_time_ns) / 1e6;
    const std::lock_guard lock(seen.mutex);
    if (!seen.first_frame_ms) seen.first_frame_ms = ms_between(start, Clock::now());
    if (f->published_time_ns >= start_ns) seen.latency_ms.push_back(latency);
    if (!seen.first_verified_ns) seen.first_verified_ns = f->decoded_time_ns;
    if (f->published_time_ns >= *seen.first_verified_ns + 1'000'000'000)
      seen.steady_latency_ms.push_back(latency);
    seen.vertices = static_cast<std::uint32_t>(f->positions_mm.size() / 3);
    if (!seen.first_seq) seen.first_seq = f->seq;
    seen.last_seq = f->seq;
    if (seen.streams.empty() || seen.streams.back().generation != f->generation)
      seen.streams.push_back({f->generation, f->stream->stream_start_time_ns, f->stream->server_id, 0});
    ++seen.streams.back().frames_verified;
    if (seen.trace) seen.trace->write(*f);
  });
  (*client)->on_state([](const sdk::StateEvent& e) {
    spdlog::info("connection {} -> {} (generation {}: {})", sdk::to_string(e.previous),
                 sdk::to_string(e.state), e.generation, e.reason);
  });

  DisplayOptions display_options = o.display;
  if (replay) {
    display_options.model_to_world = [&replay](std::int64_t t) { return replay->model_to_world(t); };
    display_options.pose_epoch_ns = replay->start_ns();
  }
  Status display_status = Ok{};
  std::jthread display;  // stopped and joined before the client goes, on every return
  if (o.display.hz > 0)
    display = std::jthread([&](std::stop_token stop) {
      display_status = run_display_loop(**client, display_clock, display_options, stop);
      if (!display_status) g_stop = true;
    });
  auto next_line = start + std::chrono::seconds(1);
  auto next_record = start;
  std::uint64_t recorded_seq = 0, last_verified = 0;
  std::size_t recorded = 0;
  while (!g_stop) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const auto now = Clock::now();
    if (o.duration_s > 0 && ms_between(start, now) >= o.duration_s * 1000) break;
    if (const auto stream = world ? (*client)->stream() : nullptr) {
      const Result<bool> registered = world->update(*stream);
      if (!registered) return program::report(registered.error());
      if (*registered) (*client)->set_registration(sdk::status_of(*world->current()));
      if (*registered && replay)
        if (Status s = replay->set_registration(world->current()->model_to_world); !s)
          return program::report(s.error());
    }
    if (!o.record_dir.empty() && now >= next_record) {
      const std::shared_ptr<const sdk::Frame> f = (*client)->latest();
      // Where the patient is now: the marker's pose on the display clock.
      std::optional<sdk::RigidTransform> placed;
      if (replay) placed = replay->model_to_world(display_clock());
      else if (world && world->current()) placed = world->current()->model_to_world;
      if (f && f->seq != recorded_seq && (placed || !world)) {
        if (Status s = record(*f, o.record_dir, placed ? &*placed : nullptr); !s) return program::report(s.error());
        recorded_seq = f->seq;
        ++recorded;
        next_record = now + std::chrono::duration_cast<Clock::duration>(
                                std::chrono::duration<double>(o.record_every_s));
      }
    }
    if (now >= next_line) {
      next_line += std::chrono::seconds(1);
      const sdk::Stats s = (*client)->stats();
      const std::shared_ptr<const sdk::Frame> f = (*client)->latest();
      double p50 = 0;
      {
        const std::lock_guard lock(seen.mutex);
        std::vector<double> recent(seen.latency_ms.end() -
                                       std::min<std::ptrdiff_t>(60, std::ssize(seen.latency_ms)),
                                   seen.latency_ms.end());
        p50 = percentiles(recent).p50;
      }
      spdlog::info(
          "{:5.1f} s: {} fps verified, {} received, {} verified, {} gaps, {} checksum failures, "
          "{} keyframe requests, latency p50 {:.2f} ms{}{}",
          ms_between(start, now) / 1000, s.frames_verified - last_verified, s.frames_received,
          s.frames_verified, s.gaps, s.checksum_failures, s.keyframe_requests, p50,
          f ? fmt::format(", seq {} volume {:.0f} ml", f->seq, f->volume_ml) : std::string(),
          clock_line((*client)->clock()));
      last_verified = s.frames_verified;
    }
  }
  display.request_stop();
  if (display.joinable()) display.join();
  if (!display_status) return program::report(display_status.error());
  const double seconds = ms_between(start, Clock::now()) / 1000;
  const sdk::Stats s = (*client)->stats();
  const sdk::ClockEstimate clock = (*client)->clock();
  const sdk::PresentationStats shown = (*client)->presentation();
  client->reset();  // stop receiving before summarizing
  const nlohmann::ordered_json j = summary(s, seen, seconds);
  if (seen.trace)
    if (Status closed = seen.trace->close(); !closed) return program::report(closed.error());
  spdlog::info("done after {:.1f} s: {} frames verified of {} received, {} checksum failures, {} gaps{}",
               seconds, s.frames_verified, s.frames_received, s.checksum_failures, s.gaps,
               recorded > 0 ? fmt::format(", {} frames recorded in {}", recorded, o.record_dir)
                            : std::string());
  if (!o.stats_json.empty()) {
    std::ofstream out(o.stats_json);
    nlohmann::ordered_json stats = j;
    if (world) stats["registration"] = world->summary();
    stats["clock"] = clock_summary(clock);
    stats["frame_qos"] = frame_qos_summary(co);
    if (o.display.hz > 0) stats["presentation"] = presentation_summary(shown);
    out << stats.dump(2) << '\n';
    if (!out) return program::report(io_error("cannot write " + o.stats_json));
  }
  return program::kExitOk;
}

}  // namespace
}  // namespace lungstream::client

int main(int argc, char** argv) {
  using namespace lungstream;
  auto options = std::make_shared<client::Options>();
  return program::run_program(
      "lungstream-client",
      "A headless lungstream client: follows a stream, verifies every frame, prints stats.",
      argc, argv, [options](CLI::App& app) {
        app.add_option("--stream-id", options->stream_id, "Stream to follow (default: the first seen)");
        app.add_option("--domain", options->domain, "DDS domain id (default: Cyclone's default)")
            ->check(CLI::Range(0, 232));
        app.add_option("--dds-config", options->dds_config,
                       "Cyclone DDS configuration, XML or file://PATH (default: CYCLONEDDS_URI)");
        app.add_option("--duration-s", options->duration_s, "Stop after this long (0: at SIGINT/SIGTERM)")
            ->capture_default_str();
        app.add_option("--stats-json", options->stats_json, "Write the summary as JSON here at exit");
        app.add_option("--record", options->record_dir, "Write decoded frames as PLY into this folder");
        app.add_option("--record-every-s", options->record_every_s, "Seconds between recorded frames")
            ->capture_default_str();
        app.add_option("--register-fiducials", options->register_fiducials,
                       "Register the stream's fiducials to these, measured in the world (CSV "
                       "name,x_mm,y_mm,z_mm[,weight]); --record then writes world coordinates");
        app.add_option("--marker-poses", options->marker_poses,
                       "With --register-fiducials: a tracked patient marker's poses (CSV "
                       "time_s,qw,qx,qy,qz,x_mm,y_mm,z_mm, seconds from the start on the display clock, "
                       "marker to world), replayed so the registration (measured at the first pose's "
                       "time) moves with the patient: --present-hz samples each frame in the world at "
                       "its display time (--present-trace adds pose_time_s and model and world "
                       "centroids), --record writes the pose at the time of recording");
        app.add_option("--client-id", options->client_id, "Name in keyframe requests (default: host-pid)");
        app.add_option("--security", options->security_dir,
                       "DDS Security: one participant's folder written by deploy/security/make-pki.sh "
                       "(default: unsecured)");
        app.add_option("--trace-csv", options->trace_csv,
                       "Write one row per verified frame: seq,depicts_time_s (server clock),"
                       "volume_ml,phase (0 inhalation, 1 exhalation),mesh_volume_ml (of the "
                       "decoded mesh)");
        app.add_option("--clock-offset-ms", options->clock_offset_ms,
                       "Run the client's clock this far ahead of the system clock (negative: "
                       "behind), as a headset whose clock is not the server's; display times and "
                       "--present-trace are on it, and the SDK's clock estimate must find it")
            ->check(CLI::Range(-86'400'000.0, 86'400'000.0))
            ->capture_default_str();
        app.add_option("--present-hz", options->display.hz,
                       "Run a display loop at this rate, sampling the mesh at each tick's display "
                       "time (0: none)");
        app.add_option("--display-latency-ms", options->display.display_latency_ms,
                       "The display time is this long after the tick (a headset's predicted display "
                       "time)")
            ->capture_default_str();
        app.add_option("--present-trace", options->display.trace_csv,
                       "With --present-hz, write one row per displayed frame: display_time_ns (client "
                       "clock),depicts_time_ns (server clock: the stream time shown),volume_ml,mode "
                       "(interpolated|extrapolated|held),frames_behind");
        app.add_option("--target-delay-ms", options->target_delay_ms,
                       "Fixed playout delay: the stream time shown is the display time on the "
                       "server's clock minus this (default 0: adaptive, from the frames' arrival)")
            ->capture_default_str();
        app.add_option("--frame-delivery", options->frame_delivery,
                       "Predicted frames: reliable (a lost one is resent from the server's "
                       "--frame-history) or best-effort (never resent; a gap lasts until a frame "
                       "that needs no earlier one arrives)")
            ->check(CLI::IsMember({"reliable", "best-effort"}))
            ->capture_default_str();
        app.add_option("--frame-history", options->frame_history,
                       "Predicted frames this client's DDS reader holds until they are decoded")
            ->check(CLI::Range(std::uint32_t{1}, sdk::kMaxFrameHistory))
            ->capture_default_str();
        return std::vector<program::Command>{{&app, [options] { return client::run(*options); }}};
      });
}
