// What the vector fused kernels share: a step of eight vertices quantized
// exactly when the fast rounding cannot be trusted, and the end of a share.
#pragma once

#include <immintrin.h>

#include <cstdint>
#include <span>

#include "cpu_kernels.h"

namespace lungstream::deform {

// Redoes one step (24 values, three vectors of positions) with codec::quantize.
__attribute__((target("avx2"))) inline Status quantize_step_exactly(const codec::Grid& grid,
                                                                    const __m256 (&positions)[3],
                                                                    std::int32_t* quantized) {
  alignas(32) float exact[24];
  for (std::size_t r = 0; r < 3; ++r) _mm256_store_ps(exact + 8 * r, positions[r]);
  return codec::quantize(grid, exact, std::span(quantized, 24));
}

// Orders the streaming stores before the caller's next use of the frame, and
// leaves the values from `first` on (fewer than a step) to the portable kernel.
inline Status finish_share(const codec::Grid& grid, const FrameShare& share, std::size_t first,
                           bool streaming) {
  if (streaming) _mm_sfence();
  FrameShare rest = share;
  rest.begin = first;
  return deform_and_quantize_portable(grid, rest);
}

}  // namespace lungstream::deform
