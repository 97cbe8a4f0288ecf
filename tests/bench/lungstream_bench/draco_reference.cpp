#include "draco_reference.h"

#include <draco/attributes/geometry_attribute.h>
#include <draco/attributes/point_attribute.h>
#include <draco/compression/encode.h>
#include <draco/core/encoder_buffer.h>
#include <draco/mesh/mesh.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

namespace lungstream::bench {

int draco_quantization_bits(std::span<const float> xyz_mm, double step_mm) {
  double lo[3], hi[3];
  std::fill(lo, lo + 3, std::numeric_limits<double>::infinity());
  std::fill(hi, hi + 3, -std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < xyz_mm.size(); ++i) {
    lo[i % 3] = std::min(lo[i % 3], static_cast<double>(xyz_mm[i]));
    hi[i % 3] = std::max(hi[i % 3], static_cast<double>(xyz_mm[i]));
  }
  const double range = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 0.0});
  int bits = 1;
  while (bits < 30 && range / (std::ldexp(1.0, bits) - 1.0) > step_mm) ++bits;
  return bits;
}

Result<std::size_t> draco_mesh_bytes(std::span<const float> xyz_mm,
                                     std::span<const std::uint32_t> indices, int bits) {
  const auto vertex_count = static_cast<std::uint32_t>(xyz_mm.size() / 3);
  draco::Mesh mesh;
  mesh.set_num_points(vertex_count);
  draco::GeometryAttribute position;
  position.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false,
                sizeof(float) * 3, 0);
  const int id = mesh.AddAttribute(position, true, vertex_count);
  draco::PointAttribute* attribute = mesh.attribute(id);
  for (std::uint32_t v = 0; v < vertex_count; ++v)
    attribute->SetAttributeValue(draco::AttributeValueIndex(v), xyz_mm.data() + 3 * std::size_t{v});
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3)
    mesh.AddFace({draco::PointIndex(indices[t]), draco::PointIndex(indices[t + 1]),
                  draco::PointIndex(indices[t + 2])});
  draco::Encoder encoder;
  encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, bits);
  encoder.SetSpeedOptions(3, 3);
  draco::EncoderBuffer buffer;
  const draco::Status status = encoder.EncodeMeshToBuffer(mesh, &buffer);
  if (!status.ok())
    return Error{Error::Code::unsupported, std::string("draco: ") + status.error_msg()};
  return buffer.size();
}

}  // namespace lungstream::bench
