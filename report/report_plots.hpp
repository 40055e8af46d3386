// The UV report's figures as PNG: a month (daily dose bars in SED and each day's peak UVI), a
// year (monthly dose bars) and one day's UV index curve. Labelled axes with units, ticks at round
// values, the bitmap font at scale 2 and 3 so that it reads at a glance; days and minutes without
// data are drawn as such (a grey band), never as a zero.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/result.hpp"
#include "engine/render/chart.hpp"
#include "report/uv_report.hpp"

namespace uvdose::report {

inline constexpr int kPlotWidthPx = 1200;
inline constexpr int kPlotHeightPx = 640;
// The plotting area inside the image: the axes' labels and the legend live in the margins.
inline constexpr int kPlotLeftPx = 110, kPlotRightPx = 110, kPlotTopPx = 90, kPlotBottomPx = 110;

// The round value axis is the one of every figure (engine/render/chart.hpp).
using render::round_axis;
using render::ValueAxis;

Result<std::string> month_png(const MonthReport& month, const ReportContext& context);
Result<std::string> year_png(const YearReport& year, const ReportContext& context);
// `minutes_so_far`: a day in progress (the live snapshot) has only its first minutes; the later
// ones are not yet, so they are not drawn as missing, and a "now" line marks where the day is.
// Without it (a past day, `uvdose report`) every minute without a value is missing.
Result<std::string> day_png(const std::vector<CurvePoint>& curve, date::year_month_day day, const ReportContext& context,
                            std::optional<int> minutes_so_far = std::nullopt);

}  // namespace uvdose::report
