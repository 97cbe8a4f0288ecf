// The embedded SPIR-V of the compute shaders in shaders/. Each span is valid
// for the life of the program; its bindings and push constants are documented
// at the top of the .comp file.
#pragma once

#include <cstdint>
#include <span>

namespace lungstream::shaders {

// base + sum_k scalar_k * field_k (up to four fields), bit-identical to the CPU,
// and the same positions on the codec's int32 grid, exactly as codec::quantize.
std::span<const std::uint32_t> deform_spirv();
// Area-weighted vertex normals from the triangles around each vertex.
std::span<const std::uint32_t> normals_spirv();

}  // namespace lungstream::shaders
