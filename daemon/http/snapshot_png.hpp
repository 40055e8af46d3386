// /snapshot.png: one static picture of the station for publishing (as weewx users publish their
// images): the current UV index, today's UV index curve with its axes (the UV report's day
// figure) and each profile's most exposed zones today (the project's bar chart), rendered once per
// minute on the server.
#pragma once

#include <date/date.h>

#include <string>
#include <vector>

#include "common/result.hpp"
#include "common/time_zone.hpp"
#include "daemon/loop/snapshot.hpp"
#include "report/uv_report.hpp"

namespace uvdose::http {

inline constexpr int kSnapshotWidthPx = 1200;
inline constexpr std::size_t kSnapshotZonesPerProfile = 10;  // the most exposed zones of each profile
inline constexpr int kSnapshotNoDoseHeightPx = 80;  // a profile with no dose yet today: a line, no bars

// PNG bytes of the picture for a snapshot with a minute (`s.minute` set) and the station day's
// curve (report::day_curve) in `zone`. The error names what could not be drawn.
Result<std::string> render_snapshot_png(const daemon::Snapshot& s, const std::vector<report::CurvePoint>& curve,
                                        const TimeZone& zone, date::year_month_day day);

}  // namespace uvdose::http
