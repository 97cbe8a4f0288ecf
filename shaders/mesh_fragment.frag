#version 450
// Colours the lung by params.x: 0 solid, 1 phase (params.y: 0 inhalation,
// 1 exhalation), 2 displacement through viridis over [0, params.z] mm; a
// negative scalar is a fiducial marker (white). A head light: ambient plus
// diffuse on the side facing the eye. params.w is the alpha.
layout(location = 0) in vec3 world_normal;
layout(location = 1) in vec3 to_eye;
layout(location = 2) in float vertex_scalar;

layout(push_constant) uniform View {
  mat4 clip_from_world;
  vec4 eye_world;
  vec4 params;
} view;

layout(location = 0) out vec4 colour;

// Viridis (matplotlib), a polynomial fit good to about 1% over [0, 1].
vec3 viridis(float t) {
  const vec3 c0 = vec3(0.2777273272234177, 0.005407344544966578, 0.3340998053353061);
  const vec3 c1 = vec3(0.1050930431085774, 1.404613529898575, 1.384590162594685);
  const vec3 c2 = vec3(-0.3308618287255563, 0.214847559468213, 0.09509516302823659);
  const vec3 c3 = vec3(-4.634230498983486, -5.799100973351585, -19.33244095627987);
  const vec3 c4 = vec3(6.228269936347081, 14.17993336680509, 56.69055260068105);
  const vec3 c5 = vec3(4.776384997670288, -13.74514537774601, -65.35303263337234);
  const vec3 c6 = vec3(-5.435455855934631, 4.645852612178535, 26.3124352495832);
  return c0 + t * (c1 + t * (c2 + t * (c3 + t * (c4 + t * (c5 + t * c6)))));
}

void main() {
  vec3 base;
  if (vertex_scalar < 0.0) {
    base = vec3(1.0);
  } else if (view.params.x == 1.0) {
    base = view.params.y == 0.0 ? vec3(0.95, 0.55, 0.35) : vec3(0.40, 0.60, 0.95);
  } else if (view.params.x == 2.0) {
    base = viridis(clamp(vertex_scalar / max(view.params.z, 1e-6), 0.0, 1.0));
  } else {
    base = vec3(0.90, 0.62, 0.60);
  }
  float facing = max(dot(normalize(world_normal), normalize(to_eye)), 0.0);
  colour = vec4(base * (0.35 + 0.65 * facing), view.params.w);
}
