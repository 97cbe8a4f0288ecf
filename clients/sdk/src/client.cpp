// The client's worker: DDS samples in, verified frames and state changes out.
#include "lungstream/sdk/client.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>

#include "clock_sync.h"
#include "connection.h"
#include "description.h"
#include "frame_chain.h"
#include "frame_pool.h"
#include "log.h"
#include "lungstream/codec/codec.h"
#include "lungstream/proto/dds.h"
#include "lungstream/proto/stream_codec.h"
#include "presentation_counters.h"
#include "presenter.h"
#include "server_clock.h"
#include "thread_name.h"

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

// The stream topic, with room for the StreamInfos of several servers of one
// stream id (keep-last is per instance, not per writer): a second server's
// must not push the first's out before it is taken.
constexpr proto::TopicSpec kStreamInfos{proto::kStreamTopic.name, proto::kStreamTopic.reliability,
                                        proto::kStreamTopic.durability, 8};

Error io_failure(const lungstream::Error& e, const log::CycloneCapture& capture) {
  std::string message = e.message;
  if (!capture.text().empty()) message += " (Cyclone DDS: " + capture.text() + ")";
  return {ErrorCode::io, std::move(message)};
}

BreathingPhase phase_of(v1::BreathingPhase p) {
  switch (p) {
    case v1::BREATHING_PHASE_INHALATION: return BreathingPhase::inhalation;
    case v1::BREATHING_PHASE_EXHALATION: return BreathingPhase::exhalation;
    default: return BreathingPhase::unknown;
  }
}

// How far ahead of this machine's clock a stream may say it started (clock
// skew between hosts): a later start is a forgery that, once followed, would
// make every real restart look like a replay.
constexpr std::int64_t kMaxStartAheadNs = 5'000'000'000;

// The readers of the stream's topics, created together.
struct Readers {
  dds::Reader stream, keyframe, frame;
};

// Per-key state stays bounded: samples under another stream id than
// `stream_id` (none if empty) are dropped inside Cyclone before they create
// an instance, and so are those of stream ids beyond max_stream_ids at once.
lungstream::Result<Readers> create_readers(const dds::Participant& participant,
                                           const ClientOptions& o, const std::string& stream_id) {
  dds::ReaderOptions bounded;
  bounded.only_stream_id = stream_id;
  bounded.max_keys = o.max_stream_ids;
  lungstream::Result<dds::Reader> stream = dds::Reader::create(participant, kStreamInfos, bounded);
  if (!stream) return stream.error();
  lungstream::Result<dds::Reader> keyframe =
      dds::Reader::create(participant, proto::kKeyframeTopic, bounded);
  if (!keyframe) return keyframe.error();
  dds::ReaderOptions frames = bounded;
  frames.reliability = o.frame_delivery == FrameDelivery::best_effort
                           ? proto::Reliability::best_effort
                           : proto::Reliability::reliable;
  frames.history_depth = static_cast<std::int32_t>(o.frame_history);
  lungstream::Result<dds::Reader> frame =
      dds::Reader::create(participant, proto::kFrameTopic, frames);
  if (!frame) return frame.error();
  return Readers{std::move(stream).value(), std::move(keyframe).value(), std::move(frame).value()};
}

// The endpoints a client needs, created together so a failure leaves nothing.
struct Endpoints {
  dds::Participant participant;
  dds::Reader stream, keyframe, frame;
  dds::Writer control, status;
  ClockSync clock_sync;
  dds::WaitSet waitset;
};

