// A peer that invents stream ids: writes COUNT samples on the frame topic
// (or the stream topic), each under a stream id never used before, as fast as DDS takes them, then
// prints "done" and waits to be killed (its writer stays alive, so readers
// may not drop the instances on their own). A process of its own, so what
// the writer side keeps does not count against the client's memory.
// Usage: lungstream_sdk_key_flood DOMAIN COUNT [frame|stream]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include "lungstream/proto/dds.h"

using namespace lungstream;

int main(int argc, char** argv) {
  if (argc != 3 && argc != 4) return 2;
  const bool on_stream_topic = argc == 4 && std::string(argv[3]) == "stream";
  auto participant =
      dds::Participant::create({static_cast<std::uint32_t>(std::atoi(argv[1])), {}, {}});
  if (!participant) return 1;
  auto writer =
      dds::Writer::create(*participant, on_stream_topic ? proto::kStreamTopic : proto::kFrameTopic);
  if (!writer) return 1;
  // Let the client's reader match first: samples before that reach no one.
  while (writer->matched_readers() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const std::uint8_t payload[16] = {};
  const long count = std::atol(argv[2]);
  for (long k = 0; k < count; ++k) {
    const std::string id = "flood-" + std::to_string(k);
    if (!writer->write(id, 1, payload)) return 1;
  }
  std::puts("done");
  std::fflush(stdout);
  for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
}
