// The round value axis and the horizontal bar chart of chart.hpp, on Image with the bitmap font.
#include "engine/render/chart.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "engine/render/bitmap_font.hpp"
#include "engine/render/image.hpp"

namespace uvdose::render {
namespace {

const Rgb8 kWhite{255, 255, 255}, kBlack{0, 0, 0}, kGrid{225, 225, 225}, kBar{31, 119, 180};
constexpr int kLabelScale = 2, kTitleScale = 3;
constexpr int kBarPitchPx = 22, kBarHeightPx = 16;

}  // namespace

ValueAxis round_axis(double top, int max_ticks, double fallback_top) {
  if (!std::isfinite(top) || top <= 0) top = fallback_top;
  const double raw = top / max_ticks, p = std::pow(10.0, std::floor(std::log10(raw)));
  const double step = raw / p <= 1 ? p : raw / p <= 2 ? 2 * p : raw / p <= 5 ? 5 * p : 10 * p;
  return ValueAxis{std::ceil(top / step - 1e-9) * step, step};
}

std::string tick_label(double v) { return fmt::format("{:g}", std::round(v * 1e6) / 1e6); }

Result<std::string> horizontal_bars_png(const HorizontalBarChart& c) {
  const int label_h = text_height_px(kLabelScale);
  int label_w = 0, note_w = 0;
  double top = 0;
  for (const NamedBar& b : c.bars) {
    label_w = std::max(label_w, text_width_px(b.label, kLabelScale));
    note_w = std::max(note_w, text_width_px(b.annotation, kLabelScale));
    if (std::isfinite(b.value)) top = std::max(top, b.value);
  }
  const int left = 20 + label_w + 14, right = 30 + note_w + 14;
  const int plot_top = 14 + text_height_px(kTitleScale) + 10 + label_h + 24;
  const int plot_h = std::max<int>(1, static_cast<int>(c.bars.size())) * kBarPitchPx;
  const int height = plot_top + plot_h + 20 + label_h + 16 + label_h + 20;
  const int width = std::max({c.width_px, left + right + 300, 40 + text_width_px(c.subtitle, kLabelScale),
                              40 + text_width_px(c.title, kTitleScale)});
  const int plot_w = width - left - right;
  Image img(width, height, kWhite);
  draw_text(img, 20, 14, c.title, kBlack, kTitleScale);
  draw_text(img, 20, 14 + text_height_px(kTitleScale) + 10, c.subtitle, kBlack, kLabelScale);
  const ValueAxis axis = round_axis(top, 8, 1);
  const auto x_px = [&](double v) {
    const double f = std::isfinite(v) ? std::clamp(v / axis.top, 0.0, 1.0) : 0.0;
    return left + static_cast<int>(std::lround(f * plot_w));
  };
  const int plot_bottom = plot_top + plot_h;
  for (double v = 0; v <= axis.top + axis.step / 2; v += axis.step) {
    const int x = x_px(v);
    img.fill_rect(x, plot_top, 1, plot_h, kGrid);
    img.fill_rect(x, plot_bottom, 1, 8, kBlack);
    const std::string s = tick_label(v);
    draw_text(img, x - text_width_px(s, kLabelScale) / 2, plot_bottom + 12, s, kBlack, kLabelScale);
  }
  const std::string& name = c.axis_name;
  draw_text(img, left + plot_w / 2 - text_width_px(name, kLabelScale) / 2, plot_bottom + 20 + label_h + 16, name, kBlack,
            kLabelScale);
  for (std::size_t i = 0; i < c.bars.size(); ++i) {
    const NamedBar& b = c.bars[i];
    const int y = plot_top + static_cast<int>(i) * kBarPitchPx + (kBarPitchPx - kBarHeightPx) / 2;
    draw_text(img, left - 14 - text_width_px(b.label, kLabelScale), y + (kBarHeightPx - label_h) / 2, b.label, kBlack,
              kLabelScale);
    // A dose above zero stays visible past the axis line, so that it is not read as none.
    const int end = std::isfinite(b.value) && b.value > 0 ? std::max(x_px(b.value), left + 4) : left;  // 2 px past the axis line
    img.fill_rect(left, y, std::max(0, end - left), kBarHeightPx, kBar);
    if (!b.annotation.empty())
      draw_text(img, end + 8, y + (kBarHeightPx - label_h) / 2, b.annotation, kBlack, kLabelScale);
  }
  img.fill_rect(left, plot_top, 2, plot_h + 1, kBlack);
  img.fill_rect(left, plot_bottom, plot_w + 1, 2, kBlack);
  return encode_png(img);
}

}  // namespace uvdose::render
