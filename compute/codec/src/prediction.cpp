#include "prediction.h"

#include <algorithm>
#if defined(__x86_64__)
#include <immintrin.h>
#endif
#include <cmath>
#include <limits>

#include "cpu_paths.h"

namespace lungstream::codec::detail {

namespace {

std::int32_t clamp_int32(std::int64_t v) {
  return static_cast<std::int32_t>(std::clamp<std::int64_t>(
      v, std::numeric_limits<std::int32_t>::min(), std::numeric_limits<std::int32_t>::max()));
}

// Field counts are small; the common cases get their own loops, with the
// field pointers in locals so the compiler can vectorize (out never aliases
// the basis).
void predict_one(const std::int32_t* __restrict a, const std::int32_t* __restrict f0,
                 std::int64_t c0, unsigned shift, std::size_t n, std::int32_t* __restrict out) {
  const std::int64_t half = std::int64_t{1} << (shift - 1);
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t acc =
        static_cast<std::int64_t>(a[i]) * (std::int64_t{1} << kCoefficientBits) + half + c0 * f0[i];
    out[i] = clamp_int32(acc >> shift);
  }
}

#ifdef LUNGSTREAM_CODEC_AVX2
// The single-field loop four values at a time. Same integers as predict_one:
// the 32x32->64 multiply is exact (|c| < 2^31, |f| <= 2^24), the arithmetic
// shift is built from a logical one (x >> s == ~(~x >>> s) for negative x),
// and the clamp compares in 64 bits.
__attribute__((target("avx2"))) void predict_one_avx2(const std::int32_t* __restrict a,
                                                      const std::int32_t* __restrict f0,
                                                      std::int64_t c0, unsigned shift,
                                                      std::size_t n,
                                                      std::int32_t* __restrict out) {
  const std::int64_t half = std::int64_t{1} << (shift - 1);
  const __m256i vc = _mm256_set1_epi64x(c0);
  const __m256i vhalf = _mm256_set1_epi64x(half);
  const __m256i vmin = _mm256_set1_epi64x(std::numeric_limits<std::int32_t>::min());
  const __m256i vmax = _mm256_set1_epi64x(std::numeric_limits<std::int32_t>::max());
  const __m256i zero = _mm256_setzero_si256();
  const __m256i even = _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7);
  const __m128i vshift = _mm_cvtsi32_si128(static_cast<int>(shift));
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    const __m256i va = _mm256_cvtepi32_epi64(_mm_loadu_si128(reinterpret_cast<const __m128i*>(a + i)));
    const __m256i vf = _mm256_cvtepi32_epi64(_mm_loadu_si128(reinterpret_cast<const __m128i*>(f0 + i)));
    __m256i acc = _mm256_add_epi64(_mm256_slli_epi64(va, static_cast<int>(kCoefficientBits)), vhalf);
    acc = _mm256_add_epi64(acc, _mm256_mul_epi32(vc, vf));
    const __m256i sign = _mm256_cmpgt_epi64(zero, acc);
    __m256i v = _mm256_xor_si256(_mm256_srl_epi64(_mm256_xor_si256(acc, sign), vshift), sign);
    v = _mm256_blendv_epi8(v, vmax, _mm256_cmpgt_epi64(v, vmax));
    v = _mm256_blendv_epi8(v, vmin, _mm256_cmpgt_epi64(vmin, v));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + i),
                     _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(v, even)));
  }
  predict_one(a + i, f0 + i, c0, shift, n - i, out + i);
}

// The single-field loop eight values at a time, in AVX-512's 64-bit lanes:
// its arithmetic shift and 64-bit min and max are single instructions.
// GCC 12 takes the intrinsics' undefined pass-through vector for an
// uninitialized variable.
#if !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
__attribute__((target("avx512f"))) void predict_one_avx512(const std::int32_t* __restrict a,
                                                          const std::int32_t* __restrict f0,
                                                          std::int64_t c0, unsigned shift,
                                                          std::size_t n,
                                                          std::int32_t* __restrict out) {
  const __m512i vc = _mm512_set1_epi64(c0);
  const __m512i vhalf = _mm512_set1_epi64(std::int64_t{1} << (shift - 1));
  const __m512i vmin = _mm512_set1_epi64(std::numeric_limits<std::int32_t>::min());
  const __m512i vmax = _mm512_set1_epi64(std::numeric_limits<std::int32_t>::max());
  const __m128i vshift = _mm_cvtsi32_si128(static_cast<int>(shift));
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    const __m512i va = _mm512_cvtepi32_epi64(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(a + i)));
    const __m512i vf = _mm512_cvtepi32_epi64(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(f0 + i)));
    __m512i acc = _mm512_add_epi64(_mm512_slli_epi64(va, kCoefficientBits), vhalf);
    acc = _mm512_add_epi64(acc, _mm512_mul_epi32(vc, vf));
    const __m512i v = _mm512_min_epi64(_mm512_max_epi64(_mm512_sra_epi64(acc, vshift), vmin), vmax);
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + i), _mm512_cvtepi64_epi32(v));
  }
  predict_one(a + i, f0 + i, c0, shift, n - i, out + i);
}
#if !defined(__clang__)
#pragma GCC diagnostic pop
#endif

