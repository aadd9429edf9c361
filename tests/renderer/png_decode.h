#pragma once
// Decodes the renderer's PNGs back to RGBA for pixel checks, and measures memory.
#include "renderer/png_renderer.h"

#include <png.h>

#include <cstdint>
#include <fstream>
#include <stdexcept>
#include <string>
#include <unistd.h>
#include <vector>

namespace prime::testing {

inline render::RgbaImage decode_png(const std::vector<std::uint8_t>& bytes) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&image, bytes.data(), bytes.size()))
    throw std::runtime_error(std::string("not a PNG: ") + image.message);
  image.format = PNG_FORMAT_RGBA;
  render::RgbaImage out;
  out.width = static_cast<int>(image.width);
  out.height = static_cast<int>(image.height);
  out.pixels.resize(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, out.pixels.data(), 0, nullptr))
    throw std::runtime_error(std::string("PNG decode failed: ") + image.message);
  return out;
}

// Resident set size in bytes, from /proc/self/statm.
inline std::size_t resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  std::size_t pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
}

inline bool is_green(render::Rgba c) { return c.g > 120 && c.r < 90 && c.b < 90; }
inline bool is_white(render::Rgba c) { return c.r > 250 && c.g > 250 && c.b > 250; }

}  // namespace prime::testing
