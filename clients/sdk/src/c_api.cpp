// The C API over lungstream::sdk: handles own C++ objects, errors become
// codes and a per-thread message, and no exception crosses into C.
#include <cstdio>
#include <cstring>

#include "c_api_support.h"
#include "lungstream/sdk/client.h"
#include "lungstream/sdk/lungstream_sdk.h"

using lungstream::sdk::Client;
using lungstream::sdk::ConnectionState;
using lungstream::sdk::Frame;
using lungstream::sdk::PresentationStats;
using lungstream::sdk::Result;
using lungstream::sdk::SampleResult;
using lungstream::sdk::SampleTarget;
using lungstream::sdk::StreamDescription;
using lungstream::sdk::StreamSummary;
using lungstream::sdk::VertexConvention;
// fail, guarded, give, null_argument, read_options, from_c (c_api_support.h).
using namespace lungstream::sdk::c_api;

struct lungstream_frame {
  std::shared_ptr<const Frame> frame;
  ConnectionState state;
};
struct lungstream_stream {
  std::shared_ptr<const StreamDescription> stream;
};
struct lungstream_stream_list {
  std::vector<StreamSummary> streams;
};

namespace {

lungstream_breathing_phase to_c(lungstream::sdk::BreathingPhase p) {
  return static_cast<lungstream_breathing_phase>(p);
}
lungstream_connection_state to_c(ConnectionState s) {
  return static_cast<lungstream_connection_state>(s);
}

lungstream_frame_info info_of(const Frame& f, ConnectionState state) {
  lungstream_frame_info info{};
  info.struct_size = sizeof info;
  info.seq = f.seq;
  info.generation = f.generation;
  info.depicts_time_ns = f.depicts_time_ns;
  info.published_time_ns = f.published_time_ns;
  info.decoded_time_ns = f.decoded_time_ns;
  info.phase = to_c(f.phase);
  info.phase_fraction = f.phase_fraction;
  info.volume_ml = f.volume_ml;
  info.pressure_cmh2o = f.pressure_cmh2o;
  info.keyframe = f.keyframe ? 1 : 0;
  info.state = to_c(state);
  info.vertex_count = static_cast<uint32_t>(f.positions_mm.size() / 3);
  info.positions_mm = f.positions_mm.data();
  info.contested = f.contested ? 1 : 0;
  return info;
}

lungstream_stream_info info_of(const StreamSummary& s, std::uint64_t generation) {
  lungstream_stream_info info{};
  info.struct_size = sizeof info;
  info.stream_id = s.stream_id.c_str();
  info.vertex_count = s.vertex_count;
  info.triangle_count = s.triangle_count;
  info.frame_rate_hz = s.frame_rate_hz;
  for (std::size_t axis = 0; axis < 3; ++axis) info.grid_origin_mm[axis] = s.grid.origin_mm[axis];
  info.grid_step_mm = s.grid.step_mm;
  info.fiducial_count = static_cast<uint32_t>(s.fiducials.size());
  info.breaths_per_min = s.breathing.breaths_per_min;
  info.ie_ratio = s.breathing.ie_ratio;
  info.functional_residual_capacity_ml = s.breathing.functional_residual_capacity_ml;
  info.tidal_volume_ml = s.breathing.tidal_volume_ml;
  info.stream_start_time_ns = s.stream_start_time_ns;
  info.server_id = s.server_id.c_str();
  info.generation = generation;
  return info;
}

lungstream_result fiducial_of(const StreamSummary& s, uint32_t index, lungstream_fiducial* out) {
  if (out == nullptr) return null_argument("out");
  if (index >= s.fiducials.size())
    return fail(LUNGSTREAM_ERROR_INVALID_ARGUMENT, "fiducial index past fiducial_count");
  lungstream_fiducial f{};
  f.struct_size = sizeof f;
  f.name = s.fiducials[index].name.c_str();
  for (std::size_t axis = 0; axis < 3; ++axis) f.position_mm[axis] = s.fiducials[index].position_mm[axis];
  return lungstream::sdk::copy_out(f, out) ? LUNGSTREAM_OK
                                           : fail(LUNGSTREAM_ERROR_STRUCT_SIZE,
                                                  "lungstream_fiducial: struct_size too small");
}

// One of the client's mappings between its clock and the server's.
template <class Convert>
lungstream_result convert_time(lungstream_client* client, int64_t in, int64_t* out,
                               const char* out_name, Convert convert) {
  return guarded([&] {
    if (client == nullptr) return null_argument("client");
    if (out == nullptr) return null_argument(out_name);
    *out = convert(*client->client, in);
    return LUNGSTREAM_OK;
  });
}

}  // namespace

