// The intra-frame reference: one frame compressed alone with Draco.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "lungstream/result.h"

namespace lungstream::bench {

// Bits per axis that make Draco's grid over the positions' bounding box at
// least as fine as step_mm (Draco quantizes the largest extent into
// 2^bits - 1 steps), at most 30.
int draco_quantization_bits(std::span<const float> xyz_mm, double step_mm);

// Bytes of the mesh (positions and triangles) encoded by Draco with position
// quantization `bits` at its default speed (the draco_encoder tool's -cl 7).
// Error (unsupported) when Draco refuses the mesh.
Result<std::size_t> draco_mesh_bytes(std::span<const float> xyz_mm,
                                     std::span<const std::uint32_t> indices, int bits);

}  // namespace lungstream::bench
