// lungstream::dds: the small RAII layer over Cyclone DDS's C API that server
// and clients share. Every entity is a move-only owner that deletes its DDS
// handle (and, through DDS, its children) when it goes; members of the classes
// that hold several are declared in creation order, so destruction runs in
// reverse.
//
// A topic carries the IDL Envelope or SmallEnvelope
// (proto/lungstream/v1/envelope.idl), as its proto::TopicSpec says, with the
// spec's QoS. The domain's configuration comes from
// CYCLONEDDS_URI (Cyclone's own rule) unless a Participant is given an
// explicit one.
//
// Contract: creating an entity returns an io error naming the entity and the
// DDS return code when Cyclone refuses (a bad configuration, an unusable
// network interface); afterwards a failing DDS call is a broken invariant and
// throws std::runtime_error. Readers hand out views of loaned samples that
// stay valid only during the visitor call; nothing here parses a payload
// (see proto.h for that), so hostile envelopes reach the caller as bytes.
#pragma once

#include <dds/dds.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "lungstream/proto/proto.h"
#include "lungstream/result.h"

namespace lungstream::dds {

// Owns one DDS entity handle (0 when empty).
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t handle) : handle_(handle) {}
  ~Entity();
  Entity(Entity&& other) noexcept : handle_(other.release()) {}
  Entity& operator=(Entity&& other) noexcept;
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;

  dds_entity_t handle() const { return handle_; }
  explicit operator bool() const { return handle_ > 0; }
  dds_entity_t release() {
    const dds_entity_t h = handle_;
    handle_ = 0;
    return h;
  }

 private:
  dds_entity_t handle_ = 0;
};

// The DDS domain id a program uses when none is given: Cyclone's default (0,
// or the one its configuration names).
inline constexpr std::uint32_t kDefaultDomain = DDS_DOMAIN_DEFAULT;

struct ParticipantOptions {
  std::uint32_t domain = kDefaultDomain;
  // Cyclone configuration (XML text, or file://PATH, or a comma list of them)
  // for this domain (0 when domain is the default); empty means
  // CYCLONEDDS_URI or Cyclone's defaults. A process configures a domain
  // once: the first participant with a config creates it for the rest of the
  // process, and later configs for the same domain are ignored.
  std::string config;
  // DDS Security: one participant's folder as deploy/security/make-pki.sh
  // writes it (identity, CAs, governance, permissions). Empty: unsecured.
  // A folder that does not validate fails Participant::create, never an
  // unsecured participant.
  std::string security_dir;
};

class Participant {
 public:
  // Errors (io): Cyclone cannot create the domain or the participant, with
  // the reason it gives.
  static Result<Participant> create(const ParticipantOptions& options = {});
  dds_entity_t handle() const { return participant_.handle(); }
  std::uint32_t domain() const { return domain_; }

 private:
  Participant() = default;
  Entity participant_;
  std::uint32_t domain_ = kDefaultDomain;
};

// The QoS of a topic spec as Cyclone QoS, for writer and reader alike.
// Reliable topics block a writer for at most max_blocking when the readers'
// acknowledgements fall behind, then report a timeout.
dds_qos_t* make_qos(const proto::TopicSpec& spec,
                    std::chrono::milliseconds max_blocking = std::chrono::milliseconds(100));

// One received envelope, a view into a loaned sample.
struct EnvelopeView {
  std::string_view stream_id;
  std::uint64_t seq = 0;
  std::uint32_t protocol_version = 0;
  std::span<const std::uint8_t> payload;
  std::int64_t source_timestamp_ns = 0;  // DDS source timestamp of the write
  // The writer of the sample, for Reader::writer_participant.
  std::uint64_t publication_handle = 0;
};

class Writer {
 public:
  // Creates the topic (if this participant has none of that name yet) and a
  // writer with the spec's QoS. Errors (io): Cyclone refuses.
  static Result<Writer> create(const Participant& participant, const proto::TopicSpec& spec);

  // Writes one envelope. Errors (io): a reliable write that timed out waiting
  // for slow readers (the sample is then dropped for them), or DDS refusing
  // the sample; the message names the topic and the return code. On a
  // SmallEnvelope topic, invalid_argument for a payload over
  // proto::kSmallPayloadMaxBytes or a stream id over 128 bytes.
  Status write(std::string_view stream_id, std::uint64_t seq, std::span<const std::uint8_t> payload);
  // The same with an explicit protocol_version in the envelope (tests that
  // publish wrong versions; the server always writes proto::kProtocolVersion).
  Status write(std::string_view stream_id, std::uint64_t seq, std::uint32_t protocol_version,
               std::span<const std::uint8_t> payload);

