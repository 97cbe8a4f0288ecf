#version 450
// The viewer's lung in model space: positions (mm) and normals, each from its
// own buffer, and the static rest (xyz, mm; w 1 marks a fiducial marker's
// vertex). The scalar passed on is the displacement from rest in mm, or -1
// for a marker. Push constants (both stages): clip_from_world (column-major,
// the registration included), the eye's position in model space (xyz), and
// params (mode, phase, displacement_max_mm, alpha).
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec4 rest;

layout(push_constant) uniform View {
  mat4 clip_from_world;
  vec4 eye_world;
  vec4 params;
} view;

layout(location = 0) out vec3 world_normal;
layout(location = 1) out vec3 to_eye;
layout(location = 2) out float vertex_scalar;

void main() {
  gl_Position = view.clip_from_world * vec4(position, 1.0);
  world_normal = normal;
  to_eye = view.eye_world.xyz - position;
  vertex_scalar = rest.w > 0.5 ? -1.0 : length(position - rest.xyz);
}
