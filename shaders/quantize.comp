#version 450
// Quantizes positions to the codec's integer grid exactly as the CPU codec
// does (compute/codec, quantize): q = round((double(p) - origin) / step), in
// double precision, rounding halves away from zero like std::round. A value
// outside int32 (or not finite) raises the overflow flag instead.
layout(local_size_x = 256) in;

layout(std430, set = 0, binding = 0) readonly buffer Positions { float positions[]; };
layout(std430, set = 0, binding = 1) writeonly buffer Quantized { int quantized[]; };
layout(std430, set = 0, binding = 2) buffer Flags { uint overflow; };

layout(push_constant) uniform Push {
  double origin_x, origin_y, origin_z;  // mm
  double step;                          // mm
  uint vertex_count;
  uint first_vertex;
} push;

void main() {
  const uint v = push.first_vertex + gl_GlobalInvocationID.x;
  if (v >= push.vertex_count) return;
  const double origin[3] = double[3](push.origin_x, push.origin_y, push.origin_z);
  for (uint c = 0; c < 3; ++c) {
    const uint i = 3 * v + c;
    precise double x = (double(positions[i]) - origin[c]) / push.step;
    precise double r = trunc(x);
    if (abs(x - r) >= 0.5LF) r += sign(x);  // x - r is exact
    if (r >= -2147483648.0LF && r <= 2147483647.0LF) {
      quantized[i] = int(r);
    } else {
      quantized[i] = 0;
      atomicOr(overflow, 1u);
    }
  }
}
