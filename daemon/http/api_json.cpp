// The JSON views of minutes, profiles and alerts (API and event stream) and the problem-details
// writer: one place decides how a snapshot or a stored row looks on the wire.
#include "daemon/http/api_json.hpp"

#include <httplib.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>

#include "common/time.hpp"
#include "store/minute_row.hpp"  // quality_flag_legend

namespace uvdose::http {
namespace {

using json = nlohmann::json;

json optional_number(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

std::string hex(std::uint32_t v) {
  char text[16];
  std::snprintf(text, sizeof text, "%x", v);
  return text;
}

}  // namespace

std::string json_text(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

void problem(httplib::Response& res, int status, const std::string& title, const std::string& detail,
             const std::string& instance) {
  json j = {{"type", "about:blank"}, {"title", title}, {"status", status}, {"detail", detail}};
  if (!instance.empty()) j["instance"] = instance;
  res.status = status;
  res.set_content(json_text(j), "application/problem+json");
}

std::string iso(std::int64_t unix_s) { return format_iso8601(UtcMillis(std::chrono::seconds(unix_s))); }

json exposure_ratio_json(double total_jm2, const std::optional<double>& ambient_outdoor_jm2) {
  const auto ratio = ambient_outdoor_jm2 ? dose::exposure_ratio(total_jm2, *ambient_outdoor_jm2) : std::nullopt;
  return optional_number(ratio);
}

double shared_scale_max_jm2(const daemon::Snapshot& s) {
  double top = 0;
  for (const auto& p : s.profiles) top = std::max(top, p.map_scale_max_jm2);
  return top > 0 ? top : 1;
}

json quality_flags_json() {
  json list = json::array();
  for (const auto& f : daemon::quality_flag_legend())
    list.push_back({{"bit", f.bit}, {"hex", "0x" + hex(f.bit)}, {"name", std::string(f.name)}, {"meaning", std::string(f.meaning)}});
  return list;
}

json flag_names(std::uint32_t flags) {
  json names = json::array();
  std::uint32_t known = 0;
  for (const auto& f : daemon::quality_flag_legend()) {
    known |= f.bit;
    if (flags & f.bit) names.push_back(std::string(f.name));
  }
  // A bit no legend entry names (a newer writer's) is still shown, not hidden.
  if (flags & ~known) names.push_back("unknown 0x" + hex(flags & ~known));
  return names;
}

json minute_json(const store::MinuteRow& m) {
  return {{"time", iso(m.minute_utc_s)},
          {"minute_utc_s", m.minute_utc_s},
          {"status", std::string(store::to_string(m.status))},
          {"flags", m.flags},
          {"flag_names", flag_names(m.flags)},
          {"sample_count", m.sample_count},
          {"uvi", optional_number(m.uvi)},
          {"measured",
           {{"global_wm2", optional_number(m.global_wm2)},
            {"diffuse_wm2", optional_number(m.diffuse_wm2)},
            {"direct_normal_wm2", optional_number(m.direct_normal_wm2)},
            {"reflected_wm2", optional_number(m.reflected_wm2)}}},
          {"components",
           {{"direct_normal_wm2", m.e_b_wm2},
            {"diffuse_wm2", m.e_d_wm2},
            {"reflected_wm2", m.e_r_wm2},
            {"global_wm2", m.e_g_wm2}}},
          {"sun", {{"zenith_deg", m.zenith_deg}, {"azimuth_deg", m.azimuth_deg}, {"elevation_deg", m.elevation_deg}}},
          // null: the station's own instruments; else the archive `uvdose import` loaded it from.
          {"source", m.source.empty() ? json(nullptr) : json(m.source)}};
}

json profile_json(const daemon::ProfileSnapshot& p) {
  json zones = json::array();
  for (const auto& z : p.zones) {
    json thresholds = json::array();
    for (const auto& t : z.thresholds) {
      thresholds.push_back({{"rule", t.rule},
                            {"threshold_jm2", t.threshold_jm2},
                            {"reached", t.reached},
                            {"minutes_to_threshold", t.minutes_to_threshold ? json(*t.minutes_to_threshold) : json(nullptr)}});
    }
    zones.push_back({{"zone", z.zone},
                     {"total_jm2", z.total_jm2},
                     {"direct_jm2", z.direct_jm2},
                     {"diffuse_jm2", z.diffuse_jm2},
                     {"reflected_jm2", z.reflected_jm2},
                     {"max_total_jm2", z.max_total_jm2},
                     {"sed", z.sed},
                     {"percent_med", z.percent_med},
                     {"exposure_ratio", optional_number(z.exposure_ratio)},
                     {"U95_jm2", z.U95_jm2},
                     {"rate_jm2_per_min", z.rate_jm2_per_min},
                     {"thresholds", thresholds}});
  }
  return {{"name", p.name},     {"description", p.description}, {"skin_type", p.skin_type}, {"med_jm2", p.med_jm2},
          {"local_day", p.local_day}, {"timezone", p.timezone}, {"outdoors", p.outdoors},   {"period", p.period},
          {"posture", p.posture}, {"map_scale_max_jm2", p.map_scale_max_jm2}, {"map_views", p.map_views},
          {"ambient_outdoor_jm2", p.ambient_outdoor_jm2}, {"ambient_day_jm2", p.ambient_day_jm2}, {"zones", zones}};
}

json alert_json(const store::AlertRow& a) {
  return {{"id", a.id},       {"time", iso(a.time_utc_s)}, {"rule", a.rule},   {"kind", a.kind},
          {"profile", a.profile}, {"zone", a.zone},        {"local_day", a.local_day}, {"value", a.value},
          {"threshold", a.threshold}, {"message", a.message}, {"acknowledged", a.acknowledged},
          {"timezone", a.timezone},
          // The value's U95 (its unit): null for alerts stored before schema 6 and for UV index alerts.
          {"U95", optional_number(a.U95)}};
}

std::string current_json(const daemon::Snapshot& s) {
  json j = s.minute ? minute_json(*s.minute) : json(nullptr);
  return json_text(j);
}

std::string minute_event_json(const daemon::Snapshot& s) {
  json profiles = json::array();
  for (const auto& p : s.profiles) profiles.push_back(profile_json(p));
  json j = {{"minute", s.minute ? minute_json(*s.minute) : json(nullptr)}, {"profiles", profiles}};
  return json_text(j);
}

}  // namespace uvdose::http
