// Prediction from a deformation basis, in integer arithmetic (see codec.h).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "lungstream/codec/codec.h"
#include "residual.h"
#include "xxh64_stream.h"

namespace lungstream::codec::detail {

inline constexpr unsigned kCoefficientBits = 16;  // c_k * f_k carries 16 extra fraction bits
inline constexpr std::uint32_t kMaxFractionBits = 24;

// out[i] = clamp_int32((a[i] * 2^16 + sum_k c_k f_k[i] + 2^(F+15)) >> (F+16)).
// coefficients.size() == basis.field_count(); out.size() == 3 * vertex_count.
// For the values first .. first + out.size() - 1 of the frame.
void predict_from_basis(const Basis& basis, std::span<const std::int32_t> coefficients,
                        std::size_t first, std::span<std::int32_t> out);

// Least-squares coefficients that make predict_from_basis closest to q;
// hash, when given, is fed q's bytes in the same pass.
class CoefficientFit {
 public:
  explicit CoefficientFit(const Basis& basis);
  std::vector<std::int32_t> fit(std::span<const std::int32_t> q, Xxh64Stream* hash = nullptr) const;

 private:
  const Basis* basis_;
  std::vector<double> gram_inverse_;  // K x K, row major; 0 rows for degenerate fields
};

}  // namespace lungstream::codec::detail
