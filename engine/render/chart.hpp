// Figures of values with labelled axes, shared by every PNG plot of the project: the round value
// axis (the UV report's bars and curves) and a horizontal bar chart of named values (a campaign's
// zone doses), both drawn with the bitmap font so that they read at a glance.
#pragma once

#include <string>
#include <vector>

#include "common/result.hpp"

namespace uvdose::render {

// A value axis from 0 to a round top, with a round step (1, 2 or 5 times a power of ten) giving
// at most `max_ticks` intervals. `top` <= 0 or not finite gives 0..`fallback_top`.
struct ValueAxis {
  double top = 1, step = 1;
};
ValueAxis round_axis(double top, int max_ticks, double fallback_top);

// A tick's text: the shortest decimal of `v` rounded to 1e-6 ("0.05", "120").
std::string tick_label(double v);

struct NamedBar {
  std::string label;       // left of the bar, whole (the chart widens its margin to fit)
  double value = 0;        // in the axis' unit; negative or not finite drawn as 0
  std::string annotation;  // right of the bar's end (a second unit, say); may be empty
};

struct HorizontalBarChart {
  std::string title, subtitle;
  std::string axis_name;  // the value axis' name with its unit, under it ("mean yearly dose, SED")
  std::vector<NamedBar> bars;  // drawn top to bottom in this order
  int width_px = 1200;  // at least: a longer title or subtitle widens the image
};

// PNG bytes: one bar per entry, a value axis from 0 with round ticks and a grid, the axis' name.
// The height follows the number of bars (22 px each).
Result<std::string> horizontal_bars_png(const HorizontalBarChart& chart);

}  // namespace uvdose::render
