// The RAII layer over Cyclone DDS: owners, QoS from the topic specs, envelope
// writes and loaned takes.
#include "lungstream/proto/dds.h"

#include <algorithm>
#include <atomic>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <type_traits>
#include <unordered_set>

#include <spdlog/spdlog.h>

#include "lungstream/proto/security.h"
#include "lungstream/v1/envelope.h"

namespace lungstream::dds {
namespace {

struct QosDeleter {
  void operator()(dds_qos_t* qos) const { dds_delete_qos(qos); }
};
using QosPtr = std::unique_ptr<dds_qos_t, QosDeleter>;

Error refused(std::string_view what, dds_return_t rc) {
  return io_error("DDS: cannot create " + std::string(what) + ": " + retcode_name(rc));
}

void check(dds_return_t rc, std::string_view what) {
  if (rc < 0) throw std::runtime_error("DDS: " + std::string(what) + " failed: " + retcode_name(rc));
}

// For the status reads the stats path makes every frame: a failure there must
// not end the stream, so it is logged (once per process) and the caller
// reports zeros.
bool status_read(dds_return_t rc, std::string_view what) {
  static std::atomic<bool> logged{false};
  if (rc >= 0) return true;
  if (!logged.exchange(true))
    spdlog::warn("DDS: {} failed: {} (reported as 0 from now on)", what, retcode_name(rc));
  return false;
}

const dds_topic_descriptor_t* descriptor(proto::EnvelopeType envelope) {
  return envelope == proto::EnvelopeType::small ? &lungstream_v1_SmallEnvelope_desc
                                                : &lungstream_v1_Envelope_desc;
}

// Topic and endpoint for one spec; the topic QoS matches the endpoints'. A
// filter, when given, is set on the topic before the endpoint exists (Cyclone
// reads it unlocked). dds_create_writer and dds_create_reader share this
// signature.
using CreateEndpoint = dds_entity_t (*)(dds_entity_t, dds_entity_t, const dds_qos_t*,
                                        const dds_listener_t*);

Status make_endpoint(const Participant& participant, const proto::TopicSpec& spec,
                     const dds_qos_t* qos, std::string_view kind, CreateEndpoint create,
                     Entity& topic, Entity& endpoint, std::string& name,
                     const dds_topic_filter* filter = nullptr) {
  name = std::string(spec.name);
  const dds_entity_t t =
      dds_create_topic(participant.handle(), descriptor(spec.envelope), name.c_str(), qos, nullptr);
  if (t < 0) return refused("topic " + name, t);
  topic = Entity(t);
  if (filter != nullptr)
    if (const dds_return_t rc = dds_set_topic_filter_extended(t, filter); rc < 0)
      return refused("filter on " + name, rc);
  const dds_entity_t e = create(participant.handle(), t, qos, nullptr);
  if (e < 0) return refused(std::string(kind) + " on " + name, e);
  endpoint = Entity(e);
  return Ok{};
}

constexpr std::size_t kSmallStreamIdMax = sizeof(lungstream_v1_SmallEnvelope::stream_id) - 1;

const char* stream_id_of(const lungstream_v1_Envelope& e) { return e.stream_id; }
const char* stream_id_of(const lungstream_v1_SmallEnvelope& e) { return e.stream_id; }

template <typename Sample>
dds_return_t write_envelope(dds_entity_t writer, std::string_view stream_id, std::uint64_t seq,
                            std::uint32_t protocol_version, std::span<const std::uint8_t> payload) {
  Sample envelope{};
  std::string id;  // the unbounded envelope wants a NUL-terminated string
  if constexpr (std::is_same_v<Sample, lungstream_v1_SmallEnvelope>) {
    stream_id.copy(envelope.stream_id, kSmallStreamIdMax);
  } else {
    id = std::string(stream_id);
    envelope.stream_id = id.data();
  }
  envelope.seq = seq;
  envelope.protocol_version = protocol_version;
  envelope.payload._maximum = envelope.payload._length = static_cast<std::uint32_t>(payload.size());
  // DDS serializes the sample before dds_write returns and never writes to it.
  envelope.payload._buffer = const_cast<std::uint8_t*>(payload.data());
  envelope.payload._release = false;
  return dds_write(writer, &envelope);
}

template <typename Sample>
EnvelopeView view_of(const void* sample, const dds_sample_info_t& info) {
  const auto* e = static_cast<const Sample*>(sample);
  EnvelopeView view;
  const char* id = stream_id_of(*e);
  view.stream_id = id != nullptr ? std::string_view(id) : std::string_view{};
  view.seq = e->seq;
  view.protocol_version = e->protocol_version;
  view.payload = {e->payload._buffer, e->payload._length};
  view.source_timestamp_ns = info.source_timestamp;
  view.publication_handle = info.publication_handle;
  return view;
}

}  // namespace

Entity::~Entity() {
  if (handle_ > 0) dds_delete(handle_);
}

Entity& Entity::operator=(Entity&& other) noexcept {
  if (this != &other) {
    if (handle_ > 0) dds_delete(handle_);
    handle_ = other.release();
  }
  return *this;
}

std::string retcode_name(dds_return_t rc) {
  const char* text = dds_strretcode(rc);
  return text != nullptr ? std::string(text) : "DDS return code " + std::to_string(rc);
}

Result<Participant> Participant::create(const ParticipantOptions& options) {
  Participant p;
  p.domain_ = options.domain;
  if (!options.config.empty()) {
    // An explicit configuration needs an explicit domain id; Cyclone's own
    // default is 0.
    if (p.domain_ == kDefaultDomain) p.domain_ = 0;
    // The domain is left to live as long as the process: deleting it would
    // delete every participant in it, other clients' included. A domain this
    // process configured already keeps its first configuration.
    const dds_entity_t d = dds_create_domain(p.domain_, options.config.c_str());
    if (d < 0 && d != DDS_RETCODE_PRECONDITION_NOT_MET)
      return io_error("DDS: cannot create domain " + std::to_string(p.domain_) +
                      " with the given configuration: " + retcode_name(d));
  }
  // Fail closed: a security folder that does not validate is an error here,
  // never a participant without security.
  const QosPtr qos(dds_create_qos());
  if (!options.security_dir.empty()) {
    const std::optional<std::uint32_t> domain =
        p.domain_ == kDefaultDomain ? std::nullopt : std::optional(p.domain_);
    if (const Status valid = check_security_folder(options.security_dir, domain); !valid)
      return valid.error();
    if (const Status set = add_security_properties(qos.get(), options.security_dir); !set)
      return set.error();
  }
  const dds_entity_t h = dds_create_participant(p.domain_, qos.get(), nullptr);
  if (h < 0)
    return io_error("DDS: cannot create a participant in domain " +
                    (p.domain_ == kDefaultDomain ? std::string("(default)")
                                                 : std::to_string(p.domain_)) +
                    ": " + retcode_name(h) +
                    (options.security_dir.empty()
                         ? " (check CYCLONEDDS_URI and the network interface)"
                         : " (Cyclone's DDS Security refused --security " + options.security_dir +
                               "; its log says why)"));
  p.participant_ = Entity(h);
  return p;
}

dds_qos_t* make_qos(const proto::TopicSpec& spec, std::chrono::milliseconds max_blocking) {
  dds_qos_t* qos = dds_create_qos();
  if (spec.reliability == proto::Reliability::reliable)
    dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(max_blocking.count()));
  else
    dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_durability(qos, spec.durability == proto::Durability::transient_local
                               ? DDS_DURABILITY_TRANSIENT_LOCAL
                               : DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, spec.history_depth);
  // A reader keeps every sample in order of writing, per stream id.
  dds_qset_destination_order(qos, DDS_DESTINATIONORDER_BY_RECEPTION_TIMESTAMP);
  return qos;
}

