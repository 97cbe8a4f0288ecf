// The embedded SPIR-V of the shaders in shaders/. Each span is valid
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
// The viewer's graphics pair (clients/viewer): the lung's vertices to clip
// space, and its colour (solid, phase or displacement) under a head light.
std::span<const std::uint32_t> mesh_vertex_spirv();
std::span<const std::uint32_t> mesh_fragment_spirv();

}  // namespace lungstream::shaders
