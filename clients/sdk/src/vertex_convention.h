// The stream's vertices (LPS, mm) in an output convention (presentation.h
// has the axes), blended between two frames on the way.
#pragma once

#include <cstddef>

#include "lungstream/sdk/presentation.h"

namespace lungstream::sdk {

// out = convert(a + t * (b - a)) for `vertices` vertices (3 floats each); b
// null writes a alone. out must not overlap a or b.
void write_vertices(const float* a, const float* b, float t, std::size_t vertices,
                    VertexConvention convention, float* out);

// Whether the convention mirrors the stream's frame (triangles wound the
// other way keep facing outwards).
inline bool reverses_winding(VertexConvention convention) {
  return convention == VertexConvention::unity;
}

}  // namespace lungstream::sdk