Result<Writer> Writer::create(const Participant& participant, const proto::TopicSpec& spec) {
  Writer w;
  w.envelope_ = spec.envelope;
  const QosPtr qos(make_qos(spec));
  const Status made = make_endpoint(participant, spec, qos.get(), "writer", &dds_create_writer,
                                    w.topic_, w.writer_, w.name_);
  if (!made) return made.error();
  return w;
}

Status Writer::write(std::string_view stream_id, std::uint64_t seq,
                     std::span<const std::uint8_t> payload) {
  return write(stream_id, seq, proto::kProtocolVersion, payload);
}

Status Writer::write(std::string_view stream_id, std::uint64_t seq, std::uint32_t protocol_version,
                     std::span<const std::uint8_t> payload) {
  if (payload.size() > UINT32_MAX) return invalid_argument("DDS: payload too large for an envelope");
  dds_return_t rc = 0;
  if (envelope_ == proto::EnvelopeType::small) {
    if (payload.size() > proto::kSmallPayloadMaxBytes || stream_id.size() > kSmallStreamIdMax)
      return invalid_argument("DDS: " + std::to_string(payload.size()) + "-byte payload or " +
                              std::to_string(stream_id.size()) + "-byte stream id too large for " +
                              name_);
    rc = write_envelope<lungstream_v1_SmallEnvelope>(writer_.handle(), stream_id, seq,
                                                     protocol_version, payload);
  } else {
    rc = write_envelope<lungstream_v1_Envelope>(writer_.handle(), stream_id, seq, protocol_version,
                                                payload);
  }
  if (rc < 0) return io_error("DDS: write on " + name_ + " failed: " + retcode_name(rc));
  return Ok{};
}

