// The deformation alone (deform(), and the portable fused kernel's first step).
#include <cstdint>

#if defined(__x86_64__) || defined(__SSE2__)
#include <immintrin.h>
#endif

#include "cpu_kernels.h"

namespace lungstream::deform {

void deform_span(const float* base, const std::int16_t* field, float factor, float* out, std::size_t begin,
                 std::size_t end, bool streaming) {
  std::size_t j = begin;
#if defined(__SSE2__)
  // Scalar until the output is 16-byte aligned, then 8 floats a step.
  while (j < end && (reinterpret_cast<std::uintptr_t>(out + j) & 15) != 0) {
    out[j] = base[j] + factor * float(field[j]);
    ++j;
  }
  const __m128 f = _mm_set1_ps(factor);
  for (; j + 8 <= end; j += 8) {
    const __m128i q = _mm_loadu_si128(reinterpret_cast<const __m128i*>(field + j));
    // Sign-extend 16 -> 32 bits: interleave with itself, shift right arithmetically.
    const __m128 lo = _mm_cvtepi32_ps(_mm_srai_epi32(_mm_unpacklo_epi16(q, q), 16));
    const __m128 hi = _mm_cvtepi32_ps(_mm_srai_epi32(_mm_unpackhi_epi16(q, q), 16));
    const __m128 a = _mm_add_ps(_mm_loadu_ps(base + j), _mm_mul_ps(f, lo));
    const __m128 b = _mm_add_ps(_mm_loadu_ps(base + j + 4), _mm_mul_ps(f, hi));
    if (streaming) {
      _mm_stream_ps(out + j, a);
      _mm_stream_ps(out + j + 4, b);
    } else {
      _mm_store_ps(out + j, a);
      _mm_store_ps(out + j + 4, b);
    }
  }
  if (streaming) _mm_sfence();
#else
  (void)streaming;
#endif
  for (; j < end; ++j) out[j] = base[j] + factor * float(field[j]);
}

#if defined(LUNGSTREAM_DEFORM_AVX2)
// The same arithmetic 8 floats at a time with AVX2 (multiply, then add: no
// fused multiply-add, so the result is bit-identical to deform_span).
__attribute__((target("avx2"))) void deform_span_avx2(const float* base, const std::int16_t* field,
                                                      float factor, float* out, std::size_t begin,
                                                      std::size_t end, bool streaming) {
  std::size_t j = begin;
  while (j < end && (reinterpret_cast<std::uintptr_t>(out + j) & 31) != 0) {
    out[j] = base[j] + factor * float(field[j]);
    ++j;
  }
  const __m256 f = _mm256_set1_ps(factor);
  for (; j + 16 <= end; j += 16) {
    const __m128i q0 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(field + j));
    const __m128i q1 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(field + j + 8));
    const __m256 a = _mm256_add_ps(_mm256_loadu_ps(base + j), _mm256_mul_ps(f, _mm256_cvtepi32_ps(_mm256_cvtepi16_epi32(q0))));
    const __m256 b = _mm256_add_ps(_mm256_loadu_ps(base + j + 8), _mm256_mul_ps(f, _mm256_cvtepi32_ps(_mm256_cvtepi16_epi32(q1))));
    if (streaming) {
      _mm256_stream_ps(out + j, a);
      _mm256_stream_ps(out + j + 8, b);
    } else {
      _mm256_store_ps(out + j, a);
      _mm256_store_ps(out + j + 8, b);
    }
  }
  if (streaming) _mm_sfence();
  for (; j < end; ++j) out[j] = base[j] + factor * float(field[j]);
}
#endif

}  // namespace lungstream::deform
