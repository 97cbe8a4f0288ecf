// Which kernels the CPU deformer runs: the widest the CPU has, unless
// LUNGSTREAM_CPU_KERNEL names one (cpu_kernels.h).
#include <cstdlib>
#include <string>

#include "cpu_kernels.h"

namespace lungstream::deform {
namespace {

constexpr CpuKernels kPortable{"portable", deform_span, deform_and_quantize_portable};
#if defined(LUNGSTREAM_DEFORM_AVX2)
constexpr CpuKernels kAvx2{"avx2", deform_span_avx2, deform_and_quantize_avx2};
#endif

bool cpu_has_avx2() {
#if defined(LUNGSTREAM_DEFORM_AVX2)
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

}  // namespace

Result<CpuKernels> choose_cpu_kernels() {
  const char* forced = std::getenv("LUNGSTREAM_CPU_KERNEL");
  const std::string name = forced == nullptr ? "" : forced;
  if (name == "portable") return kPortable;
  if (name != "" && name != "avx2")
    return invalid_argument("LUNGSTREAM_CPU_KERNEL=" + name + ": expected portable or avx2");
#if defined(LUNGSTREAM_DEFORM_AVX2)
  if (cpu_has_avx2()) return kAvx2;
#endif
  if (name == "avx2") return invalid_argument("LUNGSTREAM_CPU_KERNEL=avx2: this CPU has no AVX2");
  return kPortable;
}

}  // namespace lungstream::deform
