#include "stream_publisher.h"

#include <spdlog/spdlog.h>

namespace lungstream::server {

StreamPublisher::StreamPublisher(dds::Participant participant, dds::Writer stream,
                                 dds::Writer keyframes, dds::Writer frames, std::string stream_id)
    : participant_(std::move(participant)),
      stream_writer_(std::move(stream)),
      keyframe_writer_(std::move(keyframes)),
      frame_writer_(std::move(frames)),
      stream_id_(std::move(stream_id)) {}

Result<StreamPublisher> StreamPublisher::create(const PublisherOptions& options) {
  dds::ParticipantOptions participant_options;
  participant_options.domain = options.domain.value_or(dds::kDefaultDomain);
  participant_options.config = options.dds_config;
  participant_options.security_dir = options.security_dir;
  auto participant = dds::Participant::create(participant_options);
  if (!participant) return participant.error();
  auto stream = dds::Writer::create(*participant, proto::kStreamTopic);
  if (!stream) return stream.error();
  auto keyframes = dds::Writer::create(*participant, proto::kKeyframeTopic);
  if (!keyframes) return keyframes.error();
  proto::TopicSpec frame_topic = proto::kFrameTopic;
  frame_topic.history_depth = options.frame_history;
  auto frames = dds::Writer::create(*participant, frame_topic);
  if (!frames) return frames.error();
  spdlog::info("DDS domain {}: stream {} on {}, {}, {} (reliable, history {})",
               options.domain ? std::to_string(*options.domain) : std::string("(default)"),
               options.stream_id, proto::kStreamTopic.name, proto::kKeyframeTopic.name,
               proto::kFrameTopic.name, options.frame_history);
  return StreamPublisher(std::move(participant).value(), std::move(stream).value(),
                         std::move(keyframes).value(), std::move(frames).value(),
                         options.stream_id);
}

Status StreamPublisher::publish(dds::Writer& writer, std::uint64_t seq,
                                const google::protobuf::MessageLite& message, std::size_t* bytes) {
  const std::size_t size = message.ByteSizeLong();
  buffer_.resize(size);
  if (!message.SerializeToArray(buffer_.data(), static_cast<int>(size)))
    throw std::runtime_error("protobuf: cannot serialize a " + message.GetTypeName());
  if (bytes != nullptr) *bytes = size;
  return writer.write(stream_id_, seq, buffer_);
}

Status StreamPublisher::publish_stream_info(const v1::StreamInfo& info) {
  // The envelope seq of StreamInfo counts its versions (+1 per republish).
  return publish(stream_writer_, ++stream_info_seq_, info, nullptr);
}

Result<std::size_t> StreamPublisher::publish_frame(const v1::Frame& frame) {
  dds::Writer& writer = frame.kind() == v1::FRAME_KIND_KEYFRAME ? keyframe_writer_ : frame_writer_;
  std::size_t bytes = 0;
  if (auto status = publish(writer, frame.seq(), frame, &bytes); !status) return status.error();
  return bytes;
}

MatchedReaders StreamPublisher::matched_readers() const {
  return {stream_writer_.matched_readers(), keyframe_writer_.matched_readers(),
          frame_writer_.matched_readers()};
}

}  // namespace lungstream::server
