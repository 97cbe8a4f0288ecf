// The client's worker: DDS samples in, verified frames out.
#include "lungstream/sdk/client.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <mutex>
#include <thread>

#include "frame_chain.h"
#include "frame_pool.h"

namespace lungstream::sdk {
namespace {

using Clock = std::chrono::steady_clock;

std::int64_t system_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string default_client_id() {
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) != 0) host[0] = '\0';
  return std::string(host[0] != '\0' ? host : "client") + "-" + std::to_string(getpid());
}

std::span<const std::uint8_t> bytes_of(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

// The endpoints a client needs, created together so a failure leaves nothing.
struct Endpoints {
  dds::Participant participant;
  dds::Reader stream, keyframe, frame;
  dds::Writer control, status;
  dds::WaitSet waitset;
};

Result<Endpoints> open_endpoints(const ClientOptions& o) {
  Result<dds::Participant> participant = dds::Participant::create({o.domain, o.dds_config});
  if (!participant) return participant.error();
  Result<dds::Reader> stream = dds::Reader::create(*participant, proto::kStreamTopic);
  if (!stream) return stream.error();
  Result<dds::Reader> keyframe = dds::Reader::create(*participant, proto::kKeyframeTopic);
  if (!keyframe) return keyframe.error();
  Result<dds::Reader> frame = dds::Reader::create(*participant, proto::kFrameTopic);
  if (!frame) return frame.error();
  Result<dds::Writer> control = dds::Writer::create(*participant, proto::kControlTopic);
  if (!control) return control.error();
  Result<dds::Writer> status = dds::Writer::create(*participant, proto::kStatusTopic);
  if (!status) return status.error();
  Result<dds::WaitSet> waitset = dds::WaitSet::create(*participant);
  if (!waitset) return waitset.error();
  Endpoints e{std::move(participant).value(), std::move(stream).value(),
              std::move(keyframe).value(),    std::move(frame).value(),
              std::move(control).value(),     std::move(status).value(),
              std::move(waitset).value()};
  e.waitset.attach(e.stream);
  e.waitset.attach(e.keyframe);
  e.waitset.attach(e.frame);
  return e;
}

}  // namespace

struct Client::Impl {
  Impl(ClientOptions o, Endpoints e)
      : options(std::move(o)), dds(std::move(e)), chain(options.reorder_wait) {
    if (options.client_id.empty()) options.client_id = default_client_id();
    followed_id = options.stream_id;
  }

  void run();
  void take_stream_infos();
  void take_frames(dds::Reader& reader);
  void adopt(v1::StreamInfo info);
  void update(v1::StreamInfo info);
  void deliver(const v1::Frame& frame, std::span<const std::int32_t> q);
  void maybe_request_keyframe(Clock::time_point now);
  void maybe_publish_status(Clock::time_point now);
  void reject(const std::string& what);
  void publish_stats();

  ClientOptions options;
  Endpoints dds;
  std::string followed_id;  // empty until a stream is chosen
  FrameChain chain;
  std::unique_ptr<codec::StreamDecoder> decoder;
  std::shared_ptr<const StreamDescription> description;
  std::shared_ptr<FramePool> pool = std::make_shared<FramePool>();

  // Worker-only counters, copied into `stats` under the lock.
  Stats counting;
  std::uint64_t request_seq = 0, status_seq = 0;  // +1 per message, per topic
  std::optional<Clock::time_point> need_since, last_request;
  Clock::time_point last_status{}, last_reject_log{};
  std::uint64_t unlogged_rejects = 0;

  mutable std::mutex mutex;  // guards latest_frame, stream_shared, stats
  std::shared_ptr<const Frame> latest_frame;
  std::shared_ptr<const StreamDescription> stream_shared;
  Stats stats;

  // Held while the callback runs, so on_frame() returns only once the old
  // callback is done; recursive so the callback may call on_frame() itself.
  std::recursive_mutex callback_mutex;
  FrameCallback callback;

