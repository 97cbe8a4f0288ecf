#version 450
// Per-vertex normals: the sum of the (area-weighted) normals of the triangles
// around each vertex, normalised. The triangles of vertex v are
// vertex_triangles[triangle_offsets[v] .. triangle_offsets[v + 1]).
layout(local_size_x = 256) in;

layout(std430, set = 0, binding = 0) readonly buffer Positions { float positions[]; };
layout(std430, set = 0, binding = 1) readonly buffer Indices { uint indices[]; };
layout(std430, set = 0, binding = 2) readonly buffer Offsets { uint triangle_offsets[]; };
layout(std430, set = 0, binding = 3) readonly buffer Triangles { uint vertex_triangles[]; };
layout(std430, set = 0, binding = 4) writeonly buffer Normals { float normals[]; };

layout(push_constant) uniform Push {
  uint vertex_count;
  uint first_vertex;
} push;

vec3 position(uint v) { return vec3(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]); }

void main() {
  const uint v = push.first_vertex + gl_GlobalInvocationID.x;
  if (v >= push.vertex_count) return;
  vec3 sum = vec3(0.0);
  for (uint k = triangle_offsets[v]; k < triangle_offsets[v + 1]; ++k) {
    const uint t = vertex_triangles[k];
    const vec3 a = position(indices[3 * t]), b = position(indices[3 * t + 1]),
               c = position(indices[3 * t + 2]);
    sum += cross(b - a, c - a);
  }
  const float len = length(sum);
  const vec3 n = len > 0.0 ? sum / len : vec3(0.0);
  normals[3 * v] = n.x;
  normals[3 * v + 1] = n.y;
  normals[3 * v + 2] = n.z;
}
