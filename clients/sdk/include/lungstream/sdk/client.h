// lungstream::sdk, C++ API: follow a breathing-lung stream on a DDS domain.
// A Client discovers the stream, subscribes, decodes and verifies every
// frame, asks the server for a keyframe when the chain of frames breaks, and
// hands the application the newest complete vertex buffer. The C API in
// lungstream_sdk.h is the same library for engines.
//
// Self-contained: this header needs only the standard library and the other
// lungstream/sdk headers, compiles as C++17, and links with
// liblungstream_sdk.so alone (docs/client-sdk.md has the compile line).
// The API passes standard-library types across the library, so it needs the
// library's C++ runtime (libstdc++, C++11 ABI); on libc++ use the C API.
//
// Threads: a Client owns one worker thread. It waits on DDS, takes samples,
// decodes them and calls the callbacks; DDS's own threads are never blocked
// by decoding or by the application. Every member function may be called
// from any thread at any time and never blocks on the network (they take a
// short lock). Destroying a Client from one of its own callbacks is allowed:
// no callback runs after that, and the worker frees the client once the
// callback returns.
//
// Untrusted input: every sample is checked before it is used (protocol
// version, stream id, the server it comes from, sizes against the limits
// below, the codec's own checks, the frame checksum). A bad sample is
// counted in Stats::rejected_messages and logged at most once a second; it
// never ends the client.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "lungstream/sdk/lungstream_sdk.h"
#include "lungstream/sdk/presentation.h"
#include "lungstream/sdk/registration.h"
#include "lungstream/sdk/result.h"
#include "lungstream/sdk/stream.h"

