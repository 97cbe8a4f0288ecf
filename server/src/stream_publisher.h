// The DDS side of one stream: a participant in the configured domain and
// writers for StreamInfo (transient-local), keyframes (transient-local) and
// predicted frames (volatile). The client-to-server topics are read by the
// ControlReceiver, on this participant.
//
// Contract: create returns an io Error when Cyclone refuses the domain, its
// configuration or an entity. Publishing returns an io Error when a reliable
// write times out on slow readers or DDS refuses the sample (the caller
// decides; the stream goes on). Not thread-safe; the frame loop owns it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "lungstream/proto/dds.h"
#include "lungstream/proto/proto.h"

namespace lungstream::server {

struct PublisherOptions {
  std::string stream_id;
  std::optional<std::uint32_t> domain;  // empty: Cyclone's default
  std::string dds_config;               // empty: CYCLONEDDS_URI
  std::string security_dir;             // empty: unsecured
  // The frame writer's history per stream: what a reliable reader may still
  // get repaired.
  std::int32_t frame_history = proto::kFrameTopic.history_depth;
};

struct MatchedReaders {
  std::uint32_t stream = 0, keyframe = 0, frame = 0;
};

class StreamPublisher {
 public:
  static Result<StreamPublisher> create(const PublisherOptions& options);

  Status publish_stream_info(const v1::StreamInfo& info);
  // On the keyframe or the frame topic by frame.kind(). Returns the bytes of
  // the serialized Frame.
  Result<std::size_t> publish_frame(const v1::Frame& frame);

  MatchedReaders matched_readers() const;
  std::uint32_t domain() const { return participant_.domain(); }
  const dds::Participant& participant() const { return participant_; }

 private:
  StreamPublisher(dds::Participant participant, dds::Writer stream, dds::Writer keyframes,
                  dds::Writer frames, std::string stream_id);
  Status publish(dds::Writer& writer, std::uint64_t seq,
                 const google::protobuf::MessageLite& message, std::size_t* bytes);

  // Creation order; destruction runs in reverse.
  dds::Participant participant_;
  dds::Writer stream_writer_;
  dds::Writer keyframe_writer_;
  dds::Writer frame_writer_;
  std::string stream_id_;
  std::uint64_t stream_info_seq_ = 0;
  std::vector<std::uint8_t> buffer_;
};

}  // namespace lungstream::server