#endif

void predict_two(const std::int32_t* __restrict a, const std::int32_t* __restrict f0,
                 const std::int32_t* __restrict f1, std::int64_t c0, std::int64_t c1,
                 unsigned shift, std::size_t n, std::int32_t* __restrict out) {
  const std::int64_t half = std::int64_t{1} << (shift - 1);
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t acc =
        static_cast<std::int64_t>(a[i]) * (std::int64_t{1} << kCoefficientBits) + half +
        c0 * f0[i] + c1 * f1[i];
    out[i] = clamp_int32(acc >> shift);
  }
}

void predict_any(const std::int32_t* a, const std::int32_t* const* f, const std::int64_t* c,
                 std::size_t field_count, unsigned shift, std::size_t n, std::int32_t* out) {
  const std::int64_t half = std::int64_t{1} << (shift - 1);
  for (std::size_t i = 0; i < n; ++i) {
    std::int64_t acc =
        static_cast<std::int64_t>(a[i]) * (std::int64_t{1} << kCoefficientBits) + half;
    for (std::size_t k = 0; k < field_count; ++k) acc += c[k] * f[k][i];
    out[i] = clamp_int32(acc >> shift);
  }
}

}  // namespace

void predict_from_basis(const Basis& basis, std::span<const std::int32_t> coefficients,
                        std::size_t first, std::span<std::int32_t> out) {
  const std::size_t k_count = basis.field_count();
  const std::int32_t* fields[kMaxBasisFields] = {};
  std::int64_t c[kMaxBasisFields] = {};
  for (std::size_t k = 0; k < k_count; ++k) {
    fields[k] = basis.field(k).data() + first;
    c[k] = coefficients[k];
  }
  const unsigned shift = basis.fraction_bits() + kCoefficientBits;
  const std::size_t n = out.size();
  const std::int32_t* a = basis.anchor().data() + first;
  switch (k_count) {
    case 1:
#ifdef LUNGSTREAM_CODEC_AVX2
      if (codec_path() == CodecPath::avx512) {
        predict_one_avx512(a, fields[0], c[0], shift, n, out.data());
        break;
      }
      if (codec_path() == CodecPath::avx2) {
        predict_one_avx2(a, fields[0], c[0], shift, n, out.data());
        break;
      }
#endif
      predict_one(a, fields[0], c[0], shift, n, out.data());
      break;
    case 2:
      predict_two(a, fields[0], fields[1], c[0], c[1], shift, n, out.data());
      break;
    default:
      predict_any(a, fields, c, k_count, shift, n, out.data());
      break;
  }
}

namespace {

// One field's four partial sums of f * (q * q_scale - a * a_scale) over the
// values first..end, sums[j] taking the values i with i % 4 == j in order
// (the tail goes to sums[0]).
void add_fit_sums(const std::int32_t* f, const std::int32_t* q, const std::int32_t* a,
                  std::size_t first, std::size_t end, double q_scale, double a_scale,
                  double* sums) {
  const auto term = [&](std::size_t i) {
    return static_cast<double>(f[i]) *
           (static_cast<double>(q[i]) * q_scale - static_cast<double>(a[i]) * a_scale);
  };
  std::size_t i = first;
  for (; i + 4 <= end; i += 4)
    for (std::size_t j = 0; j < 4; ++j) sums[j] += term(i + j);
  for (; i < end; ++i) sums[0] += term(i);
}

#ifdef LUNGSTREAM_CODEC_AVX2
// Four values' terms added to the sums, lane j of the vector being sums[j]:
// the same operations in the same order on each lane (no FMA: the products
// round as the portable loop's do), so the same doubles.
__attribute__((target("avx2"), always_inline)) inline __m256d add_fit_terms(
    __m256d sums, const std::int32_t* f, const std::int32_t* q, const std::int32_t* a,
    std::size_t i, __m256d q_scale, __m256d a_scale) {
  const auto load = [](const std::int32_t* p) {
    return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
  };
  const __m256d vf = _mm256_cvtepi32_pd(load(f + i));
  const __m256d vq = _mm256_cvtepi32_pd(load(q + i));
  const __m256d va = _mm256_cvtepi32_pd(load(a + i));
  const __m256d d = _mm256_sub_pd(_mm256_mul_pd(vq, q_scale), _mm256_mul_pd(va, a_scale));
  return _mm256_add_pd(sums, _mm256_mul_pd(vf, d));
}

// add_fit_sums with AVX2, the same doubles.
__attribute__((target("avx2"))) void add_fit_sums_avx2(const std::int32_t* f,
                                                       const std::int32_t* q,
                                                       const std::int32_t* a, std::size_t first,
                                                       std::size_t end, double q_scale,
                                                       double a_scale, double* sums) {
  const __m256d vq_scale = _mm256_set1_pd(q_scale);
  const __m256d va_scale = _mm256_set1_pd(a_scale);
  __m256d acc = _mm256_loadu_pd(sums);
  std::size_t i = first;
  for (; i + 4 <= end; i += 4) acc = add_fit_terms(acc, f, q, a, i, vq_scale, va_scale);
  _mm256_storeu_pd(sums, acc);
  add_fit_sums(f, q, a, i, end, q_scale, a_scale, sums);
}
#endif

}  // namespace