namespace lungstream::sdk {

// Cyclone's default domain (0, or the one its configuration names).
inline constexpr std::uint32_t kDefaultDomain = LUNGSTREAM_DEFAULT_DOMAIN;

// The client's clock: its now in nanoseconds, on whatever epoch the
// application uses for display times (e.g. XrTime converted to ns). Called
// on the client's worker thread and on any thread that converts a time; it
// must be cheap, thread-safe and never decrease except when the clock is set.
using ClientClock = std::function<std::int64_t()>;

// What the client knows of the server's clock (Frame::depicts_time_ns and
// published_time_ns are on it: ns since the Unix epoch) relative to its own,
// from time exchanges with the server (docs/client-sdk.md, "Clock").
struct ClockEstimate {
  // False until enough exchanges agree; until then the conversions use the
  // newest exchange's offset (0 before any).
  bool valid = false;
  std::int64_t offset_ns = 0;       // server clock minus client clock, now
  double drift_ppm = 0;             // how much faster the server's clock runs
  std::int64_t round_trip_ns = 0;   // the lowest round trip in the window
  std::int64_t uncertainty_ns = 0;  // bound on |offset_ns - true offset|
  std::uint64_t exchanges = 0;      // replies accepted since the client started
  std::uint64_t clock_jumps = 0;    // times the client's clock was seen to jump
  // Replies refused: another writer than the followed server, a request
  // never sent or already answered, times out of order or absurd.
  std::uint64_t replies_refused = 0;
};

// How predicted frames reach the client (docs/deployment.md, "QoS under
// loss"). reliable: a lost frame is resent from the server's history while
// it is still there; best_effort: never resent, a gap lasts until a frame
// that needs no earlier one (a keyframe, or one predicted from the basis).
// Only the client chooses: a best-effort reader matches the server's
// reliable writer.
enum class FrameDelivery {
  reliable = LUNGSTREAM_FRAME_DELIVERY_RELIABLE,
  best_effort = LUNGSTREAM_FRAME_DELIVERY_BEST_EFFORT,
};
LUNGSTREAM_SDK_API const char* to_string(FrameDelivery delivery);  // "reliable", "best-effort"

// ClientOptions::frame_history's bounds.
inline constexpr std::uint32_t kDefaultFrameHistory = 4;
inline constexpr std::uint32_t kMaxFrameHistory = 128;

struct ClientOptions {
  // The stream to follow; empty follows the first stream that appears.
  std::string stream_id;
  std::uint32_t domain = kDefaultDomain;
  // Cyclone configuration for the domain (XML text, file://PATH, or a comma
  // list of them); empty: CYCLONEDDS_URI or Cyclone's defaults. A process
  // configures a domain once: later configs for the same domain are ignored.
  std::string dds_config;
  // Names this client in keyframe requests and status; empty: host-pid.
  std::string client_id;
  // A StreamInfo that describes more vertices than this is refused before
  // anything is allocated for it (at most 16M).
  std::uint32_t max_vertices = 1u << 22;
  // The same for triangles (at most 32M): what bounds the memory a
  // StreamInfo's topology may claim (12 bytes a triangle), since a topology
  // compresses too well to be judged by its size. Its basis may decode to at
  // most 256 times its bytes.
  std::uint32_t max_triangles = 1u << 23;
  // DDS instances (stream ids) each of the client's readers holds: samples
  // under further stream ids are refused by DDS, so a peer that invents
  // stream ids cannot grow the client's memory.
  std::uint32_t max_stream_ids = 64;
  // Keyframe requests are sent at most this often while the chain is broken.
  std::chrono::milliseconds keyframe_request_interval{200};
  // How long a frame waits for the frame it is predicted from (the keyframe
  // and frame topics are not ordered with each other) before the chain
  // counts as broken.
  std::chrono::milliseconds reorder_wait{60};
  // ClientStatus is published this often on the status topic (0: never).
  std::chrono::milliseconds status_interval{1000};
  // No verified frame for this long: the state becomes stale.
  std::chrono::milliseconds stale_after{500};
  // No verified frame for this long, or the server's writers gone: lost.
  std::chrono::milliseconds lost_after{5000};
  // DDS Security: one participant's folder as deploy/security/make-pki.sh
  // writes it; empty: an unsecured participant. A folder that does not
  // validate makes create() fail with io, never an unsecured run.
  std::string security_dir;
  // The clock display times are on; empty: CLOCK_REALTIME in ns (the
  // server's clock's epoch). Initialized so that callers' brace lists that
  // end before it compile without -Wmissing-field-initializers.
  ClientClock clock{};
  // The playout delay sample() uses (presentation.h).
  PresentationOptions presentation{};
  FrameDelivery frame_delivery = FrameDelivery::reliable;
  // Predicted frames the reader holds per stream until the worker takes
  // them (1 to kMaxFrameHistory).
  std::uint32_t frame_history = kDefaultFrameHistory;
};

enum class ConnectionState {
  waiting = LUNGSTREAM_STATE_WAITING,      // no stream adopted yet
  following = LUNGSTREAM_STATE_FOLLOWING,  // verified frames arrive
  stale = LUNGSTREAM_STATE_STALE,          // none for stale_after: latest() is the past
  restarted = LUNGSTREAM_STATE_RESTARTED,  // a new server run adopted; its first frame is due
  lost = LUNGSTREAM_STATE_LOST,            // the server's writers are gone, or none for lost_after
};
LUNGSTREAM_SDK_API const char* to_string(ConnectionState state);

struct StateEvent {
  ConnectionState state = ConnectionState::waiting;
  ConnectionState previous = ConnectionState::waiting;
  std::uint64_t generation = 0;  // of the stream followed (0 before one)
  std::string reason;            // one line
  // As Frame::contested. An event also comes when only this changes (state
  // equals previous then).
  bool contested = false;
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
  std::uint64_t stream_changes = 0;     // StreamInfos adopted (the generation)
  std::uint64_t bytes_received = 0;     // Frame payload bytes of this stream
  std::uint64_t internal_errors = 0;    // failures inside the worker (logged; it goes on)
  // Samples of the followed stream id from another server than the one
  // followed (a second server, or an impostor); never decoded.
  std::uint64_t foreign_samples = 0;
  std::uint64_t stale_periods = 0;      // times the state became stale
  // StreamInfos of the followed stream id from another writer while the
  // followed one is live (a second server, or an impostor): never followed
  // until the pinned one is lost, and then only with a newer start.
  std::uint64_t rival_stream_infos = 0;
  // StreamInfos whose stream start is not newer than the followed stream's
  // (a replay of a recording, or of this stream): refused.
  std::uint64_t replays_refused = 0;
  // Frames further ahead of the chain than the stream's rate allows since
  // the last verified one: dropped, not waited for.
  std::uint64_t frames_too_far_ahead = 0;
  // Frames of a seq that another frame of that seq won, or beyond the few
  // kept per seq (forged frames that do not chain): dropped.
  std::uint64_t frames_unchained = 0;
  // Samples DDS dropped before they reached the client: under a stream id
  // other than ClientOptions::stream_id, or beyond max_stream_ids.
  std::uint64_t keys_refused = 0;
};

class LUNGSTREAM_SDK_API Client {
 public:
  using FrameCallback = std::function<void(const std::shared_ptr<const Frame>&)>;
  using StateCallback = std::function<void(const StateEvent&)>;

