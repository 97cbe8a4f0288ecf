// The CPU deformer's inner loops, one per instruction set, and the choice of
// the widest this CPU runs. Every kernel gives the same bits: the same float
// multiply and add (no fused multiply-add), and integers equal to
// codec::quantize's.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "lungstream/codec/codec.h"
#include "lungstream/result.h"

#if defined(__x86_64__) && defined(__GNUC__)
#define LUNGSTREAM_DEFORM_AVX2 1  // the AVX2 kernels are built (run only where the CPU has AVX2)
#endif

namespace lungstream::deform {

// positions[j] = base[j] + factor * field[j] for j in [begin, end) (floats);
// `streaming` stores bypass the cache (for outputs far larger than it).
using DeformKernel = void (*)(const float* base, const std::int16_t* field, float factor,
                              float* positions, std::size_t begin, std::size_t end, bool streaming);

void deform_span(const float* base, const std::int16_t* field, float factor, float* positions,
                 std::size_t begin, std::size_t end, bool streaming);
#if defined(LUNGSTREAM_DEFORM_AVX2)
void deform_span_avx2(const float* base, const std::int16_t* field, float factor, float* positions,
                      std::size_t begin, std::size_t end, bool streaming);
#endif

// One share of a frame for the fused kernels: values [begin, end), whole
// vertices (both multiples of 3). `bounded`: every position of the frame is
// finite, and it and the grid's origin are below 2^26 steps from zero (the
// deformer proves it from the model's largest coordinate and the factor), so
// a kernel may leave out codec::quantize's range checks.
struct FrameShare {
  const float* base;
  const std::int16_t* field;
  float factor;
  float* positions;
  std::int32_t* quantized;
  std::size_t begin, end;
  bool streaming;
  bool bounded;
};

// Deforms the share and quantizes it to `grid` (codec::quantize's integers)
// in one pass over blocks small enough to stay in the core's cache. Returns
// codec::quantize's error for a coordinate it refuses.
using FusedKernel = Status (*)(const codec::Grid& grid, const FrameShare& share);

Status deform_and_quantize_portable(const codec::Grid& grid, const FrameShare& share);
#if defined(LUNGSTREAM_DEFORM_AVX2)
Status deform_and_quantize_avx2(const codec::Grid& grid, const FrameShare& share);
// Runs the AVX2 kernel on a share that is not bounded.
Status deform_and_quantize_avx512(const codec::Grid& grid, const FrameShare& share);
#endif

struct CpuKernels {
  std::string_view instruction_set;  // "avx512", "avx2" or "portable"
  DeformKernel deform;
  FusedKernel deform_and_quantize;
};

// The widest kernels this CPU runs, or those the environment variable
// LUNGSTREAM_CPU_KERNEL names (`portable`, `avx2` or `avx512`: how tests run
// each one on one machine). Returns invalid_argument for another name, or for
// one this CPU cannot run.
Result<CpuKernels> choose_cpu_kernels();

}  // namespace lungstream::deform
