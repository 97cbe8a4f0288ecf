// The one pass sample() makes over a frame's vertices: blend two frames and
// map each vertex through an affine transform (the output convention, with
// the registration when one is given), AVX2 where the CPU has it.
#pragma once

#include <cstddef>

namespace lungstream::sdk {

// out = m * p + c for each vertex p (3 floats).
struct VertexTransform {
  float m[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  float c[3] = {0, 0, 0};
};

// out = transform(a + t * (b - a)) for `vertices` vertices (3 floats each); b
// null writes transform(a). out must not overlap a or b. Large outputs are
// written with streaming stores (a mapped vertex buffer is not read back).
void blend_transform(const float* a, const float* b, float t, std::size_t vertices,
                     const VertexTransform& transform, float* out);

// Normals the same way: out = unit(m * (a + t * (b - a))), c ignored; a
// zero vector stays zero. Exact for a rotation with a uniform scale, and for
// a mirror when the triangles are wound the other way too.
void blend_normals(const float* a, const float* b, float t, std::size_t vertices,
                   const VertexTransform& transform, float* out);

// The two paths the functions above choose between, for tests and
// benchmarks; `unit` normalizes as blend_normals does.
void blend_transform_portable(const float* a, const float* b, float t, std::size_t vertices,
                              const VertexTransform& transform, bool unit, float* out);
// False (and nothing written) where the CPU lacks AVX2 and FMA.
bool blend_transform_avx2(const float* a, const float* b, float t, std::size_t vertices,
                          const VertexTransform& transform, bool unit, float* out);

}  // namespace lungstream::sdk
