// The library's version, from lungstream_sdk.h (the one place it is set;
// CMakeLists reads it from there for the soname and the packages).
#include "lungstream/sdk/client.h"
#include "lungstream/sdk/lungstream_sdk.h"

#define LUNGSTREAM_STRINGIFY2(x) #x
#define LUNGSTREAM_STRINGIFY(x) LUNGSTREAM_STRINGIFY2(x)

extern "C" {

uint32_t lungstream_version(void) { return LUNGSTREAM_SDK_VERSION; }

const char* lungstream_version_string(void) {
  return LUNGSTREAM_STRINGIFY(LUNGSTREAM_SDK_VERSION_MAJOR) "." LUNGSTREAM_STRINGIFY(
      LUNGSTREAM_SDK_VERSION_MINOR) "." LUNGSTREAM_STRINGIFY(LUNGSTREAM_SDK_VERSION_PATCH);
}

}  // extern "C"

namespace lungstream::sdk {
std::uint32_t version() { return LUNGSTREAM_SDK_VERSION; }
}  // namespace lungstream::sdk