  // Readers matched now (publication-matched status); 0 when Cyclone cannot
  // say (logged once, never thrown: the frame loop reads it).
  std::uint32_t matched_readers() const;
  std::string_view topic_name() const { return name_; }
  dds_entity_t handle() const { return writer_.handle(); }

 private:
  Writer() = default;
  Entity topic_;
  Entity writer_;
  std::string name_;
  proto::EnvelopeType envelope_ = proto::EnvelopeType::unbounded;
};

// What a reader of untrusted writers keeps (the server's readers of the
// client-to-server topics).
struct ReaderOptions {
  // Not empty: a sample keyed with any other stream id is dropped inside
  // Cyclone (a topic filter, which runs before a new key creates an
  // instance), so foreign keys cost no reader state; Reader::filtered
  // counts them.
  std::string only_stream_id;
  // Reader history per instance; 0: the spec's depth. History is not matched
  // between writer and reader, so a reader may keep more than writers do.
  std::int32_t history_depth = 0;
  // Reliability; empty: the spec's. A best-effort reader matches a reliable
  // writer (and gets no repairs); a reliable one does not match a
  // best-effort writer, so the reader is where the choice is made.
  std::optional<proto::Reliability> reliability;
  // Cyclone's resource limit on instances (-1: none). A sample of a further
  // key is rejected (Reader::refused counts it). Only for readers whose
  // writers are few and trusted to stop: a reliable writer retries a
  // rejected sample, and Cyclone 0.10 cannot delete a reader while a flood
  // of such retries goes on (use max_keys for untrusted writers).
  std::int32_t max_instances = -1;
  // At most this many stream ids (keys) at once, 0: any number. A sample of a
  // further key is dropped inside Cyclone, as only_stream_id drops (so a
  // writer does not retry it; Reader::filtered counts it); a key is forgotten
  // when take() sees its instance end (disposed, or no writers left).
  std::size_t max_keys = 0;
};

// What Cyclone refused on a reader: samples rejected by resource limits and
// samples lost (overwritten or never delivered), as its statuses count them.
struct ReaderRefusals {
  std::uint64_t rejected = 0;
  std::uint64_t lost = 0;
};

class Reader {
 public:
  // Creates the topic and a reader with the spec's QoS (history and limits as
  // options say). Errors (io).
  static Result<Reader> create(const Participant& participant, const proto::TopicSpec& spec,
                               const ReaderOptions& options = {});
  ~Reader();
  Reader(Reader&&) noexcept;
  Reader& operator=(Reader&&) noexcept;

  // Takes every sample available now, at most max_samples, calling visit for
  // each one with valid data (disposals and unregistrations are skipped).
  // Returns the number of samples taken. Never blocks.
  std::size_t take(const std::function<void(const EnvelopeView&)>& visit,
                   std::size_t max_samples = 64);

  // Writers matched now (subscription-matched status); 0 when Cyclone cannot say.
  std::uint32_t matched_writers() const;
  // The DDS participant of a matched writer (its GUID as 32 hex digits), from
  // an EnvelopeView's publication_handle; empty once that writer is gone.
  // Samples of one participant come from one process, so this tells two
  // servers apart.
  std::string writer_participant(std::uint64_t publication_handle) const;
  // The participants of the writers matched now, one entry per writer.
  std::vector<std::string> matched_writer_participants() const;
  std::string_view topic_name() const { return name_; }
  dds_entity_t handle() const { return reader_.handle(); }
  // Samples dropped by the only_stream_id filter so far (thread-safe).
  std::uint64_t filtered() const;
  // Cyclone's rejected and lost counts so far; zeros when Cyclone cannot say.
  ReaderRefusals refused() const;

  struct KeyFilter;

 private:
  Reader() = default;
  // The filter outlives the topic that calls it: declared first.
  std::unique_ptr<KeyFilter> filter_;
  Entity topic_;
  Entity reader_;
  std::string name_;
  proto::EnvelopeType envelope_ = proto::EnvelopeType::unbounded;
};

// Waits for data on several readers, or for wake() from another thread.
class WaitSet {
 public:
  static Result<WaitSet> create(const Participant& participant);
  // Wakes the waitset when reader has data (a read condition on any sample
  // not yet read); reader must outlive the waitset.
  void attach(const Reader& reader);
  // Blocks until some attached reader has data, wake() was called, or timeout.
  // Returns false on timeout.
  bool wait(std::chrono::milliseconds timeout);
  // Thread-safe: makes the current or next wait() return at once.
  void wake();
  // Clears a wake() (call after handling it).
  void reset_wake();

 private:
  WaitSet() = default;
  Entity waitset_;
  Entity guard_;
  std::vector<Entity> conditions_;
};

// A one-line description of a DDS return code ("DDS_RETCODE_TIMEOUT").
std::string retcode_name(dds_return_t rc);

}  // namespace lungstream::dds