std::uint32_t Writer::matched_readers() const {
  dds_publication_matched_status_t status{};
  if (!status_read(dds_get_publication_matched_status(writer_.handle(), &status),
                   "publication matched status of " + name_))
    return 0;
  return status.current_count;
}

// Runs on Cyclone's receive thread (admit) and the reader's (forget).
struct Reader::KeyFilter {
  std::string stream_id;      // empty: any
  std::size_t max_keys = 0;   // 0: any number
  std::atomic<std::uint64_t> dropped{0};
  std::mutex mutex;
  std::unordered_set<std::string> keys;  // guarded by mutex; with max_keys only

  bool admit(const char* id) {
    const bool admitted = id != nullptr && (stream_id.empty() || stream_id == id) && room_for(id);
    if (!admitted) dropped.fetch_add(1, std::memory_order_relaxed);
    return admitted;
  }
  void forget(const char* id) {
    if (max_keys == 0 || id == nullptr) return;
    const std::lock_guard lock(mutex);
    keys.erase(id);
  }

 private:
  bool room_for(const char* id) {
    if (max_keys == 0) return true;
    const std::lock_guard lock(mutex);
    if (keys.count(id) > 0) return true;
    if (keys.size() >= max_keys) return false;
    keys.emplace(id);
    return true;
  }
};

Reader::~Reader() = default;
Reader::Reader(Reader&&) noexcept = default;
Reader& Reader::operator=(Reader&&) noexcept = default;

namespace {

// Runs on Cyclone's receive thread for every sample of a key the reader has
// no instance of yet, before the instance is made.
template <typename Sample>
bool admitted_key(const void* sample, void* arg) {
  return static_cast<Reader::KeyFilter*>(arg)->admit(
      stream_id_of(*static_cast<const Sample*>(sample)));
}

}  // namespace

Result<Reader> Reader::create(const Participant& participant, const proto::TopicSpec& spec,
                              const ReaderOptions& options) {
  Reader r;
  r.envelope_ = spec.envelope;
  proto::TopicSpec qos_spec = spec;
  if (options.history_depth > 0) qos_spec.history_depth = options.history_depth;
  if (options.reliability) qos_spec.reliability = *options.reliability;
  const QosPtr qos(make_qos(qos_spec));
  if (options.max_instances > 0)
    dds_qset_resource_limits(qos.get(), DDS_LENGTH_UNLIMITED, options.max_instances,
                             DDS_LENGTH_UNLIMITED);
  dds_topic_filter filter{};
  if (!options.only_stream_id.empty() || options.max_keys > 0) {
    r.filter_ = std::make_unique<KeyFilter>();
    r.filter_->stream_id = options.only_stream_id;
    r.filter_->max_keys = options.max_keys;
    filter.mode = DDS_TOPIC_FILTER_SAMPLE_ARG;
    filter.f.sample_arg = spec.envelope == proto::EnvelopeType::small
                              ? &admitted_key<lungstream_v1_SmallEnvelope>
                              : &admitted_key<lungstream_v1_Envelope>;
    filter.arg = r.filter_.get();
  }
  const Status made = make_endpoint(participant, spec, qos.get(), "reader", &dds_create_reader,
                                    r.topic_, r.reader_, r.name_, r.filter_ ? &filter : nullptr);
  if (!made) return made.error();
  return r;
}

