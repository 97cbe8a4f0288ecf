#version 450
// Quantizes positions to the codec's integer grid: q = floor((p - origin) *
// inverse_step + 0.5), in float with no fused operations, so the integers are
// identical to the CPU's for the same positions.
layout(local_size_x = 256) in;

layout(std430, set = 0, binding = 0) readonly buffer Positions { float positions[]; };
layout(std430, set = 0, binding = 1) writeonly buffer Quantized { int quantized[]; };

layout(push_constant) uniform Push {
  uint vertex_count;
  uint first_vertex;
  float inverse_step;  // 1 / step, in 1/mm
  float pad;
  vec4 origin;         // xyz, mm
} push;

void main() {
  const uint v = push.first_vertex + gl_GlobalInvocationID.x;
  if (v >= push.vertex_count) return;
  for (uint c = 0; c < 3; ++c) {
    const uint i = 3 * v + c;
    precise float scaled = (positions[i] - push.origin[c]) * push.inverse_step + 0.5;
    quantized[i] = int(floor(scaled));
  }
}
