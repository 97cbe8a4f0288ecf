#version 450
#extension GL_GOOGLE_include_directive : require
// One pass per frame: positions = base + sum_k scalar[k] * field_k for up to
// four displacement fields (xyz float streams like the base), and the same
// positions quantized to the codec's integer grid (grid.glsl). Fusing the two
// reads the inputs once and never reads the positions back.
// Every float operation is a single correctly rounded add or multiply in a
// fixed order (`precise` forbids fusing them), so positions are bit-identical
// to the CPU reference and the integers to codec::quantize.
// An invocation takes one vec4 of the flat x,y,z,x,y,z... stream, so
// neighbouring invocations read neighbouring 16 bytes (and lavapipe, which
// loads memory lane by lane, makes one trip per four floats instead of four).
// Buffers are padded to whole vec4s; padding is computed but never flagged.
#include "grid.glsl"

layout(local_size_x = 256) in;

layout(std430, set = 0, binding = 0) readonly buffer Base { vec4 base[]; };
layout(std430, set = 0, binding = 1) readonly buffer Field0 { vec4 field0[]; };
layout(std430, set = 0, binding = 2) readonly buffer Field1 { vec4 field1[]; };
layout(std430, set = 0, binding = 3) readonly buffer Field2 { vec4 field2[]; };
layout(std430, set = 0, binding = 4) readonly buffer Field3 { vec4 field3[]; };
layout(std430, set = 0, binding = 5) writeonly buffer Positions { vec4 positions[]; };
layout(std430, set = 0, binding = 6) writeonly buffer Quantized { ivec4 quantized[]; };
layout(std430, set = 0, binding = 7) buffer Flags { uint overflow; };

layout(push_constant) uniform Push {
  uint item_count;   // vec4s in this chunk's buffers
  uint first_item;   // of this dispatch, within the chunk
  uint float_count;  // 3 x the chunk's vertices: what lies past it is padding
  uint field_count;  // 1..4
  vec4 scalars;
  double origin_x, origin_y, origin_z;  // grid origin, mm
  double step;                          // grid step, mm
  double inverse_step;                  // 1/step, 1/mm
} push;

void main() {
  const uint j = push.first_item + gl_GlobalInvocationID.x;
  if (j >= push.item_count) return;
  precise vec4 p = base[j] + push.scalars.x * field0[j];
  if (push.field_count > 1) p = p + push.scalars.y * field1[j];
  if (push.field_count > 2) p = p + push.scalars.z * field2[j];
  if (push.field_count > 3) p = p + push.scalars.w * field3[j];
  positions[j] = p;

  // Float 4j + k of the stream is axis (j + k) mod 3 (chunks start at whole vertices).
  const uint axis = j % 3;
  const dvec3 o = axis == 0 ? dvec3(push.origin_x, push.origin_y, push.origin_z)
                : axis == 1 ? dvec3(push.origin_y, push.origin_z, push.origin_x)
                            : dvec3(push.origin_z, push.origin_x, push.origin_y);
  const dvec4 origin = dvec4(o, o.x);
  ivec4 q;
  bool off_grid = false;
  for (uint k = 0; k < 4; ++k) {
    int value;
    const bool fits = grid_round(p[k], origin[k], push.step, push.inverse_step, value);
    q[k] = value;
    off_grid = off_grid || (!fits && 4 * j + k < push.float_count);
  }
  quantized[j] = q;
  if (off_grid) atomicOr(overflow, 1u);
}
