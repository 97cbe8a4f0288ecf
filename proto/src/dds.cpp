// The RAII layer over Cyclone DDS: owners, QoS from the topic specs, envelope
// writes and loaned takes.
#include "lungstream/proto/dds.h"

#include <algorithm>
#include <memory>
#include <stdexcept>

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

// Topic and endpoint for one spec; the topic QoS matches the endpoints'.
// dds_create_writer and dds_create_reader share this signature.
using CreateEndpoint = dds_entity_t (*)(dds_entity_t, dds_entity_t, const dds_qos_t*,
                                        const dds_listener_t*);

Status make_endpoint(const Participant& participant, const proto::TopicSpec& spec,
                     std::string_view kind, CreateEndpoint create, Entity& topic, Entity& endpoint,
                     std::string& name) {
  name = std::string(spec.name);
  const QosPtr qos(make_qos(spec));
  const dds_entity_t t = dds_create_topic(participant.handle(), &lungstream_v1_Envelope_desc,
                                          name.c_str(), qos.get(), nullptr);
  if (t < 0) return refused("topic " + name, t);
  topic = Entity(t);
  const dds_entity_t e = create(participant.handle(), t, qos.get(), nullptr);
  if (e < 0) return refused(std::string(kind) + " on " + name, e);
  endpoint = Entity(e);
  return Ok{};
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
    if (const Status valid = check_security_folder(options.security_dir); !valid)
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
  const Status made =
      make_endpoint(participant, spec, "writer", &dds_create_writer, w.topic_, w.writer_, w.name_);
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
  const std::string id(stream_id);  // the envelope wants a NUL-terminated string
  lungstream_v1_Envelope envelope{};
  envelope.stream_id = const_cast<char*>(id.c_str());
  envelope.seq = seq;
  envelope.protocol_version = protocol_version;
  envelope.payload._maximum = envelope.payload._length = static_cast<std::uint32_t>(payload.size());
  // DDS serializes the sample before dds_write returns and never writes to it.
  envelope.payload._buffer = const_cast<std::uint8_t*>(payload.data());
  envelope.payload._release = false;
  const dds_return_t rc = dds_write(writer_.handle(), &envelope);
  if (rc < 0) return io_error("DDS: write on " + name_ + " failed: " + retcode_name(rc));
  return Ok{};
}

std::uint32_t Writer::matched_readers() const {
  dds_publication_matched_status_t status{};
  check(dds_get_publication_matched_status(writer_.handle(), &status), "publication matched status");
  return status.current_count;
}

Result<Reader> Reader::create(const Participant& participant, const proto::TopicSpec& spec) {
  Reader r;
  const Status made =
      make_endpoint(participant, spec, "reader", &dds_create_reader, r.topic_, r.reader_, r.name_);
  if (!made) return made.error();
  return r;
}

std::size_t Reader::take(const std::function<void(const EnvelopeView&)>& visit,
                         std::size_t max_samples) {
  constexpr std::size_t kBatch = 16;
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
      if (!infos[i].valid_data) continue;
      const auto* e = static_cast<const lungstream_v1_Envelope*>(samples[i]);
      EnvelopeView view;
      view.stream_id = e->stream_id != nullptr ? std::string_view(e->stream_id) : std::string_view{};
      view.seq = e->seq;
      view.protocol_version = e->protocol_version;
      view.payload = {e->payload._buffer, e->payload._length};
      view.source_timestamp_ns = infos[i].source_timestamp;
      view.publication_handle = infos[i].publication_handle;
      visit(view);
    }
    taken += static_cast<std::size_t>(n);
    if (static_cast<std::uint32_t>(n) < want) break;
  }
  return taken;
}

std::uint32_t Reader::matched_writers() const {
  dds_subscription_matched_status_t status{};
  check(dds_get_subscription_matched_status(reader_.handle(), &status),
        "subscription matched status");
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
