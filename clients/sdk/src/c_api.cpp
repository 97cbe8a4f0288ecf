// The C API over lungstream::sdk::Client: handles own C++ objects, errors
// become codes and one-line messages, and no exception crosses into C.
#include <cstdio>
#include <exception>
#include <mutex>

#include "lungstream/sdk/client.h"
#include "lungstream/sdk/lungstream_sdk.h"

using lungstream::sdk::Client;
using lungstream::sdk::Frame;
using lungstream::sdk::StreamDescription;

struct lungstream_client {
  std::unique_ptr<Client> client;
  // Keeps the topology handed out by lungstream_client_topology alive.
  std::mutex topology_mutex;
  std::shared_ptr<const StreamDescription> topology_holder;
};

struct lungstream_frame {
  std::shared_ptr<const Frame> frame;
};

namespace {

int fail(char* error, std::size_t size, int code, const std::string& message) {
  if (error != nullptr && size > 0) std::snprintf(error, size, "%s", message.c_str());
  return code;
}

void fill(const Frame& f, lungstream_frame_info* info) {
  info->seq = f.seq;
  info->server_time_ns = f.server_time_ns;
  info->decoded_time_ns = f.decoded_time_ns;
  info->phase = static_cast<int32_t>(f.phase);
  info->phase_fraction = f.phase_fraction;
  info->volume_ml = f.volume_ml;
  info->pressure_cmh2o = f.pressure_cmh2o;
  info->vertex_count = static_cast<uint32_t>(f.positions_mm.size() / 3);
  info->positions_mm = f.positions_mm.data();
}

}  // namespace

extern "C" {

int lungstream_client_create(const lungstream_client_options* options, lungstream_client** out,
                             char* error, size_t error_size) {
  if (out == nullptr) return fail(error, error_size, LUNGSTREAM_EINVAL, "out is NULL");
  *out = nullptr;
  try {
    lungstream::sdk::ClientOptions o;
    if (options != nullptr) {
      if (options->stream_id != nullptr) o.stream_id = options->stream_id;
      o.domain = options->domain;
      if (options->dds_config != nullptr) o.dds_config = options->dds_config;
      if (options->client_id != nullptr) o.client_id = options->client_id;
    }
    auto client = Client::create(o);
    if (!client) {
      const bool io = client.error().code == lungstream::Error::Code::io;
      return fail(error, error_size, io ? LUNGSTREAM_EIO : LUNGSTREAM_EINVAL,
                  client.error().message);
    }
    auto handle = std::make_unique<lungstream_client>();
    handle->client = std::move(client).value();
    *out = handle.release();
    return LUNGSTREAM_OK;
  } catch (const std::exception& e) {
    return fail(error, error_size, LUNGSTREAM_EIO, e.what());
  }
}

void lungstream_client_destroy(lungstream_client* client) { delete client; }

int lungstream_client_acquire_latest(lungstream_client* client, uint64_t newer_than,
                                     lungstream_frame** frame, lungstream_frame_info* info) {
  if (client == nullptr || frame == nullptr || info == nullptr) return LUNGSTREAM_EINVAL;
  *frame = nullptr;
  std::shared_ptr<const Frame> latest = client->client->latest();
  // "Not the frame the application holds": a restarted server counts from 1
  // again, so a smaller seq is a newer frame too.
  if (!latest || (newer_than != 0 && latest->seq == newer_than)) return LUNGSTREAM_ENODATA;
  fill(*latest, info);
  *frame = new lungstream_frame{std::move(latest)};
  return LUNGSTREAM_OK;
}

void lungstream_frame_release(lungstream_frame* frame) { delete frame; }

int lungstream_client_topology(lungstream_client* client, const uint32_t** indices,
                               size_t* index_count, uint32_t* vertex_count) {
  if (client == nullptr || indices == nullptr || index_count == nullptr || vertex_count == nullptr)
    return LUNGSTREAM_EINVAL;
  std::shared_ptr<const StreamDescription> stream = client->client->stream();
  if (!stream) return LUNGSTREAM_ENODATA;
  const std::lock_guard lock(client->topology_mutex);
  client->topology_holder = stream;
  *indices = stream->indices.data();
  *index_count = stream->indices.size();
  *vertex_count = stream->vertex_count;
  return LUNGSTREAM_OK;
}

int lungstream_client_stats(lungstream_client* client, lungstream_stats* stats) {
  if (client == nullptr || stats == nullptr) return LUNGSTREAM_EINVAL;
  const lungstream::sdk::Stats s = client->client->stats();
  *stats = {s.frames_received, s.frames_decoded,    s.frames_verified,
            s.checksum_failures, s.gaps,           s.keyframe_requests,
            s.rejected_messages, s.stream_changes, s.bytes_received, s.internal_errors};
  return LUNGSTREAM_OK;
}

int lungstream_client_set_frame_callback(lungstream_client* client,
                                         lungstream_frame_callback callback, void* user) {
  if (client == nullptr) return LUNGSTREAM_EINVAL;
  if (callback == nullptr) {
    client->client->on_frame(nullptr);
    return LUNGSTREAM_OK;
  }
  client->client->on_frame([callback, user](const std::shared_ptr<const Frame>& f) {
    lungstream_frame_info info{};
    fill(*f, &info);
    callback(&info, user);
  });
  return LUNGSTREAM_OK;
}

}  // extern "C"
