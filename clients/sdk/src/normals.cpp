#include "normals.h"

#include <algorithm>
#include <cmath>
#include <thread>

namespace lungstream::sdk {
namespace {

// Runs body(begin, end) over [0, n) in a few threads when n is large.
template <class Body>
void split(std::size_t n, bool threaded, Body&& body) {
  const std::size_t parts =
      threaded ? std::clamp<std::size_t>(std::thread::hardware_concurrency(), 1, 8) : 1;
  if (parts == 1) return body(std::size_t{0}, n);
  std::vector<std::thread> threads;
  const std::size_t chunk = (n + parts - 1) / parts;
  for (std::size_t p = 1; p < parts; ++p)
    threads.emplace_back([&, p] { body(std::min(n, p * chunk), std::min(n, (p + 1) * chunk)); });
  body(0, std::min(n, chunk));
  for (std::thread& t : threads) t.join();
}

}  // namespace

VertexNormals::VertexNormals(const std::vector<std::uint32_t>& indices, std::size_t vertices)
    : indices_(indices), vertex_count_(vertices), first_face_(vertices + 1, 0) {
  const std::size_t triangles = indices.size() / 3;
  for (std::size_t k = 0; k < 3 * triangles; ++k) ++first_face_[indices[k] + 1];
  for (std::size_t v = 0; v < vertices; ++v) first_face_[v + 1] += first_face_[v];
  faces_.resize(3 * triangles);
  std::vector<std::uint32_t> fill(first_face_.begin(), first_face_.end() - 1);
  for (std::size_t k = 0; k < 3 * triangles; ++k)
    faces_[fill[indices[k]]++] = static_cast<std::uint32_t>(k / 3);
}

void VertexNormals::compute(const float* positions, bool reversed, float* out, std::vector<float>& scratch) const {
  const bool threaded = vertex_count_ >= kThreadedFrom;
  scratch.resize(indices_.size() / 3 * 3);
  float* face_normal = scratch.data();
  split(indices_.size() / 3, threaded,
        [&](std::size_t b, std::size_t e) { face_normals(positions, reversed, b, e, face_normal); });
  split(vertex_count_, threaded, [&](std::size_t b, std::size_t e) { vertex_normals(b, e, face_normal, out); });
}

void VertexNormals::face_normals(const float* p, bool reversed, std::size_t begin, std::size_t end,
                                 float* n) const {
  const std::uint32_t* idx = indices_.data();
  for (std::size_t f = begin; f < end; ++f) {
    const float* a = p + 3 * std::size_t{idx[3 * f]};
    const float* b = p + 3 * std::size_t{idx[3 * f + (reversed ? 2 : 1)]};
    const float* c = p + 3 * std::size_t{idx[3 * f + (reversed ? 1 : 2)]};
    const float ux = b[0] - a[0], uy = b[1] - a[1], uz = b[2] - a[2];
    const float vx = c[0] - a[0], vy = c[1] - a[1], vz = c[2] - a[2];
    n[3 * f + 0] = uy * vz - uz * vy;
    n[3 * f + 1] = uz * vx - ux * vz;
    n[3 * f + 2] = ux * vy - uy * vx;
  }
}

void VertexNormals::vertex_normals(std::size_t begin, std::size_t end, const float* n, float* out) const {
  for (std::size_t v = begin; v < end; ++v) {
    float x = 0, y = 0, z = 0;
    for (std::uint32_t k = first_face_[v]; k < first_face_[v + 1]; ++k) {
      const float* f = n + 3 * std::size_t{faces_[k]};
      x += f[0];
      y += f[1];
      z += f[2];
    }
    const float length = std::sqrt(x * x + y * y + z * z);
    const float inverse = length > 0 ? 1.0f / length : 0.0f;
    out[3 * v + 0] = x * inverse;
    out[3 * v + 1] = y * inverse;
    out[3 * v + 2] = z * inverse;
  }
}

}  // namespace lungstream::sdk
