// libFuzzer target: the client-to-server messages (Control, ClientStatus).
#include "fixture.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace lungstream;
  (void)proto::parse_control({data, size}, fuzz::kStreamId);
  (void)proto::parse_client_status({data, size});
  return 0;
}
