// libFuzzer target: a coded deformation basis (StreamInfo.codec.basis) for
// the fixture's vertex count.
#include "fixture.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace lungstream;
  const auto basis = codec::decode_basis({data, size}, fuzz::fixture().surface.vertex_count());
  if (basis.ok()) {
    for (std::size_t k = 0; k < basis->field_count(); ++k)
      for (std::int32_t v : basis->field(k))
        if (v > codec::kMaxFieldValue || v < -codec::kMaxFieldValue) __builtin_trap();
  }
  return 0;
}
