#pragma once
// Figure text: DejaVu Sans through FreeType, the one font of both back ends. The SVG names
// the same family, and text_width_px (figure.h) measures with this font's advances, so
// labels lay out alike in the SVG and the PNG. The font file is found when the project is
// configured (fontconfig, else the Debian path) and compiled in as PRIME_FIGURE_FONT.
//
// Layout is unhinted and unkerned: glyphs advance by their design widths scaled to the
// em size, which is what an SVG viewer does for `font-kerning: none`.
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace prime::render {

// Anti-aliased coverage of one label, 0..255 per pixel, row-major, top row first.
struct TextBitmap {
  int width = 0, height = 0;
  // Pixel of the bitmap holding the label's baseline-left origin (whole pixels: the
  // fraction was applied inside the bitmap).
  int origin_x = 0, origin_y = 0;
  std::vector<std::uint8_t> coverage;
};

class FigureFont {
 public:
  // The process's font, loaded on first use. Throws std::runtime_error naming the file
  // when it cannot be read (the one font was there when the project was configured).
  static const FigureFont& instance();

  explicit FigureFont(const std::string& path);
  ~FigureFont();
  FigureFont(const FigureFont&) = delete;
  FigureFont& operator=(const FigureFont&) = delete;

  const std::string& path() const { return path_; }
  const std::string& family() const { return family_; }

  // Advance width of a UTF-8 string at this em size, in pixels.
  double advance_px(std::string_view utf8, double size_px) const;
  // Ascender and descender (positive, below the baseline) at this em size, in pixels.
  double ascent_px(double size_px) const;
  double descent_px(double size_px) const;

  // The label drawn with its baseline-left origin at (frac_x, frac_y) inside its origin
  // pixel (both in [0, 1)). Safe to call from several threads.
  TextBitmap rasterize(std::string_view utf8, double size_px, double frac_x, double frac_y) const;

 private:
  struct Face;
  std::string path_, family_;
  std::unique_ptr<Face> face_;
  int units_per_em_ = 2048, ascender_ = 0, descender_ = 0;
  std::unordered_map<char32_t, int> advance_units_;  // immutable after construction
  int missing_advance_units_ = 0;                      // the .notdef box
  mutable std::mutex raster_mutex_;                    // FreeType faces are single-threaded
};

// UTF-8 to code points; malformed bytes become U+FFFD one byte at a time.
std::vector<char32_t> decode_utf8(std::string_view utf8);

}  // namespace prime::render
