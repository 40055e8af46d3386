// The paper's false colour and viridis: value -> RGB, per-vertex colours and legend ticks (see colormap.hpp).
#include "engine/render/colormap.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "engine/render/viridis_table.hpp"

namespace uvdose::render {

Result<ColourMap> parse_colour_map(const std::string& name) {
  if (name == "paper") return ColourMap::paper;
  if (name == "viridis") return ColourMap::viridis;
  return make_error("unknown colour map '" + name + "' (paper or viridis)");
}

std::string_view to_string(ColourMap map) { return map == ColourMap::paper ? "paper" : "viridis"; }

int paper_level(double value, double scale_max) {
  if (!(scale_max > 0) || !(value > 0)) return 0;  // also NaN and negative values
  const double level = std::round(255.0 * value / scale_max);
  return int(std::clamp(level, 0.0, 255.0));
}

Rgb8 paper_colour_of_level(int level) {
  level = std::clamp(level, 0, 255);
  if (level < kPaperGreenFromLevel) return kPaperBlue;
  if (level <= kPaperRedAboveLevel) return kPaperGreen;
  return kPaperRed;
}

Rgb8 viridis_entry(int index) {
  const auto& c = detail::kViridisRgb[std::size_t(std::clamp(index, 0, 255))];
  auto byte = [](float f) { return std::uint8_t(std::lround(std::clamp(f, 0.0f, 1.0f) * 255.0f)); };
  return {byte(c[0]), byte(c[1]), byte(c[2])};
}

Rgb8 colour_of(ColourMap map, double value, double scale_max) {
  if (!std::isfinite(value)) return kNoDataGrey;
  if (map == ColourMap::paper) return paper_colour_of_level(paper_level(value, scale_max));
  const double t = scale_max > 0 ? std::clamp(value / scale_max, 0.0, 1.0) : 0.0;
  // matplotlib's ListedColormap: floor(N t) with t = 1 folded into the last entry.
  return viridis_entry(std::min(255, int(std::floor(256.0 * t))));
}

std::vector<Rgb8> vertex_colours(std::span<const double> values, ColourMap map, double scale_max) {
  std::vector<Rgb8> out;
  out.reserve(values.size());
  for (double v : values) out.push_back(colour_of(map, v, scale_max));
  return out;
}

double default_scale_max(std::span<const double> values) {
  double m = 0;
  for (double v : values)
    if (std::isfinite(v)) m = std::max(m, v);
  return m > 0 ? m : 1.0;
}

std::string format_tick(double value, double step) {
  int decimals = 0;
  if (step > 0 && step < 1) decimals = std::min(4, int(std::ceil(-std::log10(step) - 1e-9)));
  if (std::abs(value) < 1e-12 * std::max(1.0, std::abs(step))) value = 0;  // no "-0"
  return fmt::format("{:.{}f}", value, decimals);
}

std::vector<LegendTick> legend_ticks(ColourMap map, double scale_max, int target) {
  std::vector<LegendTick> ticks;
  if (!(scale_max > 0) || !std::isfinite(scale_max)) return ticks;
  if (map == ColourMap::paper) {
    // The band edges are what the paper's picture means: where blue turns green and green red.
    const double step = scale_max / 25;  // label precision: about 1/25 of the scale
    for (int level : {0, kPaperGreenFromLevel, kPaperRedAboveLevel, 255}) {
      const double v = scale_max * level / 255.0;
      ticks.push_back({v, format_tick(v, step)});
    }
    return ticks;
  }
  target = std::max(1, target);
  const double raw = scale_max / target;
  const double decade = std::pow(10.0, std::floor(std::log10(raw)));
  double step = decade;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * decade >= raw * (1 - 1e-9)) {
      step = m * decade;
      break;
    }
  for (int k = 0;; ++k) {
    const double v = k * step;
    if (v > scale_max * (1 + 1e-9)) break;
    ticks.push_back({v, format_tick(v, step)});
  }
  // The top of the bar is labelled too unless a round tick sits close to it already.
  if (scale_max - ticks.back().value > 0.25 * step) ticks.push_back({scale_max, format_tick(scale_max, step / 10)});
  return ticks;
}

}  // namespace uvdose::render