std::size_t Reader::take(const std::function<void(const EnvelopeView&)>& visit,
                         std::size_t max_samples) {
  constexpr std::size_t kBatch = 16;
  const bool small = envelope_ == proto::EnvelopeType::small;
  std::size_t taken = 0;
  while (taken < max_samples) {
    void* samples[kBatch] = {};
    dds_sample_info_t infos[kBatch];
    const auto want = static_cast<std::uint32_t>(std::min(kBatch, max_samples - taken));
    const dds_return_t n = dds_take(reader_.handle(), samples, infos, want, want);
    check(n, "take on " + name_);
    if (n == 0) break;
    // The loan goes back even when visit throws.
    struct Loan {
      dds_entity_t reader;
      void** samples;
      dds_return_t n;
      ~Loan() { dds_return_loan(reader, samples, n); }
    } loan{reader_.handle(), samples, n};
    for (dds_return_t i = 0; i < n; ++i) {
      // Its instance ends once taken: the key no longer counts (the sample
      // holds the key fields even without valid data).
      if (filter_ && infos[i].instance_state != DDS_IST_ALIVE)
        filter_->forget(small ? stream_id_of(*static_cast<lungstream_v1_SmallEnvelope*>(samples[i]))
                              : stream_id_of(*static_cast<lungstream_v1_Envelope*>(samples[i])));
      if (!infos[i].valid_data) continue;
      visit(small ? view_of<lungstream_v1_SmallEnvelope>(samples[i], infos[i])
                  : view_of<lungstream_v1_Envelope>(samples[i], infos[i]));
    }
    taken += static_cast<std::size_t>(n);
    if (static_cast<std::uint32_t>(n) < want) break;
  }
  return taken;
}

std::uint64_t Reader::filtered() const {
  return filter_ ? filter_->dropped.load(std::memory_order_relaxed) : 0;
}

ReaderRefusals Reader::refused() const {
  dds_sample_rejected_status_t rejected{};
  dds_sample_lost_status_t lost{};
  if (!status_read(dds_get_sample_rejected_status(reader_.handle(), &rejected),
                   "sample rejected status of " + name_) ||
      !status_read(dds_get_sample_lost_status(reader_.handle(), &lost),
                   "sample lost status of " + name_))
    return {};
  return {rejected.total_count, lost.total_count};
}

std::uint32_t Reader::matched_writers() const {
  dds_subscription_matched_status_t status{};
  if (!status_read(dds_get_subscription_matched_status(reader_.handle(), &status),
                   "subscription matched status of " + name_))
    return 0;
  return status.current_count;
}

std::string Reader::writer_participant(std::uint64_t publication_handle) const {
  dds_builtintopic_endpoint_t* writer =
      dds_get_matched_publication_data(reader_.handle(), publication_handle);
  if (writer == nullptr) return {};
  static constexpr char kHex[] = "0123456789abcdef";
  std::string id;
  for (const std::uint8_t byte : writer->participant_key.v) {
    id += kHex[byte >> 4];
    id += kHex[byte & 0xf];
  }
  dds_builtintopic_free_endpoint(writer);
  return id;
}

std::vector<std::string> Reader::matched_writer_participants() const {
  std::vector<dds_instance_handle_t> handles(16);
  for (;;) {
    const dds_return_t n =
        dds_get_matched_publications(reader_.handle(), handles.data(), handles.size());
    check(n, "matched publications of " + name_);
    if (static_cast<std::size_t>(n) <= handles.size()) {
      handles.resize(static_cast<std::size_t>(n));
      break;
    }
    handles.resize(static_cast<std::size_t>(n));
  }
  std::vector<std::string> participants;
  for (const dds_instance_handle_t h : handles)
    if (std::string id = writer_participant(h); !id.empty()) participants.push_back(std::move(id));
  return participants;
}

Result<WaitSet> WaitSet::create(const Participant& participant) {
  WaitSet w;
  const dds_entity_t ws = dds_create_waitset(participant.handle());
  if (ws < 0) return refused("waitset", ws);
  w.waitset_ = Entity(ws);
  const dds_entity_t guard = dds_create_guardcondition(participant.handle());
  if (guard < 0) return refused("guard condition", guard);
  w.guard_ = Entity(guard);
  check(dds_waitset_attach(ws, guard, guard), "attach guard condition");
  return w;
}

void WaitSet::attach(const Reader& reader) {
  const dds_entity_t condition = dds_create_readcondition(reader.handle(), DDS_ANY_STATE);
  check(condition, "read condition on " + std::string(reader.topic_name()));
  conditions_.emplace_back(condition);
  check(dds_waitset_attach(waitset_.handle(), condition, condition), "attach read condition");
}

bool WaitSet::wait(std::chrono::milliseconds timeout) {
  const dds_return_t n = dds_waitset_wait(waitset_.handle(), nullptr, 0, DDS_MSECS(timeout.count()));
  check(n, "waitset wait");
  return n > 0;
}

void WaitSet::wake() { check(dds_set_guardcondition(guard_.handle(), true), "wake waitset"); }

void WaitSet::reset_wake() {
  check(dds_set_guardcondition(guard_.handle(), false), "reset waitset");
}

}  // namespace lungstream::dds
