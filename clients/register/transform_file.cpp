#include "transform_file.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

namespace lungstream::register_cli {
namespace {

bool finite_numbers(const nlohmann::json& array, std::size_t size) {
  if (!array.is_array() || array.size() != size) return false;
  for (const auto& v : array)
    if (!v.is_number() || !std::isfinite(v.get<double>())) return false;
  return true;
}

}  // namespace

Result<sdk::RigidTransform> read_transform_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) return io_error(path + ": cannot read");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return parse_error(path + ": not a JSON object");
  const auto rows = j.find("rotation");
  const auto translation = j.find("translation_mm");
  if (rows == j.end() || !rows->is_array() || rows->size() != 3 || translation == j.end() ||
      !finite_numbers(*translation, 3))
    return parse_error(path + ": needs rotation (three rows of three numbers) and translation_mm (three)");
  sdk::RigidTransform t;
  for (std::size_t r = 0; r < 3; ++r) {
    if (!finite_numbers((*rows)[r], 3)) return parse_error(path + ": rotation rows must be three numbers");
    for (std::size_t c = 0; c < 3; ++c) t.rotation[r][c] = (*rows)[r][c].get<double>();
  }
  for (std::size_t a = 0; a < 3; ++a) t.translation_mm[a] = (*translation)[a].get<double>();
  t.scale = j.value("scale", 1.0);
  if (!std::isfinite(t.scale) || t.scale <= 0.0) return parse_error(path + ": scale must be positive");
  // Proper rotation: R R^T = I and det +1, to the digits JSON keeps.
  double off = 0.0;
  for (std::size_t r = 0; r < 3; ++r)
    for (std::size_t c = 0; c < 3; ++c) {
      double dot = 0.0;
      for (std::size_t k = 0; k < 3; ++k) dot += t.rotation[r][k] * t.rotation[c][k];
      off = std::max(off, std::abs(dot - (r == c ? 1.0 : 0.0)));
    }
  const auto& m = t.rotation;
  const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                     m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                     m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  if (off > 1e-6 || det < 0.0) return parse_error(path + ": rotation is not a proper rotation matrix");
  return t;
}

}  // namespace lungstream::register_cli
