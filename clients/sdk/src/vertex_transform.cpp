#include "vertex_transform.h"

#include <cmath>
#include <cstdint>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace lungstream::sdk {
namespace {

// Above this many output bytes streaming stores win: the buffer is larger
// than the caches it would evict, and is read by the GPU, not by us.
constexpr std::size_t kStreamingBytes = std::size_t{4} << 20;

void transform_one(const float* a, const float* b, float t, const VertexTransform& x, bool unit, float* out) {
  float p[3], q[3];
  for (int k = 0; k < 3; ++k) p[k] = b ? a[k] + t * (b[k] - a[k]) : a[k];
  for (int r = 0; r < 3; ++r) q[r] = x.m[r][0] * p[0] + x.m[r][1] * p[1] + x.m[r][2] * p[2] + x.c[r];
  float scale = 1;
  if (unit) {
    const float length2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2];
    scale = length2 > 0 ? 1.0f / std::sqrt(length2) : 0.0f;
  }
  for (int r = 0; r < 3; ++r) out[r] = q[r] * scale;
}

#if defined(__x86_64__)
#define LUNGSTREAM_AVX2 __attribute__((target("avx2,fma")))

// 8 vertices are three registers l0..l2 holding x0 y0 z0 x1 y1 z1 x2 y2 |
// z2 x3 ... Blends gather each component: x sits in l0 at lanes 0, 3, 6, in
// l1 at 1, 4, 7 and in l2 at 2, 5, so X holds the vertices in the order
// 0 3 6 1 4 7 2 5; y and z are gathered the same way and rotated into that
// order. Any order serves, as long as X, Y and Z agree and the way back
// undoes it.
struct Soa {
  __m256 x, y, z;
};
constexpr int kLanes036 = 0x49, kLanes147 = 0x92, kLanes25 = 0x24;

LUNGSTREAM_AVX2 inline Soa to_soa(__m256 l0, __m256 l1, __m256 l2) {
  const __m256 x = _mm256_blend_ps(_mm256_blend_ps(l0, l1, kLanes147), l2, kLanes25);
  const __m256 y = _mm256_blend_ps(_mm256_blend_ps(l0, l1, kLanes25), l2, kLanes036);  // y5 y0 y3 y6 ...
  const __m256 z = _mm256_blend_ps(_mm256_blend_ps(l0, l1, kLanes036), l2, kLanes147);  // z2 z5 z0 z3 ...
  return {x, _mm256_permutevar8x32_ps(y, _mm256_setr_epi32(1, 2, 3, 4, 5, 6, 7, 0)),
          _mm256_permutevar8x32_ps(z, _mm256_setr_epi32(2, 3, 4, 5, 6, 7, 0, 1))};
}

template <bool Streaming>
LUNGSTREAM_AVX2 inline void store_aos(const Soa& v, float* out) {
  const __m256 y = _mm256_permutevar8x32_ps(v.y, _mm256_setr_epi32(7, 0, 1, 2, 3, 4, 5, 6));
  const __m256 z = _mm256_permutevar8x32_ps(v.z, _mm256_setr_epi32(6, 7, 0, 1, 2, 3, 4, 5));
  const __m256 l0 = _mm256_blend_ps(_mm256_blend_ps(v.x, y, kLanes147), z, kLanes25);
  const __m256 l1 = _mm256_blend_ps(_mm256_blend_ps(v.x, y, kLanes25), z, kLanes036);
  const __m256 l2 = _mm256_blend_ps(_mm256_blend_ps(v.x, y, kLanes036), z, kLanes147);
  if constexpr (Streaming) {
    _mm256_stream_ps(out, l0);
    _mm256_stream_ps(out + 8, l1);
    _mm256_stream_ps(out + 16, l2);
  } else {
    _mm256_storeu_ps(out, l0);
    _mm256_storeu_ps(out + 8, l1);
    _mm256_storeu_ps(out + 16, l2);
  }
}

LUNGSTREAM_AVX2 inline __m256 row(const VertexTransform& t, int r, const Soa& p) {
  __m256 v = _mm256_fmadd_ps(_mm256_set1_ps(t.m[r][2]), p.z, _mm256_set1_ps(t.c[r]));
  v = _mm256_fmadd_ps(_mm256_set1_ps(t.m[r][1]), p.y, v);
  return _mm256_fmadd_ps(_mm256_set1_ps(t.m[r][0]), p.x, v);
}

