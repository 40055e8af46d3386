// The picture of /snapshot.png (snapshot_png.hpp), stacked from the figures the project already
// draws: a heading band, report::day_png and render::horizontal_bars_png per profile.
#include "daemon/http/snapshot_png.hpp"

#include <fmt/format.h>
#include <httplib.h>

#include <algorithm>
#include <cmath>

#include "common/time.hpp"
#include "daemon/http/api_json.hpp"
#include "daemon/http/api_routes.hpp"
#include "engine/dose/dose_text.hpp"
#include "engine/render/bitmap_font.hpp"
#include "engine/render/chart.hpp"
#include "engine/render/image.hpp"
#include "report/report_plots.hpp"

namespace uvdose::http {
namespace {

const render::Rgb8 kWhite{255, 255, 255}, kBlack{0, 0, 0};

// A profile's heading, over its bars or its line without them.
std::string profile_title(const daemon::ProfileSnapshot& p) {
  return "Today's dose: " + p.name + (p.outdoors ? " (outdoors now)" : "");
}

// A profile without any dose since its local midnight: its title and why there are no bars.
render::Image no_dose_yet(const daemon::ProfileSnapshot& p) {
  render::Image block(kSnapshotWidthPx, kSnapshotNoDoseHeightPx, kWhite);
  render::draw_text(block, 20, 14, profile_title(p), kBlack, 3);
  render::draw_text(block, 20, 14 + render::text_height_px(3) + 10,
                    p.local_day + ": no UV dose on any zone since local midnight", kBlack, 2);
  return block;
}

}  // namespace

Result<std::string> render_snapshot_png(const daemon::Snapshot& s, const std::vector<report::CurvePoint>& curve,
                                        const TimeZone& zone, date::year_month_day day) {
  if (!s.minute) return make_error("snapshot.png: no minute processed yet");
  std::vector<render::Image> parts;

  // The heading: the UV index as the WHO reports it (whole number) with the exact value beside it.
  render::Image head(kSnapshotWidthPx, 110, kWhite);
  const std::chrono::sys_seconds minute{std::chrono::seconds{s.minute->minute_utc_s}};
  const std::string when =
      format_iso8601(UtcMillis{minute}, std::chrono::duration_cast<std::chrono::minutes>(zone.offset_at(minute)));
  const std::string uvi = s.minute->uvi ? fmt::format("UV index {:.0f} ({:.2f})", std::max(0.0, std::round(*s.minute->uvi)),
                                                      *s.minute->uvi)
                                        : std::string("UV index: no measurement this minute");
  render::draw_text(head, 20, 14, s.station_name.empty() ? std::string("uvdose station") : s.station_name, kBlack, 3);
  render::draw_text(head, 20, 14 + render::text_height_px(3) + 12, uvi, kBlack, 4);
  render::draw_text(head, 20, 14 + render::text_height_px(3) + 12 + render::text_height_px(4) + 12,
                    "minute " + when + " (" + zone.name() + ")", kBlack, 2);
  parts.push_back(std::move(head));

  report::ReportContext context{s.station_name, "", &zone, ""};
  // Today's minutes after this one are not yet: not drawn as missing.
  const int minutes_so_far = report::minutes_begun(report::day_span(zone, day), s.minute->minute_utc_s);
  auto day_png = report::day_png(curve, day, context, minutes_so_far);
  if (!day_png) return day_png.error();
  auto day_image = render::decode_png(*day_png);
  if (!day_image) return day_image.error();
  parts.push_back(std::move(*day_image));

  for (const daemon::ProfileSnapshot& p : s.profiles) {
    if (p.zones.empty()) continue;
    // Only zones with a dose: ten zones at 0 % MED, picked by the sort's whim, read as a ranking.
    std::vector<const daemon::ZoneSnapshot*> zones;
    for (const auto& z : p.zones)
      if (z.total_jm2 > 0) zones.push_back(&z);
    if (zones.empty()) {
      parts.push_back(no_dose_yet(p));
      continue;
    }
    std::sort(zones.begin(), zones.end(), [](const auto* a, const auto* b) { return a->total_jm2 > b->total_jm2; });
    if (zones.size() > kSnapshotZonesPerProfile) zones.resize(kSnapshotZonesPerProfile);
    render::HorizontalBarChart chart;
    chart.width_px = kSnapshotWidthPx;
    chart.title = profile_title(p);
    chart.subtitle = fmt::format("{}, the {} most exposed zones. 1 SED = 100 J/m2, 1 MED = {:g} J/m2 (skin type {})",
                                 p.local_day, zones.size(), p.med_jm2, p.skin_type);
    chart.axis_name = "dose since local midnight, SED (erythemally weighted)";
    for (const auto* z : zones) {
      std::string words = z->zone;
      std::replace(words.begin(), words.end(), '_', ' ');
      chart.bars.push_back({words, z->total_jm2 / 100.0, dose::percent_med_text(z->percent_med)});
    }
    auto png = render::horizontal_bars_png(chart);
    if (!png) return png.error();
    auto image = render::decode_png(*png);
    if (!image) return image.error();
    parts.push_back(std::move(*image));
  }

  int width = 0, height = 0;
  for (const auto& part : parts) width = std::max(width, part.width_px), height += part.height_px;
  render::Image picture(width, height, kWhite);
  int y = 0;
  for (const auto& part : parts) {
    picture.blit(part, 0, y);
    y += part.height_px;
  }
  return render::encode_png(picture);
}

void get_snapshot_png(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission&) {
  const auto s = api.snapshots.load();  // the route needs the first minute: s->minute is set
  const std::int64_t minute = s->minute->minute_utc_s;
  std::shared_ptr<const std::string> bytes;
  {
    std::lock_guard lock(api.snapshot_png_mutex);
    if (api.snapshot_png_minute != minute || !api.snapshot_png) {
      const auto zone = TimeZone::locate(s->timezone);
      if (!zone) return problem(res, 500, "No time zone", zone.message(), req.path);
      const auto day = parse_iso_day(s->station_day);
      if (!day) return problem(res, 500, "No station day", "station day '" + s->station_day + "' is not YYYY-MM-DD", req.path);
      auto db = api.reader(res);
      if (!db) return;
      std::vector<report::CurvePoint> curve;
      try {
        curve = report::day_curve(*db, **zone, date::year_month_day{*day});
      } catch (const store::SqliteError& e) {
        return problem(res, 503, "Database unavailable", e.what(), req.path);
      }
      auto png = render_snapshot_png(*s, curve, **zone, date::year_month_day{*day});
      if (!png) return problem(res, 500, "Render failed", png.message(), req.path);
      api.snapshot_png = std::make_shared<const std::string>(std::move(*png));
      api.snapshot_png_minute = minute;
    }
    bytes = api.snapshot_png;
  }
  // A new picture each minute: caches and publishing scripts may keep this one that long.
  res.set_header("Cache-Control", "max-age=60");
  res.set_content(*bytes, "image/png");
}

}  // namespace uvdose::http
