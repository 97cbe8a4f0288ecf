// Binary little-endian PLY of one frame: float x y z per vertex, uint32
// triangles. The headless client records with it; it needs no mesh library.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "lungstream/result.h"

namespace lungstream::client {

// Errors (io): the file cannot be written, naming it.
Status write_ply(const std::string& path, std::span<const float> positions_mm,
                 std::span<const std::uint32_t> indices, const std::string& comment);

}  // namespace lungstream::client
