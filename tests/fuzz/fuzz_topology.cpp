// libFuzzer target: a coded topology (StreamInfo.topology).
#include "fixture.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace lungstream;
  const auto info = codec::read_topology_info({data, size});
  if (!info.ok() || info->vertex_count > fuzz::kMaxFuzzVertices ||
      info->triangle_count > 2 * fuzz::kMaxFuzzVertices)
    return 0;
  std::vector<std::uint32_t> indices(std::size_t{info->triangle_count} * 3);
  if (codec::decode_topology({data, size}, indices).ok())
    for (std::uint32_t i : indices)
      if (i >= info->vertex_count) __builtin_trap();
  return 0;
}
