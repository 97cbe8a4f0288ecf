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
// The one-shot deformation is memory-bound: AVX2's is as fast.
constexpr CpuKernels kAvx512{"avx512", deform_span_avx2, deform_and_quantize_avx512};
#endif

bool cpu_has(std::string_view instruction_set) {
#if defined(LUNGSTREAM_DEFORM_AVX2)
  if (instruction_set == "avx512") return __builtin_cpu_supports("avx512f");
  if (instruction_set == "avx2") return __builtin_cpu_supports("avx2");
#endif
  return instruction_set == "portable";
}

}  // namespace

Result<CpuKernels> choose_cpu_kernels() {
  const char* forced = std::getenv("LUNGSTREAM_CPU_KERNEL");
  const std::string name = forced == nullptr ? "" : forced;
  if (name != "" && name != "portable" && name != "avx2" && name != "avx512")
    return invalid_argument("LUNGSTREAM_CPU_KERNEL=" + name + ": expected portable, avx2 or avx512");
  if (name != "" && !cpu_has(name))
    return invalid_argument("LUNGSTREAM_CPU_KERNEL=" + name + ": this CPU has no " + name);
#if defined(LUNGSTREAM_DEFORM_AVX2)
  if (name == "avx512" || (name == "" && cpu_has("avx512"))) return kAvx512;
  if (name == "avx2" || (name == "" && cpu_has("avx2"))) return kAvx2;
#endif
  return kPortable;
}

}  // namespace lungstream::deform
