#pragma once
// A small monospace stroke font for the GL back end: ASCII letters, digits and common
// punctuation drawn as polylines, so labels scale and anti-alias like any other stroke.
// Metrics match figure.h's text metrics: each glyph advances 0.6 em, capitals are 0.6 em
// tall, x-height 0.4 em, descenders 0.2 em. Characters it lacks (anything non-ASCII) show
// as a box, one per code point.
#include "figure.h"

#include <string_view>
#include <vector>

namespace prime::render {

// Strokes of `text` with the left end of its baseline at `origin`, in pixels (y down).
// A stroke of one point is a dot.
std::vector<std::vector<PixelPoint>> text_strokes(std::string_view text, PixelPoint origin, double size_px);

// The pen width that suits the font at this size.
double text_stroke_width_px(double size_px);

// Whether the font has a glyph of its own for this character.
bool has_glyph(char c);

}  // namespace prime::render
