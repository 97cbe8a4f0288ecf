// lungstream::sdk: the library a headset application links to receive a
// breathing lung. It discovers streams on a DDS domain, subscribes to one,
// decodes and verifies every frame, asks the server for a keyframe when the
// chain of frames breaks, and hands the application the newest complete
// vertex buffer. It depends on the codec and the wire only (no Vulkan, no
// assimp); a C API for engines is in lungstream_sdk.h.
//
// Threads: a Client owns one worker thread. It waits on the DDS readers,
// takes samples, decodes them and publishes the newest frame; DDS's own
// threads are never blocked by decoding or by the application. The frame
// callback runs on the worker thread: a slow callback delays decoding, never
// DDS. latest(), stream() and stats() may be called from any thread at any
// time and never block on DDS (they take a short lock).
//
// Untrusted input: every sample is checked before it is used (protocol
// version, stream id, sizes against the limits below, the codec's own checks,
// the frame checksum). A bad sample is counted in Stats::rejected_messages
// and logged at most once a second; it never ends the client.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "lungstream/codec/codec.h"
#include "lungstream/proto/dds.h"
#include "lungstream/result.h"

namespace lungstream::sdk {

struct ClientOptions {
  // The stream to follow; empty follows the first stream that appears.
  std::string stream_id;
  std::uint32_t domain = dds::kDefaultDomain;
  // Cyclone configuration for the domain (see dds::ParticipantOptions);
  // empty: CYCLONEDDS_URI or Cyclone's defaults.
  std::string dds_config;
  // Names this client in keyframe requests and status; empty: host-pid.
  std::string client_id;
  // A StreamInfo that describes more vertices than this is refused before
  // anything is allocated for it (the codec's own limit is 16M).
  std::uint32_t max_vertices = 1u << 22;
  // Keyframe requests are sent at most this often while the chain is broken.
  std::chrono::milliseconds keyframe_request_interval{200};
  // How long a frame waits for the frame it is predicted from (samples of
  // the keyframe and frame topics may arrive out of order) before the chain
  // counts as broken.
  std::chrono::milliseconds reorder_wait{60};
  // ClientStatus is published this often on the status topic (0: never).
  std::chrono::milliseconds status_interval{1000};
};

// What the stream is, from its StreamInfo.
struct StreamDescription {
  std::string stream_id;
  std::uint32_t vertex_count = 0;
  std::vector<std::uint32_t> indices;  // triangle list
  codec::Grid grid;
  double frame_rate_hz = 0.0;
  std::int64_t stream_start_time_ns = 0;  // changes when the server restarts
  v1::StreamInfo info;                    // the message itself, topology and basis cleared
};

// One reconstructed, verified frame. Immutable once handed out.
struct Frame {
  std::uint64_t seq = 0;
  std::int64_t server_time_ns = 0;   // server clock when the breathing model was sampled
  std::int64_t decoded_time_ns = 0;  // this machine's clock when the frame was ready
  v1::BreathingPhase phase = v1::BREATHING_PHASE_UNSPECIFIED;
  double phase_fraction = 0.0;
  double volume_ml = 0.0;
  double pressure_cmh2o = 0.0;
  bool keyframe = false;
  std::uint64_t checksum = 0;       // verified against the frame's
  std::size_t payload_bytes = 0;    // coded size of this frame
  std::vector<float> positions_mm;  // 3 per vertex, x y z, on the stream's grid
  std::shared_ptr<const StreamDescription> stream;
};

struct Stats {
  std::uint64_t frames_received = 0;    // Frame messages of this stream taken from DDS
  std::uint64_t frames_decoded = 0;     // payloads reconstructed
  std::uint64_t frames_verified = 0;    // reconstructions whose checksum matched
  std::uint64_t checksum_failures = 0;
  std::uint64_t decode_errors = 0;      // payloads the codec refused
  std::uint64_t gaps = 0;               // resumptions after one or more missing frames
  std::uint64_t keyframe_requests = 0;
  std::uint64_t rejected_messages = 0;  // samples that failed any check (incl. decode errors)
  std::uint64_t stream_changes = 0;     // StreamInfos adopted (1 + server restarts)
  std::uint64_t bytes_received = 0;     // Frame payload bytes of this stream
  std::uint64_t internal_errors = 0;    // failures inside the worker (logged; it goes on)
};

// A stream seen on the domain.
struct StreamSummary {
  std::string stream_id;
  std::uint32_t vertex_count = 0;
  double frame_rate_hz = 0.0;
};

class Client {
 public:
  using FrameCallback = std::function<void(const std::shared_ptr<const Frame>&)>;

  // Joins the domain and starts the worker thread. Errors (io): DDS cannot
  // create the participant or the endpoints.
  static Result<std::unique_ptr<Client>> create(const ClientOptions& options);
  ~Client();  // stops the worker thread and leaves the domain
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  // The newest verified frame, or null before the first.
  std::shared_ptr<const Frame> latest() const;
  // The stream being followed, or null before its StreamInfo arrived.
  std::shared_ptr<const StreamDescription> stream() const;
  Stats stats() const;
  // Called on the worker thread for every verified frame, in seq order.
  // Set it before frames flow or any time later; null removes it. Returns
  // once a callback in progress has finished, so what the old callback uses
  // may be freed afterwards. An exception from the callback is logged and
  // counted in Stats::internal_errors.
  void on_frame(FrameCallback callback);

 private:
  struct Impl;
  explicit Client(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Streams that announce themselves on the domain within `wait`, by id.
// Errors (io): DDS cannot create the participant or reader.
Result<std::vector<StreamSummary>> discover_streams(std::uint32_t domain,
                                                    std::chrono::milliseconds wait,
                                                    const std::string& dds_config = {});

}  // namespace lungstream::sdk
