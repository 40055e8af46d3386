// Colour maps for dose pictures: the seed paper's three-band false colour and viridis, the RGB of a
// value on a scale [0, scale_max], per-vertex colours, and the ticks of the legend that explains them.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/result.hpp"

namespace uvdose::render {

using Rgb8 = std::array<std::uint8_t, 3>;

enum class ColourMap {
  paper,    // the seed paper: dose scaled to 0..255, below 100 blue, 100..200 green, above 200 red
  viridis,  // continuous, perceptually uniform (matplotlib's viridis, van der Walt and Smith)
};

Result<ColourMap> parse_colour_map(const std::string& name);  // "paper" or "viridis"
std::string_view to_string(ColourMap map);

// The paper's false colour, made explicit. A value v on a scale [0, scale_max] maps to the level
// round(255 v / scale_max) clamped to [0, 255]; the level picks one of three colours.
inline constexpr Rgb8 kPaperBlue{0, 0, 255};
inline constexpr Rgb8 kPaperGreen{0, 255, 0};
inline constexpr Rgb8 kPaperRed{255, 0, 0};
inline constexpr int kPaperGreenFromLevel = 100;  // levels 0..99 blue
inline constexpr int kPaperRedAboveLevel = 200;   // levels 100..200 green, 201..255 red
// Values that are not finite (no data) are drawn grey in either map.
inline constexpr Rgb8 kNoDataGrey{128, 128, 128};

int paper_level(double value, double scale_max);  // 0..255
Rgb8 paper_colour_of_level(int level);             // level clamped to [0, 255]

// viridis entry i (0..255), the published table rounded to 8 bits.
Rgb8 viridis_entry(int index);

// Colour of `value` on [0, scale_max] (scale_max > 0; values outside clamp to the ends). viridis
// looks the normalised value t up as matplotlib does: entry min(255, floor(256 t)).
Rgb8 colour_of(ColourMap map, double value, double scale_max);

// One colour per vertex value.
std::vector<Rgb8> vertex_colours(std::span<const double> values, ColourMap map, double scale_max);

// A default scale for a set of values: their largest finite value, or 1 when none is positive
// (a night without dose still gets a legend rather than a division by zero).
double default_scale_max(std::span<const double> values);

struct LegendTick {
  double value = 0;   // position on the scale, in the values' unit
  std::string label;  // the number as printed beside the bar
};

// Ticks for the colour bar of [0, scale_max]. paper: the band edges (levels 100 and 200 as values)
// with 0 and the maximum; viridis: round steps (1, 2 or 5 x 10^k) giving at most about `target`
// intervals, plus the maximum when it is not itself a step.
std::vector<LegendTick> legend_ticks(ColourMap map, double scale_max, int target = 5);

// A number as short text for labels: at most about 4 significant digits, no exponent for doses.
std::string format_tick(double value, double step);

}  // namespace uvdose::render
