// Deform and quantize in one pass: each block of vertices is quantized while
// it is still in registers (AVX2) or in the core's cache (portable), so a
// frame reads base and field once and writes positions and integers once.
#include <algorithm>
#include <cstdint>
#include <span>

#if defined(__x86_64__) || defined(__SSE2__)
#include <immintrin.h>
#endif

#include "cpu_kernels.h"
#if defined(LUNGSTREAM_DEFORM_AVX2)
#include "vector_steps.h"
#endif

namespace lungstream::deform {
namespace {

// Values per portable block: whole vertices, a multiple of codec::quantize's
// own block, and 24 KB of floats and integers together (an L1 cache).
constexpr std::size_t kPortableBlock = 3072;

}  // namespace

Status deform_and_quantize_portable(const codec::Grid& grid, const FrameShare& share) {
  for (std::size_t first = share.begin; first < share.end; first += kPortableBlock) {
    const std::size_t count = std::min(kPortableBlock, share.end - first);
    deform_span(share.base, share.field, share.factor, share.positions, first, first + count,
                false);
    if (Status s = codec::quantize(grid, std::span<const float>(share.positions + first, count),
                                   std::span(share.quantized + first, count));
        !s)
      return s;
  }
  return Ok{};
}

#if defined(LUNGSTREAM_DEFORM_AVX2)

// Four grid coordinates as codec::quantize's fast path finds them: t = (p -
// origin) * (1 / step), the same product in the same order, rounded to the
// nearest integer. That is the definition (ties away from zero, a quotient)
// unless t lies within 1e-6 of a half step, is huge or is not finite: `redo`
// gains those lanes, which the caller quantizes exactly.
__attribute__((target("avx2"))) inline __m128i quantize_four(__m128 positions, __m256d origin,
                                                             __m256d inverse_step, __m256d& redo) {
  const __m256d magnitude = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffff));
  const __m256d t = _mm256_mul_pd(_mm256_sub_pd(_mm256_cvtps_pd(positions), origin), inverse_step);
  const __m256d nearest = _mm256_round_pd(t, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  const __m256d distance = _mm256_and_pd(_mm256_sub_pd(t, nearest), magnitude);
  // Unordered compares: a NaN is redone too.
  const __m256d near_half = _mm256_cmp_pd(distance, _mm256_set1_pd(0.5 - 1e-6), _CMP_NLE_UQ);
  const __m256d huge =
      _mm256_cmp_pd(_mm256_and_pd(t, magnitude), _mm256_set1_pd(67108864.0), _CMP_NLT_UQ);
  redo = _mm256_or_pd(redo, _mm256_or_pd(near_half, huge));
  return _mm256_cvtpd_epi32(nearest);  // exact: an integer below 2^26, or redone
}

// Eight vertices (24 values) a step: three float vectors of positions, six
// double vectors of quantization whose lanes cycle through the x, y, z origins.
__attribute__((target("avx2"))) Status deform_and_quantize_avx2(const codec::Grid& grid,
                                                                const FrameShare& share) {
  const __m256 factor = _mm256_set1_ps(share.factor);
  const __m256d inverse_step = _mm256_set1_pd(1.0 / grid.step_mm);
  const auto& o = grid.origin_mm;
  const __m256d origin[3] = {_mm256_setr_pd(o[0], o[1], o[2], o[0]),
                             _mm256_setr_pd(o[1], o[2], o[0], o[1]),
                             _mm256_setr_pd(o[2], o[0], o[1], o[2])};
  float* const positions = share.positions;
  std::int32_t* const quantized = share.quantized;
  // Steps keep the share's alignment (96 and 96 bytes), so the first decides.
  const bool streaming = share.streaming &&
                         (reinterpret_cast<std::uintptr_t>(positions + share.begin) & 31) == 0 &&
                         (reinterpret_cast<std::uintptr_t>(quantized + share.begin) & 15) == 0;
  std::size_t j = share.begin;
  for (; j + 24 <= share.end; j += 24) {
    __m256 p[3];
    for (std::size_t r = 0; r < 3; ++r) {
      const __m128i steps =
          _mm_loadu_si128(reinterpret_cast<const __m128i*>(share.field + j + 8 * r));
      const __m256 displacement =
          _mm256_mul_ps(factor, _mm256_cvtepi32_ps(_mm256_cvtepi16_epi32(steps)));
      p[r] = _mm256_add_ps(_mm256_loadu_ps(share.base + j + 8 * r), displacement);
      if (streaming)
        _mm256_stream_ps(positions + j + 8 * r, p[r]);
      else
        _mm256_storeu_ps(positions + j + 8 * r, p[r]);
    }
    __m256d redo = _mm256_setzero_pd();
    for (std::size_t h = 0; h < 6; ++h) {
      const __m128 four =
          h % 2 == 0 ? _mm256_castps256_ps128(p[h / 2]) : _mm256_extractf128_ps(p[h / 2], 1);
      const __m128i q = quantize_four(four, origin[h % 3], inverse_step, redo);
      auto* to = reinterpret_cast<__m128i*>(quantized + j + 4 * h);
      if (streaming)
        _mm_stream_si128(to, q);
      else
        _mm_storeu_si128(to, q);
    }
    if (_mm256_movemask_pd(redo) != 0) {
      if (Status s = quantize_step_exactly(grid, p, quantized + j); !s) return s;
    }
  }
  return finish_share(grid, share, j, streaming);
}

#endif

}  // namespace lungstream::deform