// o.client_id is set (the time replies are filtered on it).
Result<Endpoints> open_endpoints(const ClientOptions& o) {
  log::CycloneCapture capture;
  lungstream::Result<dds::Participant> participant =
      dds::Participant::create({o.domain, o.dds_config, o.security_dir});
  if (!participant) return io_failure(participant.error(), capture);
  lungstream::Result<Readers> readers = create_readers(*participant, o, o.stream_id);
  if (!readers) return io_failure(readers.error(), capture);
  lungstream::Result<dds::Writer> control =
      dds::Writer::create(*participant, proto::kControlTopic);
  if (!control) return io_failure(control.error(), capture);
  lungstream::Result<dds::Writer> status = dds::Writer::create(*participant, proto::kStatusTopic);
  if (!status) return io_failure(status.error(), capture);
  ClockSync clock_sync = ClockSync::create(*participant, o.client_id);
  lungstream::Result<dds::WaitSet> waitset = dds::WaitSet::create(*participant);
  if (!waitset) return io_failure(waitset.error(), capture);
  Endpoints e{std::move(participant).value(), std::move(readers->stream),
              std::move(readers->keyframe),   std::move(readers->frame),
              std::move(control).value(),     std::move(status).value(),
              std::move(clock_sync),          std::move(waitset).value()};
  e.waitset.attach(e.stream);
  e.waitset.attach(e.keyframe);
  e.waitset.attach(e.frame);
  if (const dds::Reader* replies = e.clock_sync.replies()) e.waitset.attach(*replies);
  return e;
}

// Workers of clients destroyed from their own callbacks: each finishes its
// callback and frees its client on its own; the next Client::create joins
// those that are done, and unloading the library joins the rest, so no
// thread outlives the library's code.
class Reaper {
 public:
  void adopt(std::thread worker, std::shared_ptr<const std::atomic<bool>> done) {
    const std::lock_guard lock(mutex_);
    workers_.push_back({std::move(worker), std::move(done)});
  }
  void join_finished() {
    const std::lock_guard lock(mutex_);
    for (auto it = workers_.begin(); it != workers_.end();) {
      if (!it->done->load()) {
        ++it;
        continue;
      }
      it->thread.join();
      it = workers_.erase(it);
    }
  }
  ~Reaper() {
    for (Worker& w : workers_) w.thread.join();
  }

 private:
  struct Worker {
    std::thread thread;
    std::shared_ptr<const std::atomic<bool>> done;
  };
  std::mutex mutex_;
  std::vector<Worker> workers_;
};

Reaper& reaper() {
  static Reaper r;
  return r;
}

// A log line about hostile or foreign samples at most once a second, so a
// peer cannot flood the application's log: counts them in between.
class Throttle {
 public:
  // Counts one; returns how many the line that is due now reports, or 0.
  std::uint64_t count(Clock::time_point now) {
    ++unlogged_;
    if (now - last_ < std::chrono::seconds(1)) return 0;
    last_ = now;
    return std::exchange(unlogged_, 0);
  }

 private:
  Clock::time_point last_{};
  std::uint64_t unlogged_ = 0;
};

}  // namespace

// Hidden although Client is exported: nothing outside the library may see it.
struct __attribute__((visibility("hidden"))) Client::Impl {
  Impl(ClientOptions o, Endpoints e)
      : options(std::move(o)),
        dds(std::move(e)),
        chain(options.reorder_wait),
        connection(options.stale_after, options.lost_after),
        server_clock(options.clock) {
    if (options.client_id.empty()) options.client_id = default_client_id();
    followed_id = options.stream_id;
    reader_filter = options.stream_id;
  }

