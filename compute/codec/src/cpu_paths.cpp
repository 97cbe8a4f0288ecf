#include "cpu_paths.h"

#include <cstdlib>
#include <string_view>

namespace lungstream::codec::detail {

CodecPath codec_path() {
#ifdef LUNGSTREAM_CODEC_AVX2
  static const CodecPath path = [] {
    const char* env = std::getenv("LUNGSTREAM_CPU_KERNEL");
    const std::string_view forced = env == nullptr ? "" : env;
    if (forced == "portable" || !__builtin_cpu_supports("avx2")) return CodecPath::portable;
    if (forced == "avx2" || !__builtin_cpu_supports("avx512f")) return CodecPath::avx2;
    return CodecPath::avx512;
  }();
  return path;
#else
  return CodecPath::portable;
#endif
}

}  // namespace lungstream::codec::detail
