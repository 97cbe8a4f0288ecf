// PNG files through libpng's simplified API: 8-bit RGBA images and 8-bit
// grey masks, rows top to bottom.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>

#include "lungstream/result.h"

namespace lungstream::viewer {

// Error (io): the file cannot be written (the message names it).
Status write_png_rgba(const std::filesystem::path& path, int width, int height, std::span<const std::uint8_t> rgba);
Status write_png_grey(const std::filesystem::path& path, int width, int height, std::span<const std::uint8_t> grey);

}  // namespace lungstream::viewer
