#include "registration_view.h"

#include <algorithm>

namespace lungstream::viewer {

Matrix4 world_from_model(const sdk::RigidTransform& t) {
  Matrix4 m{};
  for (std::size_t r = 0; r < 3; ++r) {
    for (std::size_t c = 0; c < 3; ++c) m[r * 4 + c] = t.scale * t.rotation[r][c];
    m[r * 4 + 3] = t.translation_mm[r];
  }
  m[15] = 1;
  return m;
}

mesh::Bounds world_bounds(const mesh::Bounds& box, const Matrix4& m) {
  mesh::Bounds out;
  for (int corner = 0; corner < 8; ++corner) {
    const double p[3] = {corner & 1 ? box.max[0] : box.min[0], corner & 2 ? box.max[1] : box.min[1],
                         corner & 4 ? box.max[2] : box.min[2]};
    for (std::size_t r = 0; r < 3; ++r) {
      const double w = m[r * 4] * p[0] + m[r * 4 + 1] * p[1] + m[r * 4 + 2] * p[2] + m[r * 4 + 3];
      out.min[r] = corner == 0 ? w : std::min(out.min[r], w);
      out.max[r] = corner == 0 ? w : std::max(out.max[r], w);
    }
  }
  return out;
}

}  // namespace lungstream::viewer
