#include "vertex_convention.h"

#include <algorithm>

namespace lungstream::sdk {
namespace {

constexpr float kMetresPerMm = 0.001f;

// Where each output component comes from and its scale: out[k] = scale[k] *
// in[source[k]]. OpenXR is a rotation of LPS (det +1), Unity a mirror (det -1).
struct AxisMap {
  int source[3];
  float scale[3];
};

constexpr AxisMap axis_map(VertexConvention c) {
  switch (c) {
    case VertexConvention::openxr: return {{0, 2, 1}, {kMetresPerMm, kMetresPerMm, -kMetresPerMm}};
    case VertexConvention::unity: return {{0, 2, 1}, {kMetresPerMm, kMetresPerMm, kMetresPerMm}};
    case VertexConvention::stream_lps_mm: break;
  }
  return {{0, 1, 2}, {1.0f, 1.0f, 1.0f}};
}

// One loop per case with constants the compiler sees, so each vectorizes.
template <int X, int Y, int Z>
void blend(const float* __restrict a, const float* __restrict b, float t, std::size_t n,
           const AxisMap& m, float* __restrict out) {
  const float sx = m.scale[0], sy = m.scale[1], sz = m.scale[2];
  if (!b) {
    for (std::size_t i = 0; i < n; ++i) {
      out[3 * i + 0] = sx * a[3 * i + X];
      out[3 * i + 1] = sy * a[3 * i + Y];
      out[3 * i + 2] = sz * a[3 * i + Z];
    }
    return;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const float x = a[3 * i + X] + t * (b[3 * i + X] - a[3 * i + X]);
    const float y = a[3 * i + Y] + t * (b[3 * i + Y] - a[3 * i + Y]);
    const float z = a[3 * i + Z] + t * (b[3 * i + Z] - a[3 * i + Z]);
    out[3 * i + 0] = sx * x;
    out[3 * i + 1] = sy * y;
    out[3 * i + 2] = sz * z;
  }
}

}  // namespace

void write_vertices(const float* a, const float* b, float t, std::size_t vertices,
                    VertexConvention convention, float* out) {
  const AxisMap m = axis_map(convention);
  if (m.source[1] == 2) {
    blend<0, 2, 1>(a, b, t, vertices, m, out);
  } else {
    blend<0, 1, 2>(a, b, t, vertices, m, out);
  }
}

Result<std::size_t> triangle_indices(const StreamDescription& stream, VertexConvention convention,
                                     std::uint32_t* out, std::size_t capacity) {
  const std::vector<std::uint32_t>& in = stream.indices;
  if (!out || capacity < in.size())
    return Error{ErrorCode::invalid_argument, "triangle_indices: the buffer holds " +
                                                  std::to_string(out ? capacity : 0) + " indices, the stream has " +
                                                  std::to_string(in.size())};
  std::copy(in.begin(), in.end(), out);
  if (reverses_winding(convention))
    for (std::size_t k = 0; k + 2 < in.size(); k += 3) std::swap(out[k + 1], out[k + 2]);
  return in.size();
}

}  // namespace lungstream::sdk
