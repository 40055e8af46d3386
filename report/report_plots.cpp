// Drawing of the report's figures (report_plots.hpp) on render::Image with the bitmap font.
#include "report/report_plots.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "engine/render/bitmap_font.hpp"
#include "engine/render/image.hpp"
#include "report/report_text.hpp"

namespace uvdose::report {
namespace {

using render::Rgb8;
const Rgb8 kWhite{255, 255, 255}, kBlack{0, 0, 0}, kGrid{225, 225, 225}, kNoData{200, 200, 200};
const Rgb8 kDoseBar{31, 119, 180}, kPartialBar{158, 198, 230}, kUviMark{214, 39, 40};
const Rgb8 kNow{44, 160, 44};  // the present minute of a day in progress
constexpr int kLabelScale = 2, kTitleScale = 3;

constexpr int plot_w = kPlotWidthPx - kPlotLeftPx - kPlotRightPx;
constexpr int plot_h = kPlotHeightPx - kPlotTopPx - kPlotBottomPx;
constexpr int plot_bottom = kPlotTopPx + plot_h;

int y_px(double v, const ValueAxis& a) {
  const double f = std::clamp(v / a.top, 0.0, 1.0);
  return plot_bottom - static_cast<int>(std::lround(f * plot_h));
}

void text_centred(render::Image& img, int cx, int y, const std::string& s, int scale) {
  render::draw_text(img, cx - render::text_width_px(s, scale) / 2, y, s, kBlack, scale);
}

using render::tick_label;

// The frame: title, grid and ticks of the left axis (and of the right one when given), the axes'
// names at their tops and the x axis name below.
void draw_frame(render::Image& img, const std::string& title, const std::string& subtitle, const ValueAxis& left,
                const std::string& left_name, const ValueAxis* right, const std::string& right_name, const std::string& x_name) {
  render::draw_text(img, kPlotLeftPx, 14, title, kBlack, kTitleScale);
  render::draw_text(img, kPlotLeftPx, 14 + render::text_height_px(kTitleScale) + 10, subtitle, kBlack, kLabelScale);
  const int label_h = render::text_height_px(kLabelScale);
  for (double v = 0; v <= left.top + left.step / 2; v += left.step) {
    const int y = y_px(v, left);
    img.fill_rect(kPlotLeftPx, y, plot_w, 1, kGrid);
    img.fill_rect(kPlotLeftPx - 8, y, 8, 1, kBlack);
    const std::string s = tick_label(v);
    render::draw_text(img, kPlotLeftPx - 12 - render::text_width_px(s, kLabelScale), y - label_h / 2, s, kBlack, kLabelScale);
  }
  render::draw_text(img, kPlotLeftPx - render::text_width_px(left_name, kLabelScale) / 2, kPlotTopPx - label_h - 12, left_name,
                    kBlack, kLabelScale);
  img.fill_rect(kPlotLeftPx, kPlotTopPx, 2, plot_h + 1, kBlack);
  img.fill_rect(kPlotLeftPx, plot_bottom, plot_w + 1, 2, kBlack);
  if (right) {
    const int x_axis = kPlotLeftPx + plot_w;
    img.fill_rect(x_axis, kPlotTopPx, 2, plot_h + 1, kUviMark);
    for (double v = 0; v <= right->top + right->step / 2; v += right->step) {
      const int y = y_px(v, *right);
      img.fill_rect(x_axis, y, 8, 1, kUviMark);
      render::draw_text(img, x_axis + 12, y - label_h / 2, tick_label(v), kUviMark, kLabelScale);
    }
    render::draw_text(img, x_axis - render::text_width_px(right_name, kLabelScale) / 2, kPlotTopPx - label_h - 12, right_name,
                      kUviMark, kLabelScale);
  }
  text_centred(img, kPlotLeftPx + plot_w / 2, kPlotHeightPx - label_h - 14, x_name, kLabelScale);
}

// A legend entry at (x, y): a swatch and its words; returns the x after it.
int legend(render::Image& img, int x, int y, Rgb8 colour, const std::string& words) {
  img.fill_rect(x, y, 22, render::text_height_px(kLabelScale), colour);
  render::draw_text(img, x + 30, y, words, kBlack, kLabelScale);
  return x + 30 + render::text_width_px(words, kLabelScale) + 30;
}

void thick_line(render::Image& img, int x0, int y0, int x1, int y1, Rgb8 c) {
  const int n = std::max(std::abs(x1 - x0), std::abs(y1 - y0));
  for (int k = 0; k <= n; ++k) {
    const double f = n == 0 ? 0 : double(k) / n;
    img.fill_rect(static_cast<int>(std::lround(x0 + f * (x1 - x0))) - 1, static_cast<int>(std::lround(y0 + f * (y1 - y0))) - 1, 3, 3, c);
  }
}

std::string subtitle_of(const ReportContext& c) {
  return (c.station.empty() ? std::string() : c.station + ", ") + "days in " + c.zone->name();
}

// Bars for a run of periods (days of a month, months of a year): slot i of `n` slots.
struct Slots {
  int n;
  int left(int i) const { return kPlotLeftPx + 2 + static_cast<int>(std::lround(i * double(plot_w - 2) / n)); }
  int width() const { return std::max(1, static_cast<int>(std::lround(double(plot_w - 2) / n * 0.7))); }
  int centre(int i) const { return left(i) + static_cast<int>(std::lround(double(plot_w - 2) / n / 2)); }
};

}  // namespace

Result<std::string> month_png(const MonthReport& m, const ReportContext& c) {
  render::Image img(kPlotWidthPx, kPlotHeightPx, kWhite);
  double top_sed = 0, top_uvi = 0;
  for (const DayReport& d : m.days) {
    top_sed = std::max(top_sed, d.dose_sed());
    if (d.peak_uvi) top_uvi = std::max(top_uvi, *d.peak_uvi);
  }
  const ValueAxis dose_axis = round_axis(top_sed, 6, 10), uvi_axis = round_axis(top_uvi, 6, 10);
  const Slots slots{static_cast<int>(m.days.size())};
  // No-data bands first, under the grid's ink.
  for (int i = 0; i < slots.n; ++i)
    if (!m.days[i].has_data()) img.fill_rect(slots.left(i), kPlotTopPx, slots.width(), plot_h, kNoData);
  draw_frame(img, "Daily UV dose and peak UV index, " + month_label(m.month), subtitle_of(c), dose_axis, "SED", &uvi_axis, "UVI",
             "day of month (station local time)");
  for (int i = 0; i < slots.n; ++i) {
    const DayReport& d = m.days[i];
    const int x = slots.left(i);
    if ((i + 1) % (slots.n > 16 ? 2 : 1) == 1 || slots.n <= 16) {
      img.fill_rect(slots.centre(i), plot_bottom + 2, 1, 8, kBlack);
      text_centred(img, slots.centre(i), plot_bottom + 16, std::to_string(i + 1), kLabelScale);
    }
    if (!d.has_data()) continue;
    // At least 3 px: a day of stored night minutes (0 SED) must not look like a day without data.
    const int y = std::min(y_px(d.dose_sed(), dose_axis), plot_bottom - 3);
    img.fill_rect(x, y, slots.width(), plot_bottom - y, d.complete() ? kDoseBar : kPartialBar);
  }
  // Peak UVI as diamonds joined by a line, over the bars.
  std::optional<std::pair<int, int>> last;
  for (int i = 0; i < slots.n; ++i) {
    const DayReport& d = m.days[i];
    if (!d.peak_uvi) {
      last.reset();  // a day without data breaks the line
      continue;
    }
    const int x = slots.centre(i), y = y_px(*d.peak_uvi, uvi_axis);
    if (last) thick_line(img, last->first, last->second, x, y, kUviMark);
    for (int k = -5; k <= 5; ++k) img.fill_rect(x - (5 - std::abs(k)), y + k, 2 * (5 - std::abs(k)) + 1, 1, kUviMark);
    last = std::pair{x, y};
  }
  int lx = kPlotLeftPx;
  const int ly = kPlotHeightPx - 2 * render::text_height_px(kLabelScale) - 40;
  lx = legend(img, lx, ly, kDoseBar, "dose, SED");
  lx = legend(img, lx, ly, kPartialBar, "day with missing minutes");
  lx = legend(img, lx, ly, kUviMark, "peak UVI");
  legend(img, lx, ly, kNoData, "no data");
  return render::encode_png(img);
}

Result<std::string> year_png(const YearReport& y, const ReportContext& c) {
  render::Image img(kPlotWidthPx, kPlotHeightPx, kWhite);
  double top_sed = 0;
  for (const MonthReport& m : y.months) top_sed = std::max(top_sed, m.totals.dose_sed());
  const ValueAxis dose_axis = round_axis(top_sed, 6, 100);
  const Slots slots{static_cast<int>(y.months.size())};
  for (int i = 0; i < slots.n; ++i)
    if (y.months[i].totals.days_with_data == 0) img.fill_rect(slots.left(i), kPlotTopPx, slots.width(), plot_h, kNoData);
  draw_frame(img, "Monthly UV dose, " + year_label(y.year), subtitle_of(c), dose_axis, "SED", nullptr, "",
             "month (station local time)");
  static constexpr const char* kShort[] = {"Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec"};
  for (int i = 0; i < slots.n; ++i) {
    const Totals& t = y.months[i].totals;
    img.fill_rect(slots.centre(i), plot_bottom + 2, 1, 8, kBlack);
    text_centred(img, slots.centre(i), plot_bottom + 16, kShort[i % 12], kLabelScale);
    if (t.days_with_data == 0) continue;
    const int top = std::min(y_px(t.dose_sed(), dose_axis), plot_bottom - 3);  // 0 SED stays visible
    img.fill_rect(slots.left(i), top, slots.width(), plot_bottom - top, t.complete_days == t.days ? kDoseBar : kPartialBar);
  }
  int lx = kPlotLeftPx;
  const int ly = kPlotHeightPx - 2 * render::text_height_px(kLabelScale) - 40;
  lx = legend(img, lx, ly, kDoseBar, "monthly dose, SED");
  lx = legend(img, lx, ly, kPartialBar, "month with missing minutes");
  legend(img, lx, ly, kNoData, "no data");
  return render::encode_png(img);
}

Result<std::string> day_png(const std::vector<CurvePoint>& curve, date::year_month_day day, const ReportContext& c,
                            std::optional<int> minutes_so_far) {
  render::Image img(kPlotWidthPx, kPlotHeightPx, kWhite);
  double top_uvi = 0;
  for (const CurvePoint& p : curve)
    if (p.uvi) top_uvi = std::max(top_uvi, *p.uvi);
  const ValueAxis axis = round_axis(top_uvi, 6, 10);
  const int n = std::max<int>(1, static_cast<int>(curve.size()));
  auto x_px = [&](double minute) { return kPlotLeftPx + 2 + static_cast<int>(std::lround(minute * (plot_w - 2) / n)); };
  // Missing minutes as grey bands (runs drawn as one rectangle); in a day in progress only those
  // that have been: the rest of the day is left blank, not yet measured rather than lost.
  const int existing = std::clamp(minutes_so_far.value_or(static_cast<int>(curve.size())), 0, static_cast<int>(curve.size()));
  for (int i = 0; i < existing;) {
    if (curve[i].uvi) {
      ++i;
      continue;
    }
    int j = i;
    while (j < existing && !curve[j].uvi) ++j;
    img.fill_rect(x_px(i), kPlotTopPx, std::max(1, x_px(j) - x_px(i)), plot_h, kNoData);
    i = j;
  }
  const std::string day_text =
      fmt::format("{:04}-{:02}-{:02}", int(day.year()), unsigned(day.month()), unsigned(day.day()));
  draw_frame(img, "UV index, " + day_text, subtitle_of(c), axis, "UVI", nullptr, "", "hours since local midnight (" + c.zone->name() + ")");
  // Ticks every 3 hours of elapsed time (a DST day has 23 or 25).
  for (int h = 0; h * 60 <= n; h += 3) {
    img.fill_rect(x_px(h * 60), plot_bottom + 2, 1, 8, kBlack);
    text_centred(img, x_px(h * 60), plot_bottom + 16, std::to_string(h), kLabelScale);
  }
  std::optional<std::pair<int, int>> last;
  for (const CurvePoint& p : curve) {
    if (!p.uvi) {
      last.reset();
      continue;
    }
    const int x = x_px(p.minute_of_day + 0.5), y = y_px(*p.uvi, axis);
    if (last) thick_line(img, last->first, last->second, x, y, kUviMark);
    else img.fill_rect(x - 1, y - 1, 3, 3, kUviMark);
    last = std::pair{x, y};
  }
  if (minutes_so_far) img.fill_rect(x_px(existing), kPlotTopPx, 2, plot_h, kNow);
  int lx = kPlotLeftPx;
  const int ly = kPlotHeightPx - 2 * render::text_height_px(kLabelScale) - 40;
  lx = legend(img, lx, ly, kUviMark, "UV index, per minute");
  lx = legend(img, lx, ly, kNoData, "missing minutes");
  if (minutes_so_far) legend(img, lx, ly, kNow, "now (later minutes: not yet)");
  return render::encode_png(img);
}

}  // namespace uvdose::report
