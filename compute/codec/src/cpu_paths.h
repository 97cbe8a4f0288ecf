// Which loops the codec runs: the widest the CPU has (AVX-512, AVX2, or
// portable C++), unless LUNGSTREAM_CPU_KERNEL (the deformer's switch, read
// once) names a narrower one, so tests can compare every path on one
// machine. All give the same integers and bytes.
#pragma once

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define LUNGSTREAM_CODEC_AVX2 1
#endif

namespace lungstream::codec::detail {

enum class CodecPath { portable, avx2, avx512 };

CodecPath codec_path();
inline bool codec_uses_avx2() { return codec_path() != CodecPath::portable; }

}  // namespace lungstream::codec::detail
