#include "text_font.h"

#include <ft2build.h>
#include FT_FREETYPE_H
#include FT_ADVANCES_H

#include <algorithm>
#include <cmath>
#include <stdexcept>

#ifndef PRIME_FIGURE_FONT
#error "PRIME_FIGURE_FONT (the DejaVu Sans file) is set by renderer/CMakeLists.txt"
#endif

namespace prime::render {

struct FigureFont::Face {
  FT_Library library = nullptr;
  FT_Face face = nullptr;
  ~Face() {
    if (face) FT_Done_Face(face);
    if (library) FT_Done_FreeType(library);
  }
};

std::vector<char32_t> decode_utf8(std::string_view s) {
  std::vector<char32_t> out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size();) {
    const auto b = static_cast<unsigned char>(s[i]);
    int extra = b < 0x80 ? 0 : (b >> 5) == 0x6 ? 1 : (b >> 4) == 0xE ? 2 : (b >> 3) == 0x1E ? 3 : -1;
    char32_t cp = extra == 0 ? b : extra == 1 ? (b & 0x1F) : extra == 2 ? (b & 0x0F) : (b & 0x07);
    bool ok = extra >= 0 && i + static_cast<std::size_t>(extra) < s.size() + (extra == 0 ? 1 : 0);
    for (int k = 1; ok && k <= extra; ++k) {
      const auto c = static_cast<unsigned char>(s[i + static_cast<std::size_t>(k)]);
      if ((c & 0xC0) != 0x80) ok = false;
      cp = (cp << 6) | (c & 0x3F);
    }
    if (!ok) {
      out.push_back(0xFFFD);
      ++i;
      continue;
    }
    out.push_back(cp);
    i += static_cast<std::size_t>(extra) + 1;
  }
  return out;
}

const FigureFont& FigureFont::instance() {
  static const FigureFont font(PRIME_FIGURE_FONT);
  return font;
}

FigureFont::FigureFont(const std::string& path) : path_(path), face_(std::make_unique<Face>()) {
  if (FT_Init_FreeType(&face_->library)) throw std::runtime_error("FreeType could not start");
  if (FT_New_Face(face_->library, path.c_str(), 0, &face_->face))
    throw std::runtime_error("figure font " + path + ": FreeType cannot read it (install fonts-dejavu-core)");
  FT_Face f = face_->face;
  if (!FT_IS_SCALABLE(f)) throw std::runtime_error("figure font " + path + ": not a scalable font");
  family_ = f->family_name ? f->family_name : "DejaVu Sans";
  units_per_em_ = f->units_per_EM;
  ascender_ = f->ascender;
  descender_ = -f->descender;
  // Every mapped code point's design advance, read once: measuring text then needs no
  // lock and no FreeType call.
  FT_UInt glyph = 0;
  for (FT_ULong cp = FT_Get_First_Char(f, &glyph); glyph != 0; cp = FT_Get_Next_Char(f, cp, &glyph)) {
    FT_Fixed advance = 0;
    if (FT_Get_Advance(f, glyph, FT_LOAD_NO_SCALE, &advance) == 0)
      advance_units_[static_cast<char32_t>(cp)] = static_cast<int>(advance);
  }
  FT_Fixed notdef = 0;
  FT_Get_Advance(f, 0, FT_LOAD_NO_SCALE, &notdef);
  missing_advance_units_ = static_cast<int>(notdef);
}

FigureFont::~FigureFont() = default;

double FigureFont::advance_px(std::string_view utf8, double size_px) const {
  long units = 0;
  for (char32_t cp : decode_utf8(utf8)) {
    const auto it = advance_units_.find(cp);
    units += it != advance_units_.end() ? it->second : missing_advance_units_;
  }
  return static_cast<double>(units) * size_px / units_per_em_;
}

double FigureFont::ascent_px(double size_px) const { return ascender_ * size_px / units_per_em_; }
double FigureFont::descent_px(double size_px) const { return descender_ * size_px / units_per_em_; }

TextBitmap FigureFont::rasterize(std::string_view utf8, double size_px, double frac_x, double frac_y) const {
  const std::vector<char32_t> text = decode_utf8(utf8);
  TextBitmap out;
  const int pad = 2;  // glyphs overhang their advance box a little (italics, 'f', 'j')
  out.origin_x = pad + static_cast<int>(std::ceil(0.1 * size_px));
  out.origin_y = pad + static_cast<int>(std::ceil(ascent_px(size_px)));
  out.width = out.origin_x + static_cast<int>(std::ceil(advance_px(utf8, size_px) + 0.2 * size_px)) + pad;
  out.height = out.origin_y + static_cast<int>(std::ceil(descent_px(size_px))) + pad;
  out.coverage.assign(static_cast<std::size_t>(out.width) * out.height, 0);

  const std::lock_guard<std::mutex> lock(raster_mutex_);
  FT_Face f = face_->face;
  if (FT_Set_Char_Size(f, 0, static_cast<FT_F26Dot6>(std::lround(size_px * 64.0)), 72, 72)) return out;
  double pen = frac_x;  // pixels right of the origin pixel's left edge
  for (char32_t cp : text) {
    const FT_UInt glyph = FT_Get_Char_Index(f, cp);
    const auto it = advance_units_.find(cp);
    const int advance = glyph && it != advance_units_.end() ? it->second : missing_advance_units_;
    // The glyph's own sub-pixel position, so that placement follows the unhinted layout
    // an SVG viewer computes instead of snapping each glyph to whole pixels.
    const double whole = std::floor(pen);
    FT_Vector delta{static_cast<FT_Pos>(std::lround((pen - whole) * 64.0)),
                    static_cast<FT_Pos>(std::lround(-frac_y * 64.0))};
    FT_Set_Transform(f, nullptr, &delta);
    if (FT_Load_Glyph(f, glyph, FT_LOAD_NO_HINTING | FT_LOAD_RENDER) == 0) {
      const FT_Bitmap& bm = f->glyph->bitmap;
      const int x0 = out.origin_x + static_cast<int>(whole) + f->glyph->bitmap_left;
      const int y0 = out.origin_y - f->glyph->bitmap_top;
      for (unsigned row = 0; row < bm.rows; ++row) {
        const int y = y0 + static_cast<int>(row);
        if (y < 0 || y >= out.height) continue;
        const unsigned char* src = bm.buffer + static_cast<long>(row) * bm.pitch;
        for (unsigned col = 0; col < bm.width; ++col) {
          const int x = x0 + static_cast<int>(col);
          if (x < 0 || x >= out.width) continue;
          std::uint8_t& dst = out.coverage[static_cast<std::size_t>(y) * out.width + x];
          dst = static_cast<std::uint8_t>(std::min(255, dst + src[col]));
        }
      }
    }
    pen += static_cast<double>(advance) * size_px / units_per_em_;
  }
  FT_Set_Transform(f, nullptr, nullptr);
  return out;
}

}  // namespace prime::render