extern "C" {

const char* lungstream_result_name(lungstream_result result) {
  int raw = 0;  // any int a C caller passes (see lungstream_set_log_callback)
  static_assert(sizeof raw == sizeof result);
  std::memcpy(&raw, &result, sizeof raw);
  switch (raw) {
    case LUNGSTREAM_OK: return "LUNGSTREAM_OK";
    case LUNGSTREAM_ERROR_INVALID_ARGUMENT: return "LUNGSTREAM_ERROR_INVALID_ARGUMENT";
    case LUNGSTREAM_ERROR_IO: return "LUNGSTREAM_ERROR_IO";
    case LUNGSTREAM_ERROR_NO_DATA: return "LUNGSTREAM_ERROR_NO_DATA";
    case LUNGSTREAM_ERROR_STRUCT_SIZE: return "LUNGSTREAM_ERROR_STRUCT_SIZE";
    case LUNGSTREAM_ERROR_OUT_OF_MEMORY: return "LUNGSTREAM_ERROR_OUT_OF_MEMORY";
    case LUNGSTREAM_ERROR_INTERNAL: return "LUNGSTREAM_ERROR_INTERNAL";
  }
  return "LUNGSTREAM_ERROR_UNKNOWN";
}

const char* lungstream_last_error(void) { return lungstream::sdk::c_api::last_error; }

lungstream_result lungstream_set_log_callback(lungstream_log_callback callback, void* user,
                                              lungstream_log_level min_level) {
  return guarded([&] {
    // A C caller may pass any int: read its bits, since reading an enum that
    // holds none of its values is undefined in C++.
    int raw_level = 0;
    static_assert(sizeof raw_level == sizeof min_level);
    std::memcpy(&raw_level, &min_level, sizeof raw_level);
    if (raw_level < LUNGSTREAM_LOG_TRACE || raw_level > LUNGSTREAM_LOG_OFF)
      return fail(LUNGSTREAM_ERROR_INVALID_ARGUMENT, "min_level is not a lungstream_log_level");
    if (callback == nullptr) {
      lungstream::sdk::set_log_handler(nullptr);
      return LUNGSTREAM_OK;
    }
    lungstream::sdk::set_log_handler(
        [callback, user](lungstream::sdk::LogLevel level, const std::string& message) {
          callback(static_cast<lungstream_log_level>(level), message.c_str(), user);
        },
        static_cast<lungstream::sdk::LogLevel>(raw_level));
    return LUNGSTREAM_OK;
  });
}

void lungstream_discovery_options_init(lungstream_discovery_options* options) {
  if (options == nullptr) return;
  *options = {};
  options->struct_size = sizeof *options;
  options->domain = LUNGSTREAM_DEFAULT_DOMAIN;
  options->wait_ms = 1000;
  options->max_streams = 1024;
}

lungstream_result lungstream_discover(const lungstream_discovery_options* options,
                                      lungstream_stream_list** list) {
  return guarded([&] {
    if (list == nullptr) return null_argument("list");
    *list = nullptr;
    lungstream_discovery_options o;
    lungstream_discovery_options_init(&o);
    if (const lungstream_result r = read_options(options, &o, "lungstream_discovery_options");
        r != LUNGSTREAM_OK)
      return r;
    lungstream::sdk::DiscoveryOptions d;
    d.domain = o.domain;
    if (o.dds_config != nullptr) d.dds_config = o.dds_config;
    if (o.security_dir != nullptr) d.security_dir = o.security_dir;
    d.wait = std::chrono::milliseconds(o.wait_ms == 0 ? 1000 : o.wait_ms);
    if (o.max_streams != 0) d.max_streams = o.max_streams;
    auto found = lungstream::sdk::discover_streams(d);
    if (!found) return fail(found.error());
    *list = new lungstream_stream_list{std::move(found).value()};
    return LUNGSTREAM_OK;
  });
}

size_t lungstream_stream_list_count(const lungstream_stream_list* list) {
  return list != nullptr ? list->streams.size() : 0;
}

lungstream_result lungstream_stream_list_get(const lungstream_stream_list* list, size_t index,
                                             lungstream_stream_info* info) {
  return guarded([&] {
    if (list == nullptr) return null_argument("list");
    if (info == nullptr) return null_argument("info");
    if (index >= list->streams.size())
      return fail(LUNGSTREAM_ERROR_INVALID_ARGUMENT, "index past lungstream_stream_list_count");
    return give(info_of(list->streams[index], 0), info, "lungstream_stream_info");
  });
}

lungstream_result lungstream_stream_list_fiducial(const lungstream_stream_list* list, size_t index,
                                                  uint32_t fiducial, lungstream_fiducial* out) {
  return guarded([&] {
    if (list == nullptr) return null_argument("list");
    if (index >= list->streams.size())
      return fail(LUNGSTREAM_ERROR_INVALID_ARGUMENT, "index past lungstream_stream_list_count");
    return fiducial_of(list->streams[index], fiducial, out);
  });
}

void lungstream_stream_list_free(lungstream_stream_list* list) { delete list; }

void lungstream_client_options_init(lungstream_client_options* options) {
  if (options == nullptr) return;
  *options = {};
  options->struct_size = sizeof *options;
  options->domain = LUNGSTREAM_DEFAULT_DOMAIN;
}

lungstream_result lungstream_client_create(const lungstream_client_options* options,
                                           lungstream_client** out) {
  return guarded([&] {
    if (out == nullptr) return null_argument("out");
    *out = nullptr;
    lungstream_client_options c;
    lungstream_client_options_init(&c);
    if (const lungstream_result r = read_options(options, &c, "lungstream_client_options");
        r != LUNGSTREAM_OK)
      return r;
    lungstream::sdk::ClientOptions o;
    if (c.stream_id != nullptr) o.stream_id = c.stream_id;
    o.domain = c.domain;
    if (c.dds_config != nullptr) o.dds_config = c.dds_config;
    if (c.client_id != nullptr) o.client_id = c.client_id;
    if (c.max_vertices != 0) o.max_vertices = c.max_vertices;
    if (c.stale_after_ms != 0) o.stale_after = std::chrono::milliseconds(c.stale_after_ms);
    if (c.lost_after_ms != 0) o.lost_after = std::chrono::milliseconds(c.lost_after_ms);
    if (c.reorder_wait_ms != 0) o.reorder_wait = std::chrono::milliseconds(c.reorder_wait_ms);
    if (c.security_dir != nullptr) o.security_dir = c.security_dir;
    if (c.max_triangles != 0) o.max_triangles = c.max_triangles;
    if (c.max_stream_ids != 0) o.max_stream_ids = c.max_stream_ids;
    if (c.clock != nullptr) o.clock = [clock = c.clock, user = c.clock_user] { return clock(user); };
    if (c.target_delay_ms < 0 || !(c.target_delay_ms <= 10'000))
      return fail(LUNGSTREAM_ERROR_INVALID_ARGUMENT, "target_delay_ms must be in [0, 10000] (0: adaptive)");
    o.presentation.target_delay_ms = c.target_delay_ms;
    if (c.frame_delivery != LUNGSTREAM_FRAME_DELIVERY_RELIABLE &&
        c.frame_delivery != LUNGSTREAM_FRAME_DELIVERY_BEST_EFFORT)
      return fail(LUNGSTREAM_ERROR_INVALID_ARGUMENT,
                  "frame_delivery must be LUNGSTREAM_FRAME_DELIVERY_RELIABLE or _BEST_EFFORT");
    o.frame_delivery = static_cast<lungstream::sdk::FrameDelivery>(c.frame_delivery);
    if (c.frame_history != 0) o.frame_history = c.frame_history;
    auto client = Client::create(o);
    if (!client) return fail(client.error());
    auto handle = std::make_unique<lungstream_client>();
    handle->client = std::move(client).value();
    *out = handle.release();
    return LUNGSTREAM_OK;
  });
}

void lungstream_client_destroy(lungstream_client* client) { delete client; }

lungstream_result lungstream_client_acquire_latest(lungstream_client* client, uint64_t generation,
                                                   uint64_t seq, lungstream_frame** frame,
                                                   lungstream_frame_info* info) {
  return guarded([&] {
    if (client == nullptr) return null_argument("client");
    if (frame == nullptr) return null_argument("frame");
    *frame = nullptr;
    std::shared_ptr<const Frame> latest = client->client->latest();
    if (!latest) return fail(LUNGSTREAM_ERROR_NO_DATA, "no verified frame yet");
    if (latest->generation == generation && latest->seq == seq)
      return fail(LUNGSTREAM_ERROR_NO_DATA, "no frame newer than the one held");
    const ConnectionState state = client->client->state();
    if (info != nullptr) {
      if (const lungstream_result r = give(info_of(*latest, state), info, "lungstream_frame_info");
          r != LUNGSTREAM_OK)
        return r;
    }
    *frame = new lungstream_frame{std::move(latest), state};
    return LUNGSTREAM_OK;
  });
}

lungstream_result lungstream_frame_get_info(const lungstream_frame* frame,
                                            lungstream_frame_info* info) {
  return guarded([&] {
    if (frame == nullptr) return null_argument("frame");
    if (info == nullptr) return null_argument("info");
    return give(info_of(*frame->frame, frame->state), info, "lungstream_frame_info");
  });
}

lungstream_result lungstream_frame_acquire_stream(const lungstream_frame* frame,
                                                  lungstream_stream** stream) {
  return guarded([&] {
    if (frame == nullptr) return null_argument("frame");
    if (stream == nullptr) return null_argument("stream");
    *stream = new lungstream_stream{frame->frame->stream};
    return LUNGSTREAM_OK;
  });
}

void lungstream_frame_release(lungstream_frame* frame) { delete frame; }

lungstream_result lungstream_client_acquire_stream(lungstream_client* client,
                                                   lungstream_stream** stream) {
  return guarded([&] {
    if (client == nullptr) return null_argument("client");
    if (stream == nullptr) return null_argument("stream");
    *stream = nullptr;
    std::shared_ptr<const StreamDescription> s = client->client->stream();
    if (!s) return fail(LUNGSTREAM_ERROR_NO_DATA, "no StreamInfo yet");
    *stream = new lungstream_stream{std::move(s)};
    return LUNGSTREAM_OK;
  });
}

lungstream_result lungstream_stream_get_info(const lungstream_stream* stream,
                                             lungstream_stream_info* info) {
  return guarded([&] {
    if (stream == nullptr) return null_argument("stream");
    if (info == nullptr) return null_argument("info");
    return give(info_of(*stream->stream, stream->stream->generation), info,
                "lungstream_stream_info");
  });
}

lungstream_result lungstream_stream_topology(const lungstream_stream* stream,
                                             const uint32_t** indices, size_t* index_count) {
  return guarded([&] {
    if (stream == nullptr) return null_argument("stream");
    if (indices == nullptr) return null_argument("indices");
    if (index_count == nullptr) return null_argument("index_count");
    *indices = stream->stream->indices.data();
    *index_count = stream->stream->indices.size();
    return LUNGSTREAM_OK;
  });
}

lungstream_result lungstream_stream_fiducial(const lungstream_stream* stream, uint32_t index,
                                             lungstream_fiducial* out) {
  return guarded([&] {
    if (stream == nullptr) return null_argument("stream");
    return fiducial_of(*stream->stream, index, out);
  });
}

void lungstream_stream_release(lungstream_stream* stream) { delete stream; }

lungstream_result lungstream_client_stats(lungstream_client* client, lungstream_stats* stats) {
  return guarded([&] {
    if (client == nullptr) return null_argument("client");
    if (stats == nullptr) return null_argument("stats");
    const lungstream::sdk::Stats s = client->client->stats();
    lungstream_stats c{};
    c.struct_size = sizeof c;
    c.frames_received = s.frames_received;
    c.frames_decoded = s.frames_decoded;
    c.frames_verified = s.frames_verified;
    c.checksum_failures = s.checksum_failures;
    c.decode_errors = s.decode_errors;
    c.gaps = s.gaps;
    c.keyframe_requests = s.keyframe_requests;
    c.rejected_messages = s.rejected_messages;
    c.stream_changes = s.stream_changes;
    c.bytes_received = s.bytes_received;
    c.internal_errors = s.internal_errors;
    c.foreign_samples = s.foreign_samples;
    c.stale_periods = s.stale_periods;
    c.rival_stream_infos = s.rival_stream_infos;
    c.replays_refused = s.replays_refused;
    c.frames_too_far_ahead = s.frames_too_far_ahead;
    c.frames_unchained = s.frames_unchained;
    c.keys_refused = s.keys_refused;
    return give(c, stats, "lungstream_stats");
  });
}

lungstream_result lungstream_client_clock(lungstream_client* client,
                                          lungstream_clock_estimate* estimate) {
  return guarded([&] {
    if (client == nullptr) return null_argument("client");
    if (estimate == nullptr) return null_argument("estimate");
    const lungstream::sdk::ClockEstimate e = client->client->clock();
    lungstream_clock_estimate c{};
    c.struct_size = sizeof c;
    c.valid = e.valid ? 1 : 0;
    c.offset_ns = e.offset_ns;
    c.drift_ppm = e.drift_ppm;
    c.round_trip_ns = e.round_trip_ns;
    c.uncertainty_ns = e.uncertainty_ns;
    c.exchanges = e.exchanges;
    c.clock_jumps = e.clock_jumps;
    c.replies_refused = e.replies_refused;
    return give(c, estimate, "lungstream_clock_estimate");
  });
}

lungstream_result lungstream_client_to_server_time(lungstream_client* client, int64_t client_ns,
                                                   int64_t* server_ns) {
  return convert_time(client, client_ns, server_ns, "server_ns",
                      [](const Client& c, int64_t t) { return c.to_server_time(t); });
}

lungstream_result lungstream_client_to_client_time(lungstream_client* client, int64_t server_ns,
                                                   int64_t* client_ns) {
  return convert_time(client, server_ns, client_ns, "client_ns",
                      [](const Client& c, int64_t t) { return c.to_client_time(t); });
}

lungstream_result lungstream_client_state(lungstream_client* client,
                                          lungstream_connection_state* state) {
  return guarded([&] {
    if (client == nullptr) return null_argument("client");
    if (state == nullptr) return null_argument("state");
    *state = to_c(client->client->state());
    return LUNGSTREAM_OK;
  });
}

lungstream_result lungstream_client_set_frame_callback(lungstream_client* client,
                                                       lungstream_frame_callback callback,
                                                       void* user) {
  return guarded([&] {
    if (client == nullptr) return null_argument("client");
    if (callback == nullptr) {
      client->client->on_frame(nullptr);
      return LUNGSTREAM_OK;
    }
    client->client->on_frame([callback, user](const std::shared_ptr<const Frame>& f) {
      const lungstream_frame_info info = info_of(*f, ConnectionState::following);
      callback(&info, user);
    });
    return LUNGSTREAM_OK;
  });
}

lungstream_result lungstream_client_set_state_callback(lungstream_client* client,
                                                       lungstream_state_callback callback,
                                                       void* user) {
  return guarded([&] {
    if (client == nullptr) return null_argument("client");
    if (callback == nullptr) {
      client->client->on_state(nullptr);
      return LUNGSTREAM_OK;
    }
    client->client->on_state([callback, user](const lungstream::sdk::StateEvent& e) {
      lungstream_state_event event{};
      event.struct_size = sizeof event;
      event.state = to_c(e.state);
      event.previous = to_c(e.previous);
      event.generation = e.generation;
      event.reason = e.reason.c_str();
      event.contested = e.contested ? 1 : 0;
      callback(&event, user);
    });
    return LUNGSTREAM_OK;
  });
}

void lungstream_sample_target_init(lungstream_sample_target* target) {
  if (target == nullptr) return;
  *target = {};
  target->struct_size = sizeof *target;
}

lungstream_result lungstream_client_sample(lungstream_client* client, int64_t display_time_ns,
                                           const lungstream_sample_target* target,
                                           lungstream_sample_result* result) {
  return guarded([&] {
    if (client == nullptr) return null_argument("client");
    if (result == nullptr) return null_argument("result");
    lungstream_sample_target t;
    lungstream_sample_target_init(&t);
    if (const lungstream_result r = read_options(target, &t, "lungstream_sample_target"); r != LUNGSTREAM_OK)
      return r;
    if (t.convention > LUNGSTREAM_CONVENTION_UNITY)
      return fail(LUNGSTREAM_ERROR_INVALID_ARGUMENT, "unknown vertex convention");
    lungstream::sdk::RigidTransform model_to_world;
    if (t.model_to_world) model_to_world = from_c(*t.model_to_world);
    const SampleTarget cpp{t.positions, t.position_capacity, t.normals, t.normal_capacity,
                           static_cast<VertexConvention>(t.convention), t.model_to_world ? &model_to_world : nullptr};
    const Result<SampleResult> shown = client->client->sample(display_time_ns, cpp);
    if (!shown) return fail(shown.error());
    lungstream_sample_result c{};
    c.struct_size = sizeof c;
    c.mode = static_cast<uint32_t>(shown->mode);
    c.fraction = shown->fraction;
    c.extrapolated_ns = shown->extrapolated_ns;
    c.stream_time_ns = shown->stream_time_ns;
    c.delay_ns = shown->delay_ns;
    c.seq_before = shown->seq_before;
    c.seq_after = shown->seq_after;
    c.generation = shown->stream ? shown->stream->generation : 0;
    c.vertex_count = shown->vertex_count;
    c.volume_ml = shown->volume_ml;
    c.frames_behind = shown->frames_behind;
    return give(c, result, "lungstream_sample_result");
  });
}

lungstream_result lungstream_stream_triangle_indices(const lungstream_stream* stream, uint32_t convention,
                                                     uint32_t* out, size_t capacity, size_t* written) {
  return guarded([&] {
    if (stream == nullptr) return null_argument("stream");
    if (written == nullptr) return null_argument("written");
    if (convention > LUNGSTREAM_CONVENTION_UNITY)
      return fail(LUNGSTREAM_ERROR_INVALID_ARGUMENT, "unknown vertex convention");
    const Result<std::size_t> n =
        lungstream::sdk::triangle_indices(*stream->stream, static_cast<VertexConvention>(convention), out, capacity);
    if (!n) return fail(n.error());
    *written = *n;
    return LUNGSTREAM_OK;
  });
}

lungstream_result lungstream_client_presentation(lungstream_client* client,
                                                 lungstream_presentation_stats* stats) {
  return guarded([&] {
    if (client == nullptr) return null_argument("client");
    if (stats == nullptr) return null_argument("stats");
    const PresentationStats p = client->client->presentation();
    lungstream_presentation_stats c{};
    c.struct_size = sizeof c;
    c.delay_ms = p.delay_ms;
    c.samples = p.samples;
    c.interpolated = p.interpolated;
    c.extrapolated = p.extrapolated;
    c.held = p.held;
    c.late_frames = p.late_frames;
    c.extrapolated_ns = p.extrapolated_ns;
    c.refused_samples = p.refused_samples;
    return give(c, stats, "lungstream_presentation_stats");
  });
}

}  // extern "C"
