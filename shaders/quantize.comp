#version 450
// Quantizes positions to the codec's integer grid exactly as the CPU codec
// does (compute/codec, quantize): q = round((double(p) - origin) / step), in
// double precision, rounding halves away from zero like std::round. A value
// outside int32 (or not finite) raises the overflow flag instead.
// The quotient is first taken as a product with 1/step, which differs from
// the division by a few ulps at most; only when that lands within 1e-6 of a
// half-integer, where the rounding could differ, is the division done.
layout(local_size_x = 256) in;

layout(std430, set = 0, binding = 0) readonly buffer Positions { float positions[]; };
layout(std430, set = 0, binding = 1) writeonly buffer Quantized { int quantized[]; };
layout(std430, set = 0, binding = 2) buffer Flags { uint overflow; };

layout(push_constant) uniform Push {
  double origin_x, origin_y, origin_z;  // mm
  double step;                          // mm
  double inverse_step;                  // 1/step, 1/mm
  uint vertex_count;
  uint first_vertex;
} push;

void main() {
  const uint v = push.first_vertex + gl_GlobalInvocationID.x;
  if (v >= push.vertex_count) return;
  const double origin[3] = double[3](push.origin_x, push.origin_y, push.origin_z);
  for (uint c = 0; c < 3; ++c) {
    const uint i = 3 * v + c;
    precise double offset = double(positions[i]) - origin[c];
    precise double x = offset * push.inverse_step;
    if (abs(abs(x - trunc(x)) - 0.5LF) < 1e-6LF) x = offset / push.step;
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
