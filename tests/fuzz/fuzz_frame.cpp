// libFuzzer target: a serialized Frame, decoded against the fixture stream
// with the fixture's reference frame, as the client SDK does.
#include "fixture.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace lungstream;
  static auto stream = [] {
    auto s = proto::StreamDecoder::create(*proto::describe_stream(fuzz::fixture_setup()));
    if (!s.ok()) __builtin_trap();
    return std::move(s).value();
  }();
  const auto frame = proto::parse_frame({data, size}, fuzz::kStreamId);
  if (!frame.ok()) return 0;
  std::vector<std::int32_t> out(std::size_t{stream.vertex_count()} * 3);
  (void)stream.decode(*frame, fuzz::fixture().reference, out);
  return 0;
}
