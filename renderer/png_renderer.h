#pragma once
// Headless raster back end: Mesa's OSMesa (llvmpipe) draws a Figure into a 4x multisampled
// framebuffer, which is resolved, read back and encoded as PNG.
//
// A context costs about 50 ms to create and its first frame about 400 ms of shader JIT,
// so keep one PngRenderer per worker thread and reuse it for every figure. A renderer is
// bound to the thread that uses it: never share one between threads at the same time.
#include "figure.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace prime::render {

struct RgbaImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> pixels;  // row-major, top row first, 4 bytes per pixel

  Rgba at(int x, int y) const {
    const std::uint8_t* p = pixels.data() + (static_cast<std::size_t>(y) * width + x) * 4;
    return {p[0], p[1], p[2], p[3]};
  }
};

// zlib level 1: a dense 1024x1024 figure encodes several times faster than at level 3+
// for files only somewhat larger (see bench/render_bench.cpp).
inline constexpr int kDefaultPngLevel = 1;

// RGBA8 to PNG in memory; level 0..9. Throws std::invalid_argument for bad sizes or
// level, std::runtime_error if libpng fails.
std::vector<std::uint8_t> encode_png(const std::uint8_t* rgba, int width, int height, int level = kDefaultPngLevel);
std::vector<std::uint8_t> encode_png(const RgbaImage& image, int level = kDefaultPngLevel);

class PngRenderer {
 public:
  // Creates the OSMesa context: an OpenGL 4.5 core profile when Mesa offers one, else a
  // compatibility context (3.0 or newer). Throws std::runtime_error when neither works.
  explicit PngRenderer(int samples = 4);
  ~PngRenderer();
  PngRenderer(const PngRenderer&) = delete;
  PngRenderer& operator=(const PngRenderer&) = delete;

  // Validates the figure first (std::invalid_argument).
  RgbaImage render_rgba(const Figure& figure);
  std::vector<std::uint8_t> render_png(const Figure& figure, int level = kDefaultPngLevel);

  // Tiles of equal size in rows of `columns`; cells left over are the first tile's
  // background. Same errors as render_svg_grid.
  RgbaImage render_grid_rgba(const std::vector<Figure>& tiles, int columns);
  std::vector<std::uint8_t> render_grid_png(const std::vector<Figure>& tiles, int columns,
                                            int level = kDefaultPngLevel);

  // "OpenGL 4.5 core, llvmpipe (...), 4x MSAA": what the context turned out to be.
  std::string description() const;
  // Triangles of the last figure drawn.
  std::size_t last_triangle_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace prime::render
