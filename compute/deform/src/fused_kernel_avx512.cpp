// The fused deform + quantize pass with AVX-512: eight vertices a step, as
// the AVX2 kernel, but each eight positions are quantized as one vector of
// eight doubles, and the range checks are left to the frame's bound
// (FrameShare::bounded), so a value costs about a third of the instructions.
#include <cstdint>

#include "cpu_kernels.h"
#if defined(LUNGSTREAM_DEFORM_AVX2)
#include "vector_steps.h"
#endif

namespace lungstream::deform {

#if defined(LUNGSTREAM_DEFORM_AVX2)

namespace {

// Eight grid coordinates, t = p * (1 / step) - origin * (1 / step) in one
// fused multiply-add. With |p / step| and |origin / step| below 2^26 (the
// frame's bound) t lies within 4e-8 of codec::quantize's quotient, so its
// nearest integer is codec::quantize's result unless t lies within 1e-6 of a
// half step: `farthest` keeps the largest distance to the nearest integer,
// and the caller redoes a step whose distance came that close to a half.
__attribute__((target("avx512f"))) inline __m256i quantize_eight(__m256 positions,
                                                                 __m512d scaled_origin,
                                                                 __m512d inverse_step,
                                                                 __m512d& farthest) {
  // The zero-masked forms with every lane kept: GCC 12 takes the plain forms'
  // undefined source vector for an uninitialized variable.
  constexpr __mmask8 all = 0xff;
  const __m512d t = _mm512_fmsub_pd(_mm512_maskz_cvtps_pd(all, positions), inverse_step, scaled_origin);
  const __m512d nearest =
      _mm512_maskz_roundscale_pd(all, t, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  farthest = _mm512_maskz_max_pd(all, farthest, _mm512_abs_pd(_mm512_sub_pd(t, nearest)));
  return _mm512_maskz_cvtpd_epi32(all, nearest);  // exact: an integer below 2^26
}

}  // namespace

__attribute__((target("avx512f"))) Status deform_and_quantize_avx512(const codec::Grid& grid,
                                                                    const FrameShare& share) {
  if (!share.bounded) return deform_and_quantize_avx2(grid, share);
  const __m256 factor = _mm256_set1_ps(share.factor);
  const double inverse = 1.0 / grid.step_mm;
  const __m512d inverse_step = _mm512_set1_pd(inverse);
  const double x = grid.origin_mm[0] * inverse, y = grid.origin_mm[1] * inverse,
               z = grid.origin_mm[2] * inverse;
  // Eight values starting at value 8r begin on axis 8r mod 3: x, z, y.
  const __m512d scaled_origin[3] = {_mm512_setr_pd(x, y, z, x, y, z, x, y),
                                    _mm512_setr_pd(z, x, y, z, x, y, z, x),
                                    _mm512_setr_pd(y, z, x, y, z, x, y, z)};
  const __m512d near_half = _mm512_set1_pd(0.5 - 1e-6);
  float* const positions = share.positions;
  std::int32_t* const quantized = share.quantized;
  // Steps keep the share's alignment (96 bytes of each), so the first decides.
  const bool streaming = share.streaming &&
                         (reinterpret_cast<std::uintptr_t>(positions + share.begin) & 31) == 0 &&
                         (reinterpret_cast<std::uintptr_t>(quantized + share.begin) & 31) == 0;
  std::size_t j = share.begin;
  for (; j + 24 <= share.end; j += 24) {
    __m256 p[3];
    __m512d farthest = _mm512_setzero_pd();
    for (std::size_t r = 0; r < 3; ++r) {
      const std::size_t at = j + 8 * r;
      const __m128i steps = _mm_loadu_si128(reinterpret_cast<const __m128i*>(share.field + at));
      const __m256 displacement =
          _mm256_mul_ps(factor, _mm256_cvtepi32_ps(_mm256_cvtepi16_epi32(steps)));
      p[r] = _mm256_add_ps(_mm256_loadu_ps(share.base + at), displacement);
      const __m256i q = quantize_eight(p[r], scaled_origin[r], inverse_step, farthest);
      auto* to = reinterpret_cast<__m256i*>(quantized + at);
      if (streaming) {
        _mm256_stream_ps(positions + at, p[r]);
        _mm256_stream_si256(to, q);
      } else {
        _mm256_storeu_ps(positions + at, p[r]);
        _mm256_storeu_si256(to, q);
      }
    }
    if (_mm512_cmp_pd_mask(farthest, near_half, _CMP_GT_OQ) != 0) {
      if (Status s = quantize_step_exactly(grid, p, quantized + j); !s) return s;
    }
  }
  return finish_share(grid, share, j, streaming);
}

#endif

}  // namespace lungstream::deform
