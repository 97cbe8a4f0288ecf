// Parsers for the protocol messages: size bound, protobuf parse, version and
// stream id checks, each failure one line that names the message.
#include <google/protobuf/io/coded_stream.h>

#include <string>

#include "lungstream/proto/proto.h"

namespace lungstream::proto {
namespace {

template <typename Message>
Result<Message> parse(std::span<const std::uint8_t> bytes, std::string_view expected_stream_id,
                      std::string_view what) {
  if (bytes.size() > kMaxMessageBytes)
    return parse_error(std::string(what) + ": " + std::to_string(bytes.size()) +
                       " bytes is more than the limit of " + std::to_string(kMaxMessageBytes));
  Message message;
  google::protobuf::io::CodedInputStream input(bytes.data(), static_cast<int>(bytes.size()));
  // Nesting in our schema is shallow; a deep recursion is hostile input.
  input.SetRecursionLimit(16);
  if (!message.MergeFromCodedStream(&input) || !input.ConsumedEntireMessage())
    return parse_error(std::string(what) + ": not a valid protobuf message (" +
                       std::to_string(bytes.size()) + " bytes)");
  if (message.protocol_version() != kProtocolVersion)
    return parse_error(std::string(what) + ": protocol version " +
                       std::to_string(message.protocol_version()) + " is not the supported " +
                       std::to_string(kProtocolVersion));
  if (!expected_stream_id.empty() && message.stream_id() != expected_stream_id)
    return invalid_argument(std::string(what) + ": stream id '" + message.stream_id() +
                            "' is not the expected '" + std::string(expected_stream_id) + "'");
  return message;
}

}  // namespace

Result<v1::StreamInfo> parse_stream_info(std::span<const std::uint8_t> bytes,
                                         std::string_view expected_stream_id) {
  return parse<v1::StreamInfo>(bytes, expected_stream_id, "StreamInfo");
}

Result<v1::Frame> parse_frame(std::span<const std::uint8_t> bytes,
                              std::string_view expected_stream_id) {
  return parse<v1::Frame>(bytes, expected_stream_id, "Frame");
}

Result<v1::Control> parse_control(std::span<const std::uint8_t> bytes,
                                  std::string_view expected_stream_id) {
  return parse<v1::Control>(bytes, expected_stream_id, "Control");
}

Result<v1::ClientStatus> parse_client_status(std::span<const std::uint8_t> bytes,
                                             std::string_view expected_stream_id) {
  return parse<v1::ClientStatus>(bytes, expected_stream_id, "ClientStatus");
}

Result<v1::BreathSamples> parse_breath_samples(std::span<const std::uint8_t> bytes,
                                               std::string_view expected_stream_id) {
  return parse<v1::BreathSamples>(bytes, expected_stream_id, "BreathSamples");
}

Result<v1::TimeRequest> parse_time_request(std::span<const std::uint8_t> bytes,
                                           std::string_view expected_stream_id) {
  return parse<v1::TimeRequest>(bytes, expected_stream_id, "TimeRequest");
}

Result<v1::TimeReply> parse_time_reply(std::span<const std::uint8_t> bytes,
                                       std::string_view expected_stream_id) {
  return parse<v1::TimeReply>(bytes, expected_stream_id, "TimeReply");
}

}  // namespace lungstream::proto