  void run();
  void step();
  void take_stream_infos(Clock::time_point now);
  void take_frames(dds::Reader& reader);
  void adopt(v1::StreamInfo info, std::string server_id, Clock::time_point now);
  void update(v1::StreamInfo info);
  void deliver(const v1::Frame& frame, std::span<const std::int32_t> q);
  void check_server(Clock::time_point now);
  // New readers filtered to `stream_id`; StreamInfos of the writers still
  // matched arrive again on the new stream reader (transient-local).
  void recreate_readers(const std::string& stream_id);
  void maybe_request_keyframe(Clock::time_point now);
  void maybe_publish_status(Clock::time_point now);
  void reject(const std::string& what);
  void foreign(const std::string& what);
  // A StreamInfo of the followed stream id from a writer other than the
  // pinned one while that one's writers are there: reported, not followed,
  // and the stream contested while that writer is there.
  void rival(const std::string& what, const std::string& server);
  // A StreamInfo whose start is not newer than the followed stream's.
  void refuse_replay(const std::string& what);
  void publish_stats();
  void changed(const std::optional<StateEvent>& event);
  // Runs one of the application's callbacks: what it throws is logged and
  // counted, and the worker goes on.
  template <class Call>
  void guard_callback(const char* which, Call&& call) {
    try {
      call();
    } catch (const std::exception& e) {
      ++counting.internal_errors;
      log::error("{} callback threw: {}", which, e.what());
    } catch (...) {
      ++counting.internal_errors;
      log::error("{} callback threw", which);
    }
  }
  // The participant that wrote a sample, cached per writer.
  const std::string& writer_of(const dds::Reader& reader, std::uint64_t publication_handle);

  ClientOptions options;
  Endpoints dds;
  std::string followed_id;  // empty until a stream is chosen
  FrameChain chain;
  Connection connection;
  // The client's clock and the server's relative to it, for any thread.
  ServerClock server_clock;
  // Written by the presenter, read into each ClientStatus.
  PresentationCounters presentation;
  // The followed generation's last frames and the playout delay: sample().
  Presenter presenter{options.presentation};
  std::unique_ptr<proto::StreamDecoder> decoder;
  std::shared_ptr<const StreamDescription> description;
  std::shared_ptr<FramePool> pool = std::make_shared<FramePool>();
  std::string rival_server;  // the newest rival StreamInfo's writer, while it is matched
  std::string reader_filter;  // the stream id the readers filter on (empty: none)
  std::uint64_t keys_refused_by_old_readers = 0;
  // Frames that came before the first StreamInfo (a late joiner's keyframe
  // may), with the server that wrote them.
  std::vector<std::pair<std::string, v1::Frame>> early_frames;
  std::map<std::uint64_t, std::string> writers;  // publication handle -> participant
  const std::string unknown_writer;               // writer_of's answer for a writer not matched

  // Worker-only counters, copied into `stats` under the lock.
  Stats counting;
  std::uint64_t request_seq = 0, status_seq = 0;  // +1 per message, per topic
  std::optional<Clock::time_point> need_since, last_request;
  Clock::time_point last_status{}, last_server_check{};
  Throttle reject_log, foreign_log;

  mutable std::mutex mutex;  // guards latest_frame, stream_shared, stats, state
  std::shared_ptr<const Frame> latest_frame;
  std::shared_ptr<const StreamDescription> stream_shared;
  Stats stats;
  ConnectionState state = ConnectionState::waiting;
  RegistrationStatus registration;  // what the application last set

  // Held while a callback runs, so on_frame()/on_state() return only once
  // the old callback is done; recursive so a callback may call them itself.
  // A callback runs from its own reference, so replacing it from inside
  // does not free what is running.
  std::recursive_mutex callback_mutex;
  std::shared_ptr<const FrameCallback> frame_callback;
  std::shared_ptr<const StateCallback> state_callback;

  std::atomic<bool> stop{false};
  std::thread worker;
  // Set by the worker once it has let go of everything (for the Reaper).
  std::shared_ptr<std::atomic<bool>> worker_done = std::make_shared<std::atomic<bool>>(false);
};

