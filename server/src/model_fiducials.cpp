#include "model_fiducials.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "lungstream/mesh/landmarks.h"
#include "lungstream/sdk/registration.h"

namespace lungstream::server {
namespace {

v1::Fiducial wire_fiducial(const std::string& name, const std::array<double, 3>& p) {
  v1::Fiducial f;
  f.set_name(name);
  f.set_x_mm(p[0]);
  f.set_y_mm(p[1]);
  f.set_z_mm(p[2]);
  return f;
}

std::vector<v1::Fiducial> landmarks_of(const mesh::Mesh& m) {
  std::vector<v1::Fiducial> out;
  for (const mesh::Landmark& l : mesh::lung_landmarks(m.positions)) out.push_back(wire_fiducial(l.name, l.position_mm));
  if (m.vertex_count() > 0) {
    std::array<double, 3> sum{0, 0, 0};
    for (std::size_t i = 0; i < m.positions.size(); ++i) sum[i % 3] += static_cast<double>(m.positions[i]);
    const auto n = static_cast<double>(m.vertex_count());
    out.push_back(wire_fiducial("centroid", {sum[0] / n, sum[1] / n, sum[2] / n}));
  }
  return out;
}

double distance_from_box(const mesh::Bounds& box, const std::array<double, 3>& p) {
  double squared = 0.0;
  for (std::size_t a = 0; a < 3; ++a) {
    const double outside = std::max({box.min[a] - p[a], 0.0, p[a] - box.max[a]});
    squared += outside * outside;
  }
  return std::sqrt(squared);
}

}  // namespace

Result<std::vector<v1::Fiducial>> model_fiducials(const std::string& csv, const mesh::Mesh& mesh) {
  if (csv.empty()) return landmarks_of(mesh);
  const auto table = sdk::read_fiducials_csv(csv);
  if (!table)
    return Error{table.error().code == sdk::ErrorCode::io ? Error::Code::io : Error::Code::invalid_argument,
                 "--fiducials " + table.error().message};
  if (table->fiducials.size() < 3)
    return invalid_argument(fmt::format("--fiducials {}: {} fiducials, registration needs at least 3", csv,
                                        table->fiducials.size()));
  const mesh::Bounds box = mesh::bounds(mesh.positions);
  std::vector<v1::Fiducial> out;
  for (const sdk::Fiducial& f : table->fiducials) {
    const double distance = distance_from_box(box, f.position_mm);
    if (distance > kMaxFiducialDistanceMm)
      return invalid_argument(fmt::format(
          "--fiducials {}: '{}' is {:.0f} mm outside the mesh's bounding box (at most {:.0f}): another "
          "frame or unit?",
          csv, f.name, distance, kMaxFiducialDistanceMm));
    out.push_back(wire_fiducial(f.name, f.position_mm));
  }
  return out;
}

}  // namespace lungstream::server