  // Joins the domain and starts the worker thread. Errors: invalid_argument
  // for options out of range; io when DDS cannot create the participant or
  // the endpoints, or the security folder does not validate (the message
  // names the setting or file Cyclone refused).
  static Result<std::unique_ptr<Client>> create(const ClientOptions& options);
  ~Client();  // stops the worker thread and leaves the domain
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  // The newest verified frame, or null before the first. After a restart it
  // stays the old generation's until the new one's first frame.
  std::shared_ptr<const Frame> latest() const;
  // The stream being followed (its newest generation), or null before its
  // StreamInfo arrived.
  std::shared_ptr<const StreamDescription> stream() const;
  ConnectionState state() const;
  Stats stats() const;

  // Called on the worker thread for every verified frame, in seq order.
  // Set it before frames flow or any time later; null removes it. Returns
  // once a callback in progress has finished (unless called from that
  // callback), so what the old callback uses may be freed afterwards. An
  // exception from the callback is logged and counted in
  // Stats::internal_errors.
  void on_frame(FrameCallback callback);
  // Called on the worker thread on every change of state; the same rules.
  void on_state(StateCallback callback);

  // What the status topic's ClientStatus.registration says from now on
  // (status_of a FiducialRegistration); not_registered until called.
  void set_registration(const RegistrationStatus& status);

  // The newest estimate of the server's clock; refreshed about once a second.
  ClockEstimate clock() const;
  // A time on the client's clock (ClientOptions::clock) as the server's
  // clock shows it at that instant, and back, with the drift applied (see
  // ClockEstimate::valid).
  std::int64_t to_server_time(std::int64_t client_ns) const;
  std::int64_t to_client_time(std::int64_t server_ns) const;

  // The mesh as it depicts display_time_ns (the client's clock, as
  // ClientOptions::clock) into the caller's buffers (presentation.h): the
  // time mapped to the server's clock, the playout delay subtracted, the
  // followed generation's frames around it blended. Errors: no_data before
  // the first frame; invalid_argument for a null or too small buffer
  // (nothing written then). Any thread; it does not wait for the worker
  // beyond a short lock, and computes normals (when asked) on its own.
  Result<SampleResult> sample(std::int64_t display_time_ns, const SampleTarget& target);
  // The playout delay in use and what sample() did (ClientStatus carries
  // the delay and late_frames).
  PresentationStats presentation() const;

 private:
  struct Impl;
  explicit Client(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}
  std::shared_ptr<Impl> impl_;
};

inline constexpr std::size_t kMaxDiscoveredStreams = 4096;

struct DiscoveryOptions {
  std::uint32_t domain = kDefaultDomain;
  std::string dds_config;  // as ClientOptions::dds_config
  std::chrono::milliseconds wait{1000};
  // At most this many entries, in [1, kMaxDiscoveredStreams].
  std::size_t max_streams = 1024;
  // As ClientOptions::security_dir; initialized so that callers' brace
  // lists that end before it compile without -Wmissing-field-initializers.
  std::string security_dir{};
};

// The streams that announce themselves on the domain within options.wait,
// one entry per stream id and server, without following any. Blocks for
// options.wait. Errors: io when DDS cannot create the participant or reader.
LUNGSTREAM_SDK_API Result<std::vector<StreamSummary>> discover_streams(
    const DiscoveryOptions& options);

enum class LogLevel {
  trace = LUNGSTREAM_LOG_TRACE,
  debug = LUNGSTREAM_LOG_DEBUG,
  info = LUNGSTREAM_LOG_INFO,
  warn = LUNGSTREAM_LOG_WARN,
  error = LUNGSTREAM_LOG_ERROR,
  off = LUNGSTREAM_LOG_OFF,
};
using LogHandler = std::function<void(LogLevel, const std::string&)>;

// Where the SDK's messages go, process-wide, at min_level and above: never to
// stdout or stderr. Cyclone DDS's and protobuf's own messages are routed to
// the same handler once one is set. null drops every message (the default).
// The handler may run on any thread; an exception from it is swallowed.
LUNGSTREAM_SDK_API void set_log_handler(LogHandler handler, LogLevel min_level = LogLevel::info);

// The library's version, as LUNGSTREAM_SDK_VERSION.
LUNGSTREAM_SDK_API std::uint32_t version();

}  // namespace lungstream::sdk