void Client::Impl::run() {
  name_this_thread("lungstream-sdk");
  while (!stop.load(std::memory_order_relaxed)) {
    // Nothing may escape this thread: it would end the host application.
    try {
      step();
    } catch (const std::exception& e) {
      ++counting.internal_errors;
      log::error("client worker: {} (continuing)", e.what());
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    } catch (...) {
      ++counting.internal_errors;
      log::error("client worker: an unknown exception (continuing)");
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
}

void Client::Impl::step() {
  dds.waitset.wait(std::chrono::milliseconds(20));
  const auto now = Clock::now();
  dds.clock_sync.take_replies(followed_id, server_clock);  // first: t4 is read as each is taken
  take_stream_infos(now);
  take_frames(dds.keyframe);
  take_frames(dds.frame);
  // Following any stream: from now on only the followed one's samples make
  // instances, so a peer's many stream ids cannot crowd it out. Not inside
  // a take, which the old readers would not survive.
  if (description && reader_filter != followed_id) recreate_readers(followed_id);
  chain.drain(Clock::now(),
              [this](const v1::Frame& f, std::span<const std::int32_t> q) { deliver(f, q); });
  check_server(Clock::now());
  maybe_request_keyframe(Clock::now());
  if (description)
    dds.clock_sync.maybe_request(followed_id, description->server_id, server_clock, Clock::now());
  maybe_publish_status(Clock::now());
  publish_stats();
}

void Client::Impl::reject(const std::string& what) {
  ++counting.rejected_messages;
  if (const std::uint64_t n = reject_log.count(Clock::now()))
    log::warn("rejected {} message(s); latest: {}", n, what);
}

void Client::Impl::refuse_replay(const std::string& what) {
  ++counting.replays_refused;
  if (const std::uint64_t n = foreign_log.count(Clock::now()))
    log::warn("refused {} replayed StreamInfo(s) of stream '{}'; latest: {}", n, followed_id, what);
}

void Client::Impl::rival(const std::string& what, const std::string& server) {
  ++counting.rival_stream_infos;
  rival_server = server;
  changed(connection.set_contested(true));
  foreign(what);
}

void Client::Impl::foreign(const std::string& what) {
  ++counting.foreign_samples;
  if (const std::uint64_t n = foreign_log.count(Clock::now()))
    log::warn("ignored {} sample(s) of stream '{}' from another server; latest: {}", n,
              followed_id, what);
}

const std::string& Client::Impl::writer_of(const dds::Reader& reader,
                                           std::uint64_t publication_handle) {
  if (const auto it = writers.find(publication_handle); it != writers.end()) return it->second;
  std::string participant = reader.writer_participant(publication_handle);
  // Not known (yet, or any more): asked again next time, never remembered as "".
  if (participant.empty()) return unknown_writer;
  if (writers.size() >= 256) writers.clear();  // hostile churn of writers stays bounded
  return writers[publication_handle] = std::move(participant);
}

void Client::Impl::changed(const std::optional<StateEvent>& event) {
  if (!event) return;
  {
    const std::lock_guard lock(mutex);
    state = event->state;
  }
  log::info("stream '{}': {} ({})", followed_id, to_string(event->state), event->reason);
  const std::lock_guard lock(callback_mutex);
  const std::shared_ptr<const StateCallback> callback = state_callback;
  if (callback && !stop.load(std::memory_order_relaxed))
    guard_callback("state", [&] { (*callback)(*event); });
}

void Client::Impl::take_stream_infos(Clock::time_point now) {
  dds.stream.take([&](const dds::EnvelopeView& e) {
    if (!followed_id.empty() && e.stream_id != followed_id) return;  // another stream's
    if (e.protocol_version != proto::kProtocolVersion)
      return reject("StreamInfo envelope of protocol version " + std::to_string(e.protocol_version));
    lungstream::Result<v1::StreamInfo> info = proto::parse_stream_info(e.payload, e.stream_id);
    if (!info) return reject(info.error().message);
    if (info->stream_start_time_ns() > system_now_ns() + kMaxStartAheadNs)
      return reject("a StreamInfo of stream '" + std::string(e.stream_id) + "' that starts " +
                    std::to_string(info->stream_start_time_ns()) +
                    " ns, more than 5 s ahead of this clock");
    std::string server = writer_of(dds.stream, e.publication_handle);
    if (server.empty()) return;  // its writer left already
    if (!description) return adopt(std::move(info).value(), std::move(server), now);
    const std::int64_t start = info->stream_start_time_ns();
    if (server == description->server_id && start == description->stream_start_time_ns)
      return update(std::move(info).value());  // the same stream, republished
    // Only a newer stream start may follow the pinned one: an older or equal
    // one is a replay (of this server's stream or a recording of it).
    if (start <= description->stream_start_time_ns)
      return refuse_replay("a StreamInfo from server " + server + " that started at " +
                           std::to_string(start) + " ns, not after the followed stream's " +
                           std::to_string(description->stream_start_time_ns) + " ns");
    if (server == description->server_id)  // the pinned server started its stream anew
      return adopt(std::move(info).value(), std::move(server), now);
    // Only once the pinned server's writers left, and only a StreamInfo
    // received since (the readers are recreated then).
    if (!connection.may_be_replaced())
      return rival("a StreamInfo from server " + server + " while " + description->server_id +
                   " is there",
                   server);
    adopt(std::move(info).value(), std::move(server), now);
  });
}

void Client::Impl::adopt(v1::StreamInfo info, std::string server_id, Clock::time_point now) {
  const auto started = Clock::now();
  // The counts are checked against the limits (and the basis against its
  // bytes) before anything is allocated: a small StreamInfo cannot claim a
  // large mesh beyond them.
  lungstream::Result<proto::StreamDecoder> created =
      proto::StreamDecoder::create(info, {options.max_vertices, options.max_triangles});
  if (!created) return reject(created.error().message);
  auto next = std::make_unique<proto::StreamDecoder>(std::move(created).value());
  auto d = std::make_shared<StreamDescription>();
  static_cast<StreamSummary&>(*d) = summarize(info, std::move(server_id));
  d->indices = next->take_indices();
  d->generation = counting.stream_changes + 1;
  const bool restart = description != nullptr;
  chain.reset(next.get(), info.frame_rate_hz());  // all or nothing: a throw leaves the old decoder in use
  decoder = std::move(next);
  description = d;
  followed_id = d->stream_id;
  ++counting.stream_changes;
  need_since.reset();
  log::info(
      "{} stream '{}' (generation {}, server {}): {} vertices, {} triangles, {:g} Hz, grid step "
      "{:g} mm (StreamInfo decoded in {:.0f} ms)",
      restart ? "restarted" : "following", d->stream_id, d->generation, d->server_id,
      d->vertex_count, d->indices.size() / 3, d->frame_rate_hz, d->grid.step_mm,
      std::chrono::duration<double, std::milli>(Clock::now() - started).count());
  {
    const std::lock_guard lock(mutex);
    stream_shared = d;
  }
  // Frames that came first from this server join the chain now.
  for (auto& [server, frame] : early_frames)
    if (server == d->server_id) chain.offer(std::move(frame));
  early_frames.clear();
  changed(connection.adopted(d->generation, now));
  if (rival_server == d->server_id) {  // the rival is the followed server now
    rival_server.clear();
    changed(connection.set_contested(false));
  }
}

void Client::Impl::recreate_readers(const std::string& stream_id) {
  lungstream::Result<Readers> next = create_readers(dds.participant, options, stream_id);
  if (!next) {
    ++counting.internal_errors;
    return log::error("client: cannot recreate the readers: {}", next.error().message);
  }
  for (const dds::Reader* r : {&dds.stream, &dds.keyframe, &dds.frame})
    keys_refused_by_old_readers += r->filtered() + r->refused().rejected;
  // Exchanged, not assigned over: a Reader destroyed whole deletes its DDS
  // reader before the filter Cyclone calls (and detaches it from the waitset).
  const Readers old{std::exchange(dds.stream, std::move(next->stream)),
                    std::exchange(dds.keyframe, std::move(next->keyframe)),
                    std::exchange(dds.frame, std::move(next->frame))};
  dds.waitset.attach(dds.stream);
  dds.waitset.attach(dds.keyframe);
  dds.waitset.attach(dds.frame);
  reader_filter = stream_id;
}

// A republished StreamInfo of the stream being followed (a breathing
// change): the description gains the new parameters; topology, grid and
// basis must not change, or it is refused.
void Client::Impl::update(v1::StreamInfo info) {
  if (info.vertex_count() != description->vertex_count ||
      info.grid().step_mm() != description->grid.step_mm ||
      info.codec().basis().empty() != (decoder->basis() == nullptr))
    return reject("StreamInfo republished for stream '" + followed_id +
                  "' with another mesh, grid or basis and the same start time");
  auto d = std::make_shared<StreamDescription>(*description);
  static_cast<StreamSummary&>(*d) = summarize(info, description->server_id);
  description = d;
  log::info("stream '{}' republished its description (breathing {:g} breaths/min)", followed_id,
            d->breathing.breaths_per_min);
  const std::lock_guard lock(mutex);
  stream_shared = d;
}

void Client::Impl::take_frames(dds::Reader& reader) {
  reader.take([&](const dds::EnvelopeView& e) {
    if (followed_id.empty() || e.stream_id != followed_id) return;  // not (yet) ours
    if (e.protocol_version != proto::kProtocolVersion)
      return reject("Frame envelope of protocol version " + std::to_string(e.protocol_version));
    lungstream::Result<v1::Frame> frame = proto::parse_frame(e.payload, followed_id);
    if (!frame) return reject(frame.error().message);
    if (frame->seq() != e.seq)
      return reject("Frame " + std::to_string(frame->seq()) + " in an envelope of seq " +
                    std::to_string(e.seq));
    const std::string& server = writer_of(reader, e.publication_handle);
    if (!description) {
      if (early_frames.size() >= FrameChain::kMaxPending) early_frames.erase(early_frames.begin());
      early_frames.emplace_back(server, std::move(frame).value());
      return;
    }
    if (server != description->server_id)
      return foreign("frame " + std::to_string(e.seq) + " from server " + server);
    ++counting.frames_received;
    counting.bytes_received += frame->payload().size();
    chain.offer(std::move(frame).value());
  });
}

void Client::Impl::deliver(const v1::Frame& f, std::span<const std::int32_t> q) {
  std::shared_ptr<Frame> frame = pool->acquire(q.size());
  codec::dequantize(decoder->grid(), q, frame->positions_mm);
  frame->seq = f.seq();
  frame->generation = description->generation;
  frame->depicts_time_ns = f.depicts_time_ns();
  frame->published_time_ns = f.server_time_ns();
  frame->phase = phase_of(f.phase());
  frame->phase_fraction = f.phase_fraction();
  frame->volume_ml = f.volume_ml();
  frame->pressure_cmh2o = f.pressure_cmh2o();
  frame->keyframe = f.kind() == v1::FRAME_KIND_KEYFRAME;
  frame->checksum = f.checksum();
  frame->payload_bytes = f.payload().size();
  frame->stream = description;
  frame->contested = connection.contested();
  frame->decoded_time_ns = system_now_ns();
  std::shared_ptr<const Frame> shared = std::move(frame);
  {
    const std::lock_guard lock(mutex);
    latest_frame = shared;
  }
  presenter.add(shared, server_clock.to_server_ns(server_clock.client_now_ns()));
  const PresentationStats shown = presenter.stats();
  presentation.presentation_delay_ms = shown.delay_ms;
  presentation.late_frames = shown.late_frames;
  changed(connection.frame_verified(Clock::now()));
  const std::lock_guard lock(callback_mutex);
  const std::shared_ptr<const FrameCallback> callback = frame_callback;
  if (callback && !stop.load(std::memory_order_relaxed))
    guard_callback("frame", [&] { (*callback)(shared); });
}

// Stale and lost by time; lost, and open to another server, when the
// pinned server's stream writer left.
void Client::Impl::check_server(Clock::time_point now) {
  changed(connection.tick(now));
  if (!description || now - last_server_check < std::chrono::milliseconds(250)) return;
  last_server_check = now;
  const std::vector<std::string> live = dds.stream.matched_writer_participants();
  const auto here = [&](const std::string& p) {
    return std::find(live.begin(), live.end(), p) != live.end();
  };
  if (!rival_server.empty() && !here(rival_server)) {
    rival_server.clear();
    changed(connection.set_contested(false));
  }
  if (connection.may_be_replaced() || here(description->server_id)) return;
  changed(connection.server_gone());
  // StreamInfos that came before the loss are not followed; those of the
  // writers still here come again on the new reader, after it.
  recreate_readers(reader_filter);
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
  if (lungstream::Status s = dds.control.write(followed_id, request_seq, bytes_of(bytes)); !s)
    log::warn("keyframe request: {}", s.error().message);
  ++counting.keyframe_requests;
  last_request = now;
  log::debug("asked for a keyframe ({})", v1::KeyframeRequest::Reason_Name(*need));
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
  {
    const std::lock_guard lock(mutex);
    v1::Registration& r = *status.mutable_registration();
    r.set_quality(static_cast<v1::Registration::Quality>(registration.quality));
    r.set_rms_error_mm(registration.fre_mm);
    r.set_fiducials_used(registration.fiducials_used);
  }
  const ClockEstimate clock = server_clock.estimate();
  status.set_clock_offset_ms(static_cast<double>(clock.offset_ns) / 1e6);
  status.set_clock_uncertainty_ms(clock.valid ? static_cast<double>(clock.uncertainty_ns) / 1e6
                                              : -1.0);
  status.set_presentation_delay_ms(presentation.presentation_delay_ms.load());
  status.set_late_frames(presentation.late_frames.load());
  const std::string bytes = status.SerializeAsString();
  if (lungstream::Status s = dds.status.write(followed_id, ++status_seq, bytes_of(bytes)); !s)
    log::debug("status: {}", s.error().message);
}

void Client::Impl::publish_stats() {
  const ChainCounters& c = chain.counters();
  Stats s = counting;
  s.frames_decoded = c.decoded;
  s.frames_verified = c.verified;
  s.checksum_failures = c.checksum_failures;
  s.decode_errors = c.decode_errors;
  s.gaps = c.gaps;
  s.rejected_messages += c.decode_errors + c.too_far_ahead + c.unchained;
  s.frames_too_far_ahead = c.too_far_ahead;
  s.frames_unchained = c.unchained;
  s.stale_periods = connection.stale_periods();
  for (const dds::Reader* r : {&dds.stream, &dds.keyframe, &dds.frame})
    s.keys_refused += r->filtered() + r->refused().rejected;
  s.keys_refused += keys_refused_by_old_readers;
  const std::lock_guard lock(mutex);
  stats = s;
}

const char* to_string(ConnectionState state) {
  switch (state) {
    case ConnectionState::waiting: return "waiting";
    case ConnectionState::following: return "following";
    case ConnectionState::stale: return "stale";
    case ConnectionState::restarted: return "restarted";
    case ConnectionState::lost: return "lost";
  }
  return "unknown";
}

static_assert(kDefaultFrameHistory == proto::kFrameTopic.history_depth,
              "the reader holds what the protocol's writer keeps by default");
static_assert(kMaxFrameHistory == proto::kMaxFrameHistory, "the protocol's bound");

const char* to_string(FrameDelivery delivery) {
  return delivery == FrameDelivery::best_effort ? "best-effort" : "reliable";
}

Client::~Client() {
  impl_->stop = true;
  // Destroyed from one of its own callbacks: the worker cannot wait for
  // itself, so it finishes the callback, leaves its loop and frees the
  // client (it holds the last reference); the Reaper joins it later.
  if (std::this_thread::get_id() == impl_->worker.get_id()) {
    reaper().adopt(std::move(impl_->worker), impl_->worker_done);
    return;
  }
  try {
    impl_->dds.waitset.wake();
  } catch (const std::exception& e) {
    log::warn("client: {}; stopping within 20 ms instead", e.what());
  }
  if (impl_->worker.joinable()) impl_->worker.join();
}

Result<std::unique_ptr<Client>> Client::create(const ClientOptions& options) {
  if (options.max_vertices == 0 || options.max_vertices > codec::kMaxVertexCount)
    return Error{ErrorCode::invalid_argument, "max_vertices must be in [1, " +
                                                  std::to_string(codec::kMaxVertexCount) + "]"};
  if (options.max_triangles == 0 || options.max_triangles > codec::kMaxTriangleCount)
    return Error{ErrorCode::invalid_argument, "max_triangles must be in [1, " +
                                                  std::to_string(codec::kMaxTriangleCount) + "]"};
  if (options.max_stream_ids == 0)
    return Error{ErrorCode::invalid_argument, "max_stream_ids must be at least 1"};
  if (options.frame_delivery != FrameDelivery::reliable &&
      options.frame_delivery != FrameDelivery::best_effort)
    return Error{ErrorCode::invalid_argument, "frame_delivery must be reliable or best_effort"};
  if (options.frame_history == 0 || options.frame_history > kMaxFrameHistory)
    return Error{ErrorCode::invalid_argument,
                 "frame_history must be in [1, " + std::to_string(kMaxFrameHistory) + "]"};
  if (options.stale_after.count() <= 0 || options.lost_after < options.stale_after)
    return Error{ErrorCode::invalid_argument,
                 "stale_after must be positive and lost_after at least stale_after"};
  log::quiet_protobuf();
  reaper().join_finished();
  ClientOptions named = options;
  if (named.client_id.empty()) named.client_id = default_client_id();
  Result<Endpoints> endpoints = open_endpoints(named);
  if (!endpoints) return endpoints.error();
  auto impl = std::make_shared<Impl>(std::move(named), std::move(endpoints).value());
  std::unique_ptr<Client> client(new Client(impl));
  try {
    impl->worker = std::thread([impl, done = impl->worker_done]() mutable {
      impl->run();
      impl.reset();  // the last reference when the client was destroyed from a callback
      done->store(true);
    });
  } catch (const std::system_error& e) {
    return Error{ErrorCode::internal, std::string("cannot start the worker thread: ") + e.what()};
  }
  log::info(
      "client '{}' joined domain {}{}, predicted frames {}, history {}", impl->options.client_id,
      options.domain == kDefaultDomain ? std::string("(default)") : std::to_string(options.domain),
      options.stream_id.empty() ? "" : ", stream '" + options.stream_id + "'",
      to_string(options.frame_delivery), options.frame_history);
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

ConnectionState Client::state() const {
  const std::lock_guard lock(impl_->mutex);
  return impl_->state;
}

Stats Client::stats() const {
  const std::lock_guard lock(impl_->mutex);
  return impl_->stats;
}

void Client::on_frame(FrameCallback callback) {
  auto next = callback ? std::make_shared<const FrameCallback>(std::move(callback)) : nullptr;
  const std::lock_guard lock(impl_->callback_mutex);
  impl_->frame_callback = std::move(next);
}

void Client::on_state(StateCallback callback) {
  auto next = callback ? std::make_shared<const StateCallback>(std::move(callback)) : nullptr;
  const std::lock_guard lock(impl_->callback_mutex);
  impl_->state_callback = std::move(next);
}

void Client::set_registration(const RegistrationStatus& status) {
  const std::lock_guard lock(impl_->mutex);
  impl_->registration = status;
}

ClockEstimate Client::clock() const { return impl_->server_clock.estimate(); }

std::int64_t Client::to_server_time(std::int64_t client_ns) const {
  return impl_->server_clock.to_server_ns(client_ns);
}

std::int64_t Client::to_client_time(std::int64_t server_ns) const {
  return impl_->server_clock.to_client_ns(server_ns);
}

Result<SampleResult> Client::sample(std::int64_t display_time_ns, const SampleTarget& target) {
  return impl_->presenter.sample(impl_->server_clock.to_server_ns(display_time_ns), target);
}

PresentationStats Client::presentation() const { return impl_->presenter.stats(); }

}  // namespace lungstream::sdk
