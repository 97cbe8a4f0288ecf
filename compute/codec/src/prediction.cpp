#include "prediction.h"

#include <algorithm>
#if defined(__x86_64__)
#include <immintrin.h>
#endif
#include <cmath>
#include <limits>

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

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define LUNGSTREAM_CODEC_AVX2 1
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

bool has_avx2() {
  static const bool supported = __builtin_cpu_supports("avx2");
  return supported;
}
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
                        std::span<std::int32_t> out) {
  const std::size_t k_count = basis.field_count();
  const std::int32_t* fields[kMaxBasisFields] = {};
  std::int64_t c[kMaxBasisFields] = {};
  for (std::size_t k = 0; k < k_count; ++k) {
    fields[k] = basis.field(k).data();
    c[k] = coefficients[k];
  }
  const unsigned shift = basis.fraction_bits() + kCoefficientBits;
  const std::size_t n = basis.anchor().size();
  const std::int32_t* a = basis.anchor().data();
  switch (k_count) {
    case 1:
#ifdef LUNGSTREAM_CODEC_AVX2
      if (has_avx2()) {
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

std::vector<std::int32_t> CoefficientFit::fit(std::span<const std::int32_t> q) const {
  const Basis& basis = *basis_;
  const std::size_t k_count = basis.field_count();
  const double q_scale =
      std::ldexp(1.0, static_cast<int>(basis.fraction_bits() + kCoefficientBits));
  const double a_scale = std::ldexp(1.0, static_cast<int>(kCoefficientBits));
  const auto a = basis.anchor();
  std::vector<double> rhs(k_count, 0.0);
  for (std::size_t k = 0; k < k_count; ++k) {
    const auto f = basis.field(k);
    // Four partial sums: the additions are independent, so they pipeline.
    double part[4] = {0.0, 0.0, 0.0, 0.0};
    const auto term = [&](std::size_t i) {
      return static_cast<double>(f[i]) *
             (static_cast<double>(q[i]) * q_scale - static_cast<double>(a[i]) * a_scale);
    };
    std::size_t i = 0;
    for (; i + 4 <= q.size(); i += 4)
      for (std::size_t j = 0; j < 4; ++j) part[j] += term(i + j);
    for (; i < q.size(); ++i) part[0] += term(i);
    rhs[k] = (part[0] + part[1]) + (part[2] + part[3]);
  }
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