  std::atomic<bool> stop{false};
  std::thread worker;  // last: starts after everything above exists
};

void Client::Impl::run() {
  while (!stop.load(std::memory_order_relaxed)) {
    // Nothing may escape this thread: it would end the host application.
    try {
      dds.waitset.wait(std::chrono::milliseconds(20));
      take_stream_infos();
      take_frames(dds.keyframe);
      take_frames(dds.frame);
      const auto now = Clock::now();
      chain.drain(now,
                  [this](const v1::Frame& f, std::span<const std::int32_t> q) { deliver(f, q); });
      maybe_request_keyframe(now);
      maybe_publish_status(now);
      publish_stats();
    } catch (const std::exception& e) {
      ++counting.internal_errors;
      spdlog::error("client worker: {} (continuing)", e.what());
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
}

void Client::Impl::reject(const std::string& what) {
  ++counting.rejected_messages;
  ++unlogged_rejects;
  const auto now = Clock::now();
  if (now - last_reject_log >= std::chrono::seconds(1)) {
    spdlog::warn("rejected {} message(s); latest: {}", unlogged_rejects, what);
    unlogged_rejects = 0;
    last_reject_log = now;
  }
}

void Client::Impl::take_stream_infos() {
  dds.stream.take([this](const dds::EnvelopeView& e) {
    if (!followed_id.empty() && e.stream_id != followed_id) return;  // another stream's
    if (e.protocol_version != proto::kProtocolVersion)
      return reject("StreamInfo envelope of protocol version " + std::to_string(e.protocol_version));
    Result<v1::StreamInfo> info = proto::parse_stream_info(e.payload, e.stream_id);
    if (!info) return reject(info.error().message);
    if (description && info->stream_start_time_ns() == description->stream_start_time_ns)
      return update(std::move(info).value());  // the same stream, republished
    adopt(std::move(info).value());
  });
}

void Client::Impl::adopt(v1::StreamInfo info) {
  if (info.vertex_count() > options.max_vertices)
    return reject("StreamInfo of " + std::to_string(info.vertex_count()) +
                  " vertices, more than this client's limit of " +
                  std::to_string(options.max_vertices));
  const auto started = Clock::now();
  Result<codec::StreamDecoder> created = codec::StreamDecoder::create(info);
  if (!created) return reject(created.error().message);
  auto next = std::make_unique<codec::StreamDecoder>(std::move(created).value());
  auto d = std::make_shared<StreamDescription>();
  d->stream_id = info.stream_id();
  d->vertex_count = next->vertex_count();
  d->indices = next->take_indices();
  d->grid = next->grid();
  d->frame_rate_hz = info.frame_rate_hz();
  d->stream_start_time_ns = info.stream_start_time_ns();
  info.clear_topology();
  info.mutable_codec()->clear_basis();
  d->info = std::move(info);
  const bool restart = description != nullptr;
  chain.reset(next.get());
  decoder = std::move(next);
  description = d;
  followed_id = d->stream_id;
  ++counting.stream_changes;
  need_since.reset();
  spdlog::info(
      "{} stream '{}': {} vertices, {} triangles, {:g} Hz, grid step {:g} mm (StreamInfo "
      "decoded in {:.0f} ms)",
      restart ? "restarted" : "following", d->stream_id, d->vertex_count, d->indices.size() / 3,
      d->frame_rate_hz, d->grid.step_mm,
      std::chrono::duration<double, std::milli>(Clock::now() - started).count());
  const std::lock_guard lock(mutex);
  stream_shared = d;
}

// A republished StreamInfo of the stream being followed (a breathing
// change): the description gains the new message; topology, grid and basis
// must not change, or it is refused.
void Client::Impl::update(v1::StreamInfo info) {
  if (info.vertex_count() != description->vertex_count ||
      info.grid().step_mm() != description->grid.step_mm ||
      info.codec().basis().empty() != (decoder->basis() == nullptr))
    return reject("StreamInfo republished for stream '" + followed_id +
                  "' with another mesh, grid or basis and the same start time");
  auto d = std::make_shared<StreamDescription>(*description);
  info.clear_topology();
  info.mutable_codec()->clear_basis();
  d->info = std::move(info);
  d->frame_rate_hz = d->info.frame_rate_hz();
  description = d;
  spdlog::info("stream '{}' republished its description (breathing {:g} breaths/min)",
               followed_id, d->info.breathing().breaths_per_min());
  const std::lock_guard lock(mutex);
  stream_shared = d;
}

void Client::Impl::take_frames(dds::Reader& reader) {
  reader.take([&](const dds::EnvelopeView& e) {
    if (followed_id.empty() || e.stream_id != followed_id) return;  // not (yet) ours
    if (e.protocol_version != proto::kProtocolVersion)
      return reject("Frame envelope of protocol version " + std::to_string(e.protocol_version));
    Result<v1::Frame> frame = proto::parse_frame(e.payload, followed_id);
    if (!frame) return reject(frame.error().message);
    if (frame->seq() != e.seq)
      return reject("Frame " + std::to_string(frame->seq()) + " in an envelope of seq " +
                    std::to_string(e.seq));
    ++counting.frames_received;
    counting.bytes_received += frame->payload().size();
    chain.offer(std::move(frame).value());
  });
}

void Client::Impl::deliver(const v1::Frame& f, std::span<const std::int32_t> q) {
  std::shared_ptr<Frame> frame = pool->acquire(q.size());
  codec::dequantize(decoder->grid(), q, frame->positions_mm);
  frame->seq = f.seq();
  frame->server_time_ns = f.server_time_ns();
  frame->phase = f.phase();
  frame->phase_fraction = f.phase_fraction();
  frame->volume_ml = f.volume_ml();
  frame->pressure_cmh2o = f.pressure_cmh2o();
  frame->keyframe = f.kind() == v1::FRAME_KIND_KEYFRAME;
  frame->checksum = f.checksum();
  frame->payload_bytes = f.payload().size();
  frame->stream = description;
  frame->decoded_time_ns = system_now_ns();
  std::shared_ptr<const Frame> shared = std::move(frame);
  {
    const std::lock_guard lock(mutex);
    latest_frame = shared;
  }
  const std::lock_guard lock(callback_mutex);
  if (callback) callback(shared);
}

void Client::Impl::maybe_request_keyframe(Clock::time_point now) {
  const auto need = chain.keyframe_needed();
  if (!need || !description) {
    need_since.reset();
    return;
  }
  // A late joiner's keyframe normally arrives with the StreamInfo: give it
  // the reorder wait before asking.
  if (!need_since) need_since = now;
  if (now - *need_since < options.reorder_wait) return;
  if (last_request && now - *last_request < options.keyframe_request_interval) return;
  v1::Control control;
  control.set_stream_id(followed_id);
  control.set_protocol_version(proto::kProtocolVersion);
  control.set_client_id(options.client_id);
  control.set_request_seq(++request_seq);
  control.mutable_keyframe_request()->set_reason(*need);
  control.mutable_keyframe_request()->set_last_good_seq(chain.last_seq());
  const std::string bytes = control.SerializeAsString();
  if (Status s = dds.control.write(followed_id, request_seq, bytes_of(bytes)); !s)
    spdlog::warn("keyframe request: {}", s.error().message);
  ++counting.keyframe_requests;
  last_request = now;
  spdlog::debug("asked for a keyframe ({})", v1::KeyframeRequest::Reason_Name(*need));
}

void Client::Impl::maybe_publish_status(Clock::time_point now) {
  if (options.status_interval.count() <= 0 || followed_id.empty()) return;
  if (now - last_status < options.status_interval) return;
  last_status = now;
  v1::ClientStatus status;
  status.set_stream_id(followed_id);
  status.set_protocol_version(proto::kProtocolVersion);
  status.set_client_id(options.client_id);
  status.set_client_time_ns(system_now_ns());
  status.set_last_seq(chain.last_seq());
  const ChainCounters& c = chain.counters();
  status.set_frames_received(counting.frames_received);
  status.set_frames_decoded(c.decoded);
  status.set_frames_verified(c.verified);
  status.set_checksum_failures(c.checksum_failures);
  status.set_gaps(c.gaps);
  status.set_keyframe_requests(counting.keyframe_requests);
  const std::string bytes = status.SerializeAsString();
  if (Status s = dds.status.write(followed_id, ++status_seq, bytes_of(bytes)); !s)
    spdlog::debug("status: {}", s.error().message);
}

void Client::Impl::publish_stats() {
  const ChainCounters& c = chain.counters();
  Stats s = counting;
  s.frames_decoded = c.decoded;
  s.frames_verified = c.verified;
  s.checksum_failures = c.checksum_failures;
  s.decode_errors = c.decode_errors;
  s.gaps = c.gaps;
  s.rejected_messages += c.decode_errors + c.too_far_ahead;
  const std::lock_guard lock(mutex);
  stats = s;
}

Client::Client(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Client::~Client() {
  impl_->stop = true;
  try {
    impl_->dds.waitset.wake();
  } catch (const std::exception& e) {
    spdlog::warn("client: {}; stopping within 20 ms instead", e.what());
  }
  if (impl_->worker.joinable()) impl_->worker.join();
}

Result<std::unique_ptr<Client>> Client::create(const ClientOptions& options) {
  if (options.max_vertices == 0 || options.max_vertices > codec::kMaxVertexCount)
    return invalid_argument("max_vertices must be in [1, " +
                            std::to_string(codec::kMaxVertexCount) + "]");
  Result<Endpoints> endpoints = open_endpoints(options);
  if (!endpoints) return endpoints.error();
  auto impl = std::make_unique<Impl>(options, std::move(endpoints).value());
  Impl* raw = impl.get();
  std::unique_ptr<Client> client(new Client(std::move(impl)));
  raw->worker = std::thread([raw] { raw->run(); });
  return client;
}

std::shared_ptr<const Frame> Client::latest() const {
  const std::lock_guard lock(impl_->mutex);
  return impl_->latest_frame;
}

std::shared_ptr<const StreamDescription> Client::stream() const {
  const std::lock_guard lock(impl_->mutex);
  return impl_->stream_shared;
}

Stats Client::stats() const {
  const std::lock_guard lock(impl_->mutex);
  return impl_->stats;
}

void Client::on_frame(FrameCallback callback) {
  const std::lock_guard lock(impl_->callback_mutex);
  impl_->callback = std::move(callback);
}

Result<std::vector<StreamSummary>> discover_streams(std::uint32_t domain,
                                                    std::chrono::milliseconds wait,
                                                    const std::string& dds_config) {
  Result<dds::Participant> participant = dds::Participant::create({domain, dds_config});
  if (!participant) return participant.error();
  Result<dds::Reader> reader = dds::Reader::create(*participant, proto::kStreamTopic);
  if (!reader) return reader.error();
  Result<dds::WaitSet> waitset = dds::WaitSet::create(*participant);
  if (!waitset) return waitset.error();
  waitset->attach(*reader);
  std::vector<StreamSummary> found;
  const auto deadline = Clock::now() + wait;
  while (Clock::now() < deadline) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    waitset->wait(std::max(left, std::chrono::milliseconds(0)));
    reader->take([&](const dds::EnvelopeView& e) {
      Result<v1::StreamInfo> info = proto::parse_stream_info(e.payload, e.stream_id);
      if (!info || e.protocol_version != proto::kProtocolVersion) return;
      for (const StreamSummary& s : found)
        if (s.stream_id == info->stream_id()) return;
      found.push_back({info->stream_id(), info->vertex_count(), info->frame_rate_hz()});
    });
  }
  return found;
}

}  // namespace lungstream::sdk
