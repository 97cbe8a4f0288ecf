#include "png_writer.h"

#include <png.h>

#include <string>

namespace lungstream::viewer {
namespace {

Status write_png(const std::filesystem::path& path, int width, int height, std::span<const std::uint8_t> pixels,
                 png_uint_32 format) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = png_uint_32(width);
  image.height = png_uint_32(height);
  image.format = format;
  if (pixels.size() != PNG_IMAGE_SIZE(image)) return invalid_argument(path.string() + ": wrong number of pixels");
  if (!png_image_write_to_file(&image, path.c_str(), 0, pixels.data(), 0, nullptr))
    return io_error(path.string() + ": cannot write the PNG (" + image.message + ")");
  return Ok{};
}

}  // namespace

Status write_png_rgba(const std::filesystem::path& path, int width, int height, std::span<const std::uint8_t> rgba) {
  return write_png(path, width, height, rgba, PNG_FORMAT_RGBA);
}

Status write_png_grey(const std::filesystem::path& path, int width, int height, std::span<const std::uint8_t> grey) {
  return write_png(path, width, height, grey, PNG_FORMAT_GRAY);
}

}  // namespace lungstream::viewer
