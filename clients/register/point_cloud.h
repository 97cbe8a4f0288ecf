// Measured point clouds from files: CSV (header x_mm,y_mm,z_mm) or PLY
// (ASCII or binary little endian; the x, y, z of the vertex element).
#pragma once

#include <string>
#include <vector>

#include "lungstream/result.h"

namespace lungstream::register_cli {

constexpr std::size_t kMaxCloudPoints = std::size_t{1} << 24;

// 3 doubles per point, millimetres. The content decides the format ("ply" as
// its first line), not the name. Errors: io when the file cannot be read;
// parse for a malformed header, a count past kMaxCloudPoints or past the bytes
// the file holds, a missing x, y or z, a list property in the vertex element,
// a number that does not parse or is not finite. Safe on untrusted files.
Result<std::vector<double>> read_point_cloud(const std::string& path);

}  // namespace lungstream::register_cli
