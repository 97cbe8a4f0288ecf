// discover_streams: listen to the stream topic for a while, follow nothing.
#include <algorithm>

#include "description.h"
#include "log.h"
#include "lungstream/proto/dds.h"
#include "lungstream/sdk/client.h"

namespace lungstream::sdk {

Result<std::vector<StreamSummary>> discover_streams(const DiscoveryOptions& options) {
  using Clock = std::chrono::steady_clock;
  if (options.wait.count() < 0)
    return Error{ErrorCode::invalid_argument, "discovery wait must not be negative"};
  if (options.max_streams == 0 || options.max_streams > kMaxDiscoveredStreams)
    return Error{ErrorCode::invalid_argument,
                 "max_streams must be in [1, " + std::to_string(kMaxDiscoveredStreams) + "]"};
  log::quiet_protobuf();
  log::CycloneCapture capture;
  auto with_cyclone = [&](const lungstream::Error& e) {
    return Error{ErrorCode::io, capture.text().empty()
                                    ? e.message
                                    : e.message + " (Cyclone DDS: " + capture.text() + ")"};
  };
  lungstream::Result<dds::Participant> participant =
      dds::Participant::create({options.domain, options.dds_config, options.security_dir});
  if (!participant) return with_cyclone(participant.error());
  // Room for the StreamInfos of up to 8 servers of a stream id (keep-last is
  // per instance, and all of them arrive at once on joining), and for
  // max_streams stream ids at once: a peer inventing more costs nothing.
  constexpr proto::TopicSpec kStreamInfos{proto::kStreamTopic.name, proto::kStreamTopic.reliability,
                                          proto::kStreamTopic.durability, 8};
  dds::ReaderOptions bounded;
  bounded.max_keys = options.max_streams;
  lungstream::Result<dds::Reader> reader = dds::Reader::create(*participant, kStreamInfos, bounded);
  if (!reader) return with_cyclone(reader.error());
  lungstream::Result<dds::WaitSet> waitset = dds::WaitSet::create(*participant);
  if (!waitset) return with_cyclone(waitset.error());
  waitset->attach(*reader);

  std::vector<StreamSummary> found;
  std::uint64_t refused = 0;
  const auto deadline = Clock::now() + options.wait;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) break;
    waitset->wait(left);
    reader->take([&](const dds::EnvelopeView& e) {
      if (e.protocol_version != proto::kProtocolVersion) return void(++refused);
      lungstream::Result<v1::StreamInfo> info = proto::parse_stream_info(e.payload, e.stream_id);
      if (!info) return void(++refused);
      std::string server = reader->writer_participant(e.publication_handle);
      const bool known = std::any_of(found.begin(), found.end(), [&](const StreamSummary& s) {
        return s.stream_id == info->stream_id() && s.server_id == server;
      });
      if (!known && found.size() < options.max_streams) found.push_back(summarize(*info, std::move(server)));
    });
  }
  log::info("discovery: {} stream(s) on domain {}{}", found.size(),
            options.domain == kDefaultDomain ? std::string("(default)")
                                             : std::to_string(options.domain),
            refused > 0 ? ", " + std::to_string(refused) + " StreamInfo(s) refused" : "");
  return found;
}

}  // namespace lungstream::sdk
