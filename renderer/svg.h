#pragma once
// SVG back end: one element per primitive, each layer a <g data-layer="...">, pixel
// coordinates (the mapping of figure.h) rounded to 0.1 px.
#include "figure.h"

#include <string>
#include <vector>

namespace prime::render {

// Validates first (std::invalid_argument on bad input).
std::string render_svg(const Figure& figure);

// Tiles of equal size in rows of `columns`, left to right, top to bottom; each tile is a
// nested <svg data-tile="i">. Throws std::invalid_argument for no tiles, tiles of
// different sizes, or a whole image above kMaxFigureSidePx on a side.
std::string render_svg_grid(const std::vector<Figure>& tiles, int columns);

}  // namespace prime::render
