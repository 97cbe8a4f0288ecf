// libFuzzer target: a codec frame payload (Frame.payload) straight into the
// frame decoder of the fixture stream, with and without a reference.
#include "fixture.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace lungstream;
  const fuzz::Fixture& f = fuzz::fixture();
  static codec::FrameDecoder decoder(f.surface.vertex_count(), &f.basis);
  std::vector<std::int32_t> out(f.reference.size());
  (void)decoder.decode({data, size}, f.reference, out);
  (void)decoder.decode({data, size}, {}, out);
  return 0;
}
