#include "vertex_convention.h"

#include <algorithm>
#include <array>

namespace lungstream::sdk {
namespace {

constexpr double kMetresPerMm = 0.001;

// The model's axes in the convention: out = axes * p.
VertexTransform model_axes(VertexConvention c) {
  const auto m = static_cast<float>(kMetresPerMm);
  switch (c) {
    case VertexConvention::openxr: return {{{m, 0, 0}, {0, 0, m}, {0, -m, 0}}, {0, 0, 0}};
    case VertexConvention::unity: return {{{m, 0, 0}, {0, 0, m}, {0, m, 0}}, {0, 0, 0}};
    case VertexConvention::stream_lps_mm: break;
  }
  return {};
}

// The world (mm, right-handed, as the registration gives it) in the
// convention: metres for OpenXR, and Unity's Z flipped.
std::array<double, 3> world_axes(VertexConvention c) {
  switch (c) {
    case VertexConvention::openxr: return {kMetresPerMm, kMetresPerMm, kMetresPerMm};
    case VertexConvention::unity: return {kMetresPerMm, kMetresPerMm, -kMetresPerMm};
    case VertexConvention::stream_lps_mm: break;
  }
  return {1, 1, 1};
}

}  // namespace

VertexTransform output_transform(VertexConvention convention, const RigidTransform* model_to_world) {
  if (!model_to_world) return model_axes(convention);
  const RigidTransform& r = *model_to_world;
  const std::array<double, 3> axis = world_axes(convention);
  VertexTransform t;
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t j = 0; j < 3; ++j) t.m[i][j] = static_cast<float>(axis[i] * r.scale * r.rotation[i][j]);
    t.c[i] = static_cast<float>(axis[i] * r.translation_mm[i]);
  }
  return t;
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
