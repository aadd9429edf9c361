#include "stroke_font.h"

#include <algorithm>

namespace prime::render {

namespace {

// Glyphs on a grid of 5 x 9 points: x 0..4, y 0..8 with the baseline at 2, the x-height
// at 6 and capitals reaching 8. Each point is two digits "xy"; points are separated by
// spaces and strokes by '|'. Indexed by character - 32; empty: no glyph.
constexpr const char* kGlyphs[95] = {
    "",                                             // space
    "28 24|22",                                     // !
    "18 16|38 36",                                  // "
    "13 17|33 37|04 44|06 46",                      // #
    "47 38 18 07 06 15 35 44 43 32 12 03|29 21",    // $
    "08 18 17 07 08|33 43 42 32 33|02 48",          // %
    "42 07 18 28 37 36 03 12 22 44",                // &
    "28 26",                                        // '
    "38 27 23 32",                                  // (
    "18 27 23 12",                                  // )
    "13 37|17 33|05 45",                            // *
    "05 45|27 23",                                  // +
    "22 11",                                        // ,
    "15 35",                                        // -
    "22",                                           // .
    "02 48",                                        // /
    "12 32 43 47 38 18 07 03 12",                   // 0
    "17 28 22|12 32",                               // 1
    "07 18 38 47 46 02 42",                         // 2
    "07 18 38 47 46 35 15|35 44 43 32 12 03",       // 3
    "32 38 04 44",                                  // 4
    "48 08 05 35 44 43 32 12 03",                   // 5
    "47 38 18 07 03 12 32 43 44 35 15 04",          // 6
    "08 48 47 22",                                  // 7
    "18 38 47 46 35 15 04 03 12 32 43 44 35|15 06 07 18",  // 8
    "45 35 15 06 07 18 38 47 43 32 12 03",          // 9
    "25|22",                                        // :
    "25|22 11",                                     // ;
    "46 04 42",                                     // <
    "04 44|06 46",                                  // =
    "06 44 02",                                     // >
    "07 18 38 47 46 35 25 24|22",                   // ?
    "34 25 15 04 03 12 32 43 47 38 18 07 04",       // @ (a plain ring)
    "02 07 18 38 47 42|05 45",                      // A
    "02 08 38 47 46 35 05|35 44 43 32 02",          // B
    "47 38 18 07 03 12 32 43",                      // C
    "02 08 38 47 43 32 02",                         // D
    "42 02 08 48|05 35",                            // E
    "02 08 48|05 35",                               // F
    "47 38 18 07 03 12 32 43 45 25",                // G
    "02 08|42 48|05 45",                            // H
    "12 32|22 28|18 38",                            // I
    "48 43 32 12 03 04",                            // J
    "02 08|48 04|15 42",                            // K
    "08 02 42",                                     // L
    "02 08 25 48 42",                               // M
    "02 08 42 48",                                  // N
    "12 32 43 47 38 18 07 03 12",                   // O
    "02 08 38 47 46 35 05",                         // P
    "12 32 43 47 38 18 07 03 12|33 41",             // Q
    "02 08 38 47 46 35 05|25 42",                   // R
    "47 38 18 07 06 15 35 44 43 32 12 03",          // S
    "08 48|28 22",                                  // T
    "08 03 12 32 43 48",                            // U
    "08 22 48",                                     // V
    "08 12 25 32 48",                               // W
    "08 42|02 48",                                  // X
    "08 25 48|25 22",                               // Y
    "08 48 02 42",                                  // Z
    "38 28 22 32",                                  // [
    "08 42",                                        // backslash
    "18 28 22 12",                                  // ]
    "16 28 36",                                     // ^
    "01 41",                                        // _
    "18 27",                                        // `
    "16 36 45 42|44 14 03 12 32 43",                // a
    "08 02|05 16 36 45 43 32 12 03",                // b
    "45 36 16 05 03 12 32 43",                      // c
    "48 42|45 36 16 05 03 12 32 43",                // d
    "04 44 45 36 16 05 03 12 42",                   // e
    "22 27 38 47|16 36",                            // f
    "46 41 30 10 01|45 36 16 05 04 13 33 44",       // g
    "08 02|05 16 36 45 42",                         // h
    "26 22|28",                                     // i
    "36 31 20 10|38",                               // j
    "08 02|46 03|14 42",                            // k
    "18 28 23 32 42",                               // l
    "02 06|05 16 25 22|25 36 45 42",                // m
    "02 06|05 16 36 45 42",                         // n
    "16 36 45 43 32 12 03 05 16",                   // o
    "06 00|05 16 36 45 43 32 12 03",                // p
    "46 40|45 36 16 05 03 12 32 43",                // q
    "02 06|05 16 36 45",                            // r
    "45 36 16 05 14 34 43 32 12 03",                // s
    "18 13 22 32 43|06 36",                         // t
    "06 03 12 32 43|46 42",                         // u
    "06 22 46",                                     // v
    "06 12 24 32 46",                               // w
    "06 42|02 46",                                  // x
    "06 23|46 10",                                  // y
    "06 46 02 42",                                  // z
    "38 28 26 15 24 22 32",                         // {
    "29 21",                                        // |
    "18 28 26 35 24 22 12",                         // }
    "05 16 25 34 45",                               // ~
};

constexpr const char* kMissingGlyph = "02 42 48 08 02";

}  // namespace

bool has_glyph(char c) {
  return c == ' ' || (c > 32 && c < 127 && kGlyphs[c - 32][0] != '\0');
}

double text_stroke_width_px(double size_px) { return std::max(1.0, 0.1 * size_px); }

std::vector<std::vector<PixelPoint>> text_strokes(std::string_view text, PixelPoint origin, double size_px) {
  std::vector<std::vector<PixelPoint>> strokes;
  const double unit = size_px / 10.0;  // grid step: the advance is 6 units
  double pen_x = origin.x;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if ((c & 0xC0) == 0x80) continue;  // UTF-8 continuation: the lead byte drew the box
    const char* glyph = c >= 32 && c < 127 ? kGlyphs[c - 32] : kMissingGlyph;
    if (c != ' ' && glyph[0] == '\0') glyph = kMissingGlyph;
    std::vector<PixelPoint> stroke;
    for (const char* p = glyph; *p;) {
      if (*p == '|') {
        strokes.push_back(std::move(stroke));
        stroke.clear();
        ++p;
      } else if (*p == ' ') {
        ++p;
      } else {
        const double gx = p[0] - '0', gy = p[1] - '0';
        stroke.push_back({pen_x + (gx + 1.0) * unit, origin.y - (gy - 2.0) * unit});
        p += 2;
      }
    }
    if (!stroke.empty()) strokes.push_back(std::move(stroke));
    pen_x += 6.0 * unit;
  }
  return strokes;
}

}  // namespace prime::render
