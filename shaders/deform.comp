#version 450
// positions = base + sum_k scalar[k] * field_k, for up to four displacement
// fields, each an xyz float array like the base. Every operation is a single
// correctly rounded float add or multiply in a fixed order (`precise` forbids
// fusing them), so the result is bit-identical to the CPU reference.
layout(local_size_x = 256) in;

layout(std430, set = 0, binding = 0) readonly buffer Base { float base[]; };
layout(std430, set = 0, binding = 1) readonly buffer Field0 { float field0[]; };
layout(std430, set = 0, binding = 2) readonly buffer Field1 { float field1[]; };
layout(std430, set = 0, binding = 3) readonly buffer Field2 { float field2[]; };
layout(std430, set = 0, binding = 4) readonly buffer Field3 { float field3[]; };
layout(std430, set = 0, binding = 5) writeonly buffer Positions { float positions[]; };

layout(push_constant) uniform Push {
  uint vertex_count;  // vertices in this chunk's buffers
  uint first_vertex;  // of this dispatch, within the chunk
  uint field_count;   // 1..4
  uint pad;
  vec4 scalars;
} push;

void main() {
  const uint v = push.first_vertex + gl_GlobalInvocationID.x;
  if (v >= push.vertex_count) return;
  for (uint c = 0; c < 3; ++c) {
    const uint i = 3 * v + c;
    precise float p = base[i] + push.scalars.x * field0[i];
    if (push.field_count > 1) p = p + push.scalars.y * field1[i];
    if (push.field_count > 2) p = p + push.scalars.z * field2[i];
    if (push.field_count > 3) p = p + push.scalars.w * field3[i];
    positions[i] = p;
  }
}