CoefficientFit::CoefficientFit(const Basis& basis) : basis_(&basis) {
  const std::size_t k_count = basis.field_count();
  std::vector<double> gram(k_count * k_count, 0.0);
  for (std::size_t k = 0; k < k_count; ++k)
    for (std::size_t l = k; l < k_count; ++l) {
      const auto fk = basis.field(k);
      const auto fl = basis.field(l);
      double s = 0.0;
      for (std::size_t i = 0; i < fk.size(); ++i)
        s += static_cast<double>(fk[i]) * static_cast<double>(fl[i]);
      gram[k * k_count + l] = gram[l * k_count + k] = s;
    }
  // Gauss-Jordan with partial pivoting; a (numerically) dependent field gets
  // a zero row, so its coefficient is 0.
  std::vector<double> inv(k_count * k_count, 0.0);
  for (std::size_t k = 0; k < k_count; ++k) inv[k * k_count + k] = 1.0;
  double scale = 0.0;
  for (double g : gram) scale = std::max(scale, std::abs(g));
  std::vector<bool> dead(k_count, false);
  for (std::size_t col = 0; col < k_count; ++col) {
    std::size_t pivot = col;
    for (std::size_t r = col + 1; r < k_count; ++r)
      if (std::abs(gram[r * k_count + col]) > std::abs(gram[pivot * k_count + col])) pivot = r;
    if (std::abs(gram[pivot * k_count + col]) <= 1e-12 * scale) {
      dead[col] = true;
      continue;
    }
    for (std::size_t j = 0; j < k_count; ++j) {
      std::swap(gram[col * k_count + j], gram[pivot * k_count + j]);
      std::swap(inv[col * k_count + j], inv[pivot * k_count + j]);
    }
    const double d = gram[col * k_count + col];
    for (std::size_t j = 0; j < k_count; ++j) {
      gram[col * k_count + j] /= d;
      inv[col * k_count + j] /= d;
    }
    for (std::size_t r = 0; r < k_count; ++r) {
      if (r == col) continue;
      const double m = gram[r * k_count + col];
      if (m == 0.0) continue;
      for (std::size_t j = 0; j < k_count; ++j) {
        gram[r * k_count + j] -= m * gram[col * k_count + j];
        inv[r * k_count + j] -= m * inv[col * k_count + j];
      }
    }
  }
  for (std::size_t k = 0; k < k_count; ++k)
    if (dead[k])
      for (std::size_t j = 0; j < k_count; ++j) inv[k * k_count + j] = inv[j * k_count + k] = 0.0;
  gram_inverse_ = std::move(inv);
}

std::vector<std::int32_t> CoefficientFit::fit(std::span<const std::int32_t> q,
                                               Xxh64Stream* hash) const {
  const Basis& basis = *basis_;
  const std::size_t k_count = basis.field_count();
  const double q_scale =
      std::ldexp(1.0, static_cast<int>(basis.fraction_bits() + kCoefficientBits));
  const double a_scale = std::ldexp(1.0, static_cast<int>(kCoefficientBits));
  const std::int32_t* a = basis.anchor().data();
  // Four partial sums a field: the additions are independent, so they
  // pipeline. Block by block over q (each block read once for every field
  // and the hash); each field's sums take the values in the same order as
  // one loop over the frame would.
  double part[kMaxBasisFields][4] = {};
  for (std::size_t first = 0; first < q.size(); first += kBlockValues) {
    const std::size_t end = std::min(q.size(), first + kBlockValues);
    // The block is hashed first, while the sums below find it in cache.
    if (hash) hash->update(q.subspan(first, end - first));
    for (std::size_t k = 0; k < k_count; ++k) {
      const std::int32_t* f = basis.field(k).data();
#ifdef LUNGSTREAM_CODEC_AVX2
      if (codec_uses_avx2()) {
        add_fit_sums_avx2(f, q.data(), a, first, end, q_scale, a_scale, part[k]);
        continue;
      }
#endif
      add_fit_sums(f, q.data(), a, first, end, q_scale, a_scale, part[k]);
    }
  }
  std::vector<double> rhs(k_count, 0.0);
  for (std::size_t k = 0; k < k_count; ++k)
    rhs[k] = (part[k][0] + part[k][1]) + (part[k][2] + part[k][3]);
  std::vector<std::int32_t> c(k_count, 0);
  constexpr double lim = static_cast<double>(std::numeric_limits<std::int32_t>::max());
  for (std::size_t k = 0; k < k_count; ++k) {
    double v = 0.0;
    for (std::size_t j = 0; j < k_count; ++j) v += gram_inverse_[k * k_count + j] * rhs[j];
    c[k] = static_cast<std::int32_t>(std::isfinite(v) ? std::clamp(std::round(v), -lim, lim) : 0.0);
  }
  return c;
}

}  // namespace lungstream::codec::detail
