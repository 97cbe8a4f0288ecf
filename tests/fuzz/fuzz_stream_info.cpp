// libFuzzer target: a serialized StreamInfo, as a client receives it.
#include "fixture.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace lungstream;
  const auto info = proto::parse_stream_info({data, size});
  if (!info.ok()) return 0;
  // Limits as a client sets them, so the decoder (not this target) refuses
  // what claims more.
  const auto stream = proto::StreamDecoder::create(
      *info, {fuzz::kMaxFuzzVertices, 2 * fuzz::kMaxFuzzVertices});
  if (stream.ok() && stream->indices().size() % 3 != 0) __builtin_trap();
  return 0;
}
