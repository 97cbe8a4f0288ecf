// lungstream::proto: the wire shared by server and clients.
//
// The payload types are the protobuf messages of proto/lungstream/v1/*.proto
// (namespace lungstream::v1); the DDS sample type is the IDL Envelope of
// proto/lungstream/v1/envelope.idl (C type lungstream_v1_Envelope, descriptor
// lungstream_v1_Envelope_desc, from "lungstream/v1/envelope.h"). This header
// adds what both ends must agree on beyond the schemas: the protocol version,
// the topic names and their QoS, and parsers that refuse messages of another
// version or of absurd size. The parsers are safe to use for untrusted input.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "lungstream/result.h"
#include "lungstream/v1/breath.pb.h"
#include "lungstream/v1/control.pb.h"
#include "lungstream/v1/frame.pb.h"
#include "lungstream/v1/stream.pb.h"
#include "lungstream/v1/time.pb.h"

namespace lungstream::proto {

// The protocol version of this schema. Every message carries it in
// protocol_version and the Envelope repeats it; a reader refuses any other.
inline constexpr std::uint32_t kProtocolVersion = 2;

// The largest serialized message a parser accepts. A StreamInfo of a
// 16M-vertex mesh with a basis stays well below it.
inline constexpr std::size_t kMaxMessageBytes = std::size_t{512} << 20;

enum class Reliability { best_effort, reliable };
enum class Durability { volatile_, transient_local };
// Which IDL type a topic carries: Envelope (unbounded) or SmallEnvelope,
// whose payload Cyclone bounds at kSmallPayloadMaxBytes (a larger sample is
// dropped by its deserializer, before any reader history holds it).
enum class EnvelopeType { unbounded, small };

// The payload bound of SmallEnvelope (envelope.idl says the same number).
inline constexpr std::size_t kSmallPayloadMaxBytes = 64 * 1024;

// A topic of the protocol: its DDS name (part of the contract), the QoS
// both ends create it with and its sample type. history_depth is per
// instance (per stream id).
struct TopicSpec {
  std::string_view name;
  Reliability reliability;
  Durability durability;
  std::int32_t history_depth;
  EnvelopeType envelope = EnvelopeType::unbounded;
};

// StreamInfo: a late joiner gets it at once.
inline constexpr TopicSpec kStreamTopic{"lungstream/v1/stream", Reliability::reliable,
                                        Durability::transient_local, 1};
// Frames of kind KEYFRAME: a late joiner decodes from the newest one.
inline constexpr TopicSpec kKeyframeTopic{"lungstream/v1/keyframe", Reliability::reliable,
                                          Durability::transient_local, 1};
// Frames of kind PREDICTED: each names the frame it is predicted from.
inline constexpr TopicSpec kFrameTopic{"lungstream/v1/frame", Reliability::reliable,
                                       Durability::volatile_, 4};
// The most frames of kFrameTopic either end may keep instead (server
// --frame-history, the SDK's ClientOptions::frame_history): two seconds at
// 60 Hz, past the default keyframe interval (a keyframe replaces what a
// resend would repair).
inline constexpr std::int32_t kMaxFrameHistory = 128;
// Control, client to server: keyframe requests (a BreathingChange here is
// refused).
inline constexpr TopicSpec kControlTopic{"lungstream/v1/control", Reliability::reliable,
                                         Durability::volatile_, 16, EnvelopeType::small};
// Control messages carrying a BreathingChange, operator to server: a topic of
// their own, so DDS Security can grant it to the operator identity alone.
inline constexpr TopicSpec kBreathingControlTopic{"lungstream/v1/breathing_control",
                                                  Reliability::reliable, Durability::volatile_,
                                                  4, EnvelopeType::small};
// ClientStatus, client to server, for observability only.
inline constexpr TopicSpec kStatusTopic{"lungstream/v1/status", Reliability::best_effort,
                                        Durability::volatile_, 1, EnvelopeType::small};
// BreathSamples, breathing-sensor gateway to server.
inline constexpr TopicSpec kBreathTopic{"lungstream/v1/breath", Reliability::best_effort,
                                        Durability::volatile_, 8, EnvelopeType::small};

// TimeRequest, client to server, keyed by the stream id (time.proto).
inline constexpr TopicSpec kTimeRequestTopic{"lungstream/v1/time_request",
                                             Reliability::best_effort, Durability::volatile_, 8,
                                             EnvelopeType::small};
// TimeReply, server to client: the envelope's key holds the asker's client
// id, so a client filters on it.
inline constexpr TopicSpec kTimeReplyTopic{"lungstream/v1/time_reply", Reliability::best_effort,
                                           Durability::volatile_, 4, EnvelopeType::small};

// Parse one serialized message. Each returns a parse error when the bytes are
// not a valid message, are larger than kMaxMessageBytes, or carry a
// protocol_version other than kProtocolVersion, and an invalid_argument error
// when expected_stream_id is not empty and differs from the message's. They
// allocate only the message (at most about the size of the input); they do
// not look inside the codec payloads (see lungstream::codec for those).
Result<v1::StreamInfo> parse_stream_info(std::span<const std::uint8_t> bytes,
                                         std::string_view expected_stream_id = {});
Result<v1::Frame> parse_frame(std::span<const std::uint8_t> bytes,
                              std::string_view expected_stream_id = {});
Result<v1::Control> parse_control(std::span<const std::uint8_t> bytes,
                                  std::string_view expected_stream_id = {});
Result<v1::ClientStatus> parse_client_status(std::span<const std::uint8_t> bytes,
                                             std::string_view expected_stream_id = {});
Result<v1::BreathSamples> parse_breath_samples(std::span<const std::uint8_t> bytes,
                                               std::string_view expected_stream_id = {});
Result<v1::TimeRequest> parse_time_request(std::span<const std::uint8_t> bytes,
                                           std::string_view expected_stream_id = {});
Result<v1::TimeReply> parse_time_reply(std::span<const std::uint8_t> bytes,
                                       std::string_view expected_stream_id = {});

// libprotobuf writes a line to stderr for every hostile string field it
// parses (invalid UTF-8), so one peer could flood a program's log. Programs
// that read the network call this once: protobuf's own lines go to spdlog's
// debug level, and the rejections are counted and logged by the caller.
void route_protobuf_log_to_debug();

}  // namespace lungstream::proto