// p scaled to unit length; zero stays zero.
LUNGSTREAM_AVX2 inline Soa unit(const Soa& p) {
  const __m256 length2 = _mm256_fmadd_ps(p.x, p.x, _mm256_fmadd_ps(p.y, p.y, _mm256_mul_ps(p.z, p.z)));
  const __m256 nonzero = _mm256_cmp_ps(length2, _mm256_setzero_ps(), _CMP_GT_OQ);
  const __m256 inverse = _mm256_and_ps(nonzero, _mm256_div_ps(_mm256_set1_ps(1.0f), _mm256_sqrt_ps(length2)));
  return {_mm256_mul_ps(p.x, inverse), _mm256_mul_ps(p.y, inverse), _mm256_mul_ps(p.z, inverse)};
}

template <bool Blend, bool Unit, bool Streaming>
LUNGSTREAM_AVX2 void blocks(const float* a, const float* b, float t, std::size_t blocks,
                            const VertexTransform& x, float* out) {
  const __m256 tv = _mm256_set1_ps(t);
  for (std::size_t i = 0; i < blocks; ++i, a += 24, b += Blend ? 24 : 0, out += 24) {
    __m256 l0 = _mm256_loadu_ps(a), l1 = _mm256_loadu_ps(a + 8), l2 = _mm256_loadu_ps(a + 16);
    if constexpr (Blend) {
      l0 = _mm256_fmadd_ps(tv, _mm256_sub_ps(_mm256_loadu_ps(b), l0), l0);
      l1 = _mm256_fmadd_ps(tv, _mm256_sub_ps(_mm256_loadu_ps(b + 8), l1), l1);
      l2 = _mm256_fmadd_ps(tv, _mm256_sub_ps(_mm256_loadu_ps(b + 16), l2), l2);
    }
    const Soa p = to_soa(l0, l1, l2);
    const Soa q{row(x, 0, p), row(x, 1, p), row(x, 2, p)};
    store_aos<Streaming>(Unit ? unit(q) : q, out);
  }
}

bool has_avx2() {
  static const bool yes = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return yes;
}
#endif

}  // namespace

void blend_transform_portable(const float* a, const float* b, float t, std::size_t vertices,
                              const VertexTransform& transform, bool unit, float* out) {
  for (std::size_t i = 0; i < vertices; ++i)
    transform_one(a + 3 * i, b ? b + 3 * i : nullptr, t, transform, unit, out + 3 * i);
}

#if defined(__x86_64__)
namespace {

template <bool Blend, bool Unit>
void blocks_for(const float* a, const float* b, float t, std::size_t n, const VertexTransform& x,
                bool streaming, float* out) {
  if (streaming) {
    blocks<Blend, Unit, true>(a, b, t, n, x, out);
    _mm_sfence();
  } else {
    blocks<Blend, Unit, false>(a, b, t, n, x, out);
  }
}

}  // namespace
#endif

bool blend_transform_avx2(const float* a, const float* b, float t, std::size_t vertices,
                          const VertexTransform& transform, bool unit, float* out) {
#if defined(__x86_64__)
  if (!has_avx2()) return false;
  std::size_t head = 0;  // vertices written one at a time until out is 32-byte aligned
  const bool streaming = vertices * 12 >= kStreamingBytes;
  if (streaming)
    while (head < vertices && reinterpret_cast<std::uintptr_t>(out + 3 * head) % 32 != 0) ++head;
  blend_transform_portable(a, b, t, head, transform, unit, out);
  a += 3 * head;
  if (b) b += 3 * head;
  out += 3 * head;
  const std::size_t n = (vertices - head) / 8;
  if (b && unit) blocks_for<true, true>(a, b, t, n, transform, streaming, out);
  if (b && !unit) blocks_for<true, false>(a, b, t, n, transform, streaming, out);
  if (!b && unit) blocks_for<false, true>(a, b, t, n, transform, streaming, out);
  if (!b && !unit) blocks_for<false, false>(a, b, t, n, transform, streaming, out);
  const std::size_t done = 8 * n;
  blend_transform_portable(a + 3 * done, b ? b + 3 * done : nullptr, t, vertices - head - done, transform, unit,
                           out + 3 * done);
  return true;
#else
  (void)a, (void)b, (void)t, (void)vertices, (void)transform, (void)unit, (void)out;
  return false;
#endif
}

void blend_transform(const float* a, const float* b, float t, std::size_t vertices,
                     const VertexTransform& transform, float* out) {
  if (!blend_transform_avx2(a, b, t, vertices, transform, false, out))
    blend_transform_portable(a, b, t, vertices, transform, false, out);
}

void blend_normals(const float* a, const float* b, float t, std::size_t vertices,
                   const VertexTransform& transform, float* out) {
  VertexTransform linear = transform;
  for (float& c : linear.c) c = 0;
  if (!blend_transform_avx2(a, b, t, vertices, linear, true, out))
    blend_transform_portable(a, b, t, vertices, linear, true, out);
}

}  // namespace lungstream::sdk
