// A 5x7 bitmap font (digits, Latin letters, a few symbols such as . - / % : ² ° ( )) for titles,
// legends and labels in renders, drawn at an integer scale; UTF-8 in, unknown characters as a box.
#pragma once

#include <string_view>

#include "engine/render/image.hpp"

namespace uvdose::render {

inline constexpr int kGlyphWidthPx = 5;
inline constexpr int kGlyphHeightPx = 7;
inline constexpr int kGlyphAdvancePx = 6;  // glyph plus one column of spacing

bool has_glyph(char32_t code_point);
int text_width_px(std::string_view utf8, int scale);
inline int text_height_px(int scale) { return kGlyphHeightPx * scale; }
// Draws `utf8` with its top-left corner at (x, y); pixels outside the image are clipped.
void draw_text(Image& image, int x, int y, std::string_view utf8, Rgb8 colour, int scale);

}  // namespace uvdose::render
