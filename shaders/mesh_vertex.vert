#version 450
// The viewer's lung: world-space positions (mm) and normals, and one scalar a
// vertex (displacement from the rest shape in mm; negative marks a fiducial).
// Push constants (both stages): clip_from_world (column-major), the eye's
// position in the world (xyz), and params (mode, phase, displacement_max_mm, alpha).
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in float scalar;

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
  vertex_scalar = scalar;
}
