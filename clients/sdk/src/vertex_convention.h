// The stream's vertices (LPS, mm) in an output convention (presentation.h
// has the axes), through the registration when one is given.
#pragma once

#include <cstddef>

#include "lungstream/sdk/presentation.h"
#include "vertex_transform.h"

namespace lungstream::sdk {

// Model (LPS mm) to output: the convention's axes and units, or with a
// registration the world (mm, right-handed) in the convention's units.
VertexTransform output_transform(VertexConvention convention, const RigidTransform* model_to_world);

// Whether the convention mirrors the stream's frame (triangles wound the
// other way keep facing outwards).
inline bool reverses_winding(VertexConvention convention) {
  return convention == VertexConvention::unity;
}

}  // namespace lungstream::sdk
