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
LUNGSTREAM_AVX2 inline void store(float* out, __m256 v);

template <bool Streaming>
LUNGSTREAM_AVX2 inline void store_aos(const Soa& v, float* out) {
  const __m256 y = _mm256_permutevar8x32_ps(v.y, _mm256_setr_epi32(7, 0, 1, 2, 3, 4, 5, 6));
  const __m256 z = _mm256_permutevar8x32_ps(v.z, _mm256_setr_epi32(6, 7, 0, 1, 2, 3, 4, 5));
  store<Streaming>(out, _mm256_blend_ps(_mm256_blend_ps(v.x, y, kLanes147), z, kLanes25));
  store<Streaming>(out + 8, _mm256_blend_ps(_mm256_blend_ps(v.x, y, kLanes25), z, kLanes036));
  store<Streaming>(out + 16, _mm256_blend_ps(_mm256_blend_ps(v.x, y, kLanes036), z, kLanes147));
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

template <bool Streaming>
LUNGSTREAM_AVX2 inline void store(float* out, __m256 v) {
  if constexpr (Streaming) {
    _mm256_stream_ps(out, v);
  } else {
    _mm256_storeu_ps(out, v);
  }
}

// (s0 x, s1 z, s2 y) in the vertices' own layout: y and z trade places
// within each vertex, two of them across a register boundary (OpenXR's and
// Unity's axes without a registration).
struct SwapYz {
  __m256 scale0, scale1, scale2;  // s0 s1 s2 repeated, from each register's first component
};

LUNGSTREAM_AVX2 inline SwapYz swap_yz_scales(const VertexTransform& x) {
  const float s[3] = {x.m[0][0], x.m[1][2], x.m[2][1]};
  float pattern[3][8];  // register k starts at component (8 k) mod 3
  for (int k = 0; k < 3; ++k)
    for (int lane = 0; lane < 8; ++lane) pattern[k][lane] = s[(8 * k + lane) % 3];
  return {_mm256_loadu_ps(pattern[0]), _mm256_loadu_ps(pattern[1]), _mm256_loadu_ps(pattern[2])};
}

template <bool Streaming>
LUNGSTREAM_AVX2 inline void store_swapped(__m256 l0, __m256 l1, __m256 l2, const SwapYz& s, float* out) {
  // out0 = x0 z0 y0 x1 z1 y1 x2 z2, out1 = y2 x3 z3 y3 x4 z4 y4 x5, out2 = z5 y5 x6 z6 y6 x7 z7 y7.
  const __m256 o0 = _mm256_blend_ps(_mm256_permutevar8x32_ps(l0, _mm256_setr_epi32(0, 2, 1, 3, 5, 4, 6, 7)),
                                    _mm256_permutevar8x32_ps(l1, _mm256_set1_epi32(0)), 0x80);
  const __m256 o1 = _mm256_blend_ps(_mm256_permutevar8x32_ps(l1, _mm256_setr_epi32(0, 1, 3, 2, 4, 6, 5, 7)),
                                    _mm256_permutevar8x32_ps(l0, _mm256_set1_epi32(7)), 0x01);
  const __m256 o2 = _mm256_permutevar8x32_ps(l2, _mm256_setr_epi32(1, 0, 2, 4, 3, 5, 7, 6));
  store<Streaming>(out, _mm256_mul_ps(o0, s.scale0));
  store<Streaming>(out + 8, _mm256_mul_ps(o1, s.scale1));
  store<Streaming>(out + 16, _mm256_mul_ps(o2, s.scale2));
}

enum class Shape { general, identity, swap_yz };

// Identity: the blend alone, in the vertices' own layout (the stream's
// convention without a registration).
template <bool Blend, Shape Kind, bool Unit, bool Streaming>
LUNGSTREAM_AVX2 void blocks(const float* a, const float* b, float t, std::size_t blocks,
                            const VertexTransform& x, float* out) {
  const __m256 tv = _mm256_set1_ps(t);
  const SwapYz swap = swap_yz_scales(x);
  for (std::size_t i = 0; i < blocks; ++i, a += 24, b += Blend ? 24 : 0, out += 24) {
    __m256 l0 = _mm256_loadu_ps(a), l1 = _mm256_loadu_ps(a + 8), l2 = _mm256_loadu_ps(a + 16);
    if constexpr (Blend) {
      l0 = _mm256_fmadd_ps(tv, _mm256_sub_ps(_mm256_loadu_ps(b), l0), l0);
      l1 = _mm256_fmadd_ps(tv, _mm256_sub_ps(_mm256_loadu_ps(b + 8), l1), l1);
      l2 = _mm256_fmadd_ps(tv, _mm256_sub_ps(_mm256_loadu_ps(b + 16), l2), l2);
    }
    if constexpr (Kind == Shape::identity) {
      store<Streaming>(out, l0);
      store<Streaming>(out + 8, l1);
      store<Streaming>(out + 16, l2);
    } else if constexpr (Kind == Shape::swap_yz) {
      store_swapped<Streaming>(l0, l1, l2, swap, out);
    } else {
      const Soa p = to_soa(l0, l1, l2);
      const Soa q{row(x, 0, p), row(x, 1, p), row(x, 2, p)};
      store_aos<Streaming>(Unit ? unit(q) : q, out);
    }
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

template <bool Blend, Shape Kind, bool Unit>
void blocks_for(const float* a, const float* b, float t, std::size_t n, const VertexTransform& x,
                bool streaming, float* out) {
  if (streaming) {
    blocks<Blend, Kind, Unit, true>(a, b, t, n, x, out);
    _mm_sfence();
  } else {
    blocks<Blend, Kind, Unit, false>(a, b, t, n, x, out);
  }
}

// Whether the transform only scales each axis after taking them in the
// order `from` (no offset).
bool only_scales(const VertexTransform& x, const int (&from)[3]) {
  for (int r = 0; r < 3; ++r) {
    if (x.c[r] != 0) return false;
    for (int k = 0; k < 3; ++k)
      if ((k == from[r]) != (x.m[r][k] != 0)) return false;
  }
  return true;
}

Shape shape_of(const VertexTransform& x, bool unit) {
  if (unit) return Shape::general;
  if (only_scales(x, {0, 1, 2}) && x.m[0][0] == 1 && x.m[1][1] == 1 && x.m[2][2] == 1) return Shape::identity;
  if (only_scales(x, {0, 2, 1})) return Shape::swap_yz;
  return Shape::general;
}

template <bool Blend>
void blocks_of_shape(const float* a, const float* b, float t, std::size_t n, const VertexTransform& x, bool unit,
                     bool streaming, float* out) {
  switch (shape_of(x, unit)) {
    case Shape::identity: return blocks_for<Blend, Shape::identity, false>(a, b, t, n, x, streaming, out);
    case Shape::swap_yz: return blocks_for<Blend, Shape::swap_yz, false>(a, b, t, n, x, streaming, out);
    case Shape::general: break;
  }
  if (unit) return blocks_for<Blend, Shape::general, true>(a, b, t, n, x, streaming, out);
  blocks_for<Blend, Shape::general, false>(a, b, t, n, x, streaming, out);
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
  if (b) {
    blocks_of_shape<true>(a, b, t, n, transform, unit, streaming, out);
  } else {
    blocks_of_shape<false>(a, b, t, n, transform, unit, streaming, out);
  }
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
