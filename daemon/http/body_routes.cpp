// The 3D viewer's resources: a profile's body in the posture of a minute (positions, triangles,
// the zone of each vertex), and the dose of each vertex with the colour scales and the ambient
// horizontal dose of the profile's day: live (the last minute), or at any stored minute
// (?minute=), replayed from the archive through the minute pipeline (DayReplay); and the zone
// doses through a stored day, every few minutes, from the same replay (the history's day view).
#include <date/date.h>
#include <httplib.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>

#include "common/parallel.hpp"  // SerialScope
#include "common/time.hpp"
#include "common/time_zone.hpp"
#include "daemon/http/api_json.hpp"
#include "daemon/http/api_routes.hpp"
#include "store/day_replay.hpp"
#include "engine/render/colormap.hpp"  // default_scale_max

namespace uvdose::http {
namespace {

using json = nlohmann::json;

// Rounded for the wire: 0.1 mm positions and 0.01 J/m2 doses are far below what the viewer or the
// dose resolution can show, and keep a 13k-vertex body under a megabyte.
// The doses go out on a 0.01 J/m2 grid and so do the scales' tops, rounded the same way: a top of
// 12.3456 (the hottest vertex) beside that vertex's 12.35 made the page count it above its own top.
double round_to(double v, double step) { return std::isfinite(v) ? std::round(v / step) * step : 0.0; }

std::string mesh_document(const std::string& profile, const std::string& posture, const geometry::Mesh& m) {
  json positions = json::array(), triangles = json::array(), zone_of = json::array();
  for (const auto& v : m.positions_m)
    for (float c : v) positions.push_back(round_to(c, 1e-4));
  for (const auto& t : m.triangles)
    for (auto i : t) triangles.push_back(i);
  for (auto z : m.vertex_zone) zone_of.push_back(z);
  return json_text(json{{"profile", profile},
                        {"posture", posture},
                        {"frame", "metres, z up, the body facing +y"},
                        {"vertex_count", m.vertex_count()},
                        {"triangle_count", m.triangles.size()},
                        {"zones", m.zone_names},
                        {"positions_m", positions},
                        {"triangles", triangles},
                        {"vertex_zone", zone_of}});
}

// Ambient horizontal dose of a profile's local day so far: the global erythemal irradiance of each
// stored minute of that day (in the profile's zone) times 60 s. Empty when it cannot be read.
std::optional<double> horizontal_dose_jm2(store::Store& db, const std::string& local_day, const std::string& zone_name,
                                          std::int64_t until_utc_s) {
  try {
    auto day = parse_iso_day(local_day);
    if (!day) return std::nullopt;
    const auto tz = TimeZone::locate(zone_name.empty() ? "UTC" : zone_name);
    if (!tz) {
      spdlog::warn("http vertex-doses: horizontal dose: {}", tz.message());
      return std::nullopt;
    }
    const date::local_days local{day->time_since_epoch()};
    const auto start = (*tz)->to_sys(date::local_seconds(local), Choose::earliest);
    const auto end = (*tz)->to_sys(date::local_seconds(local + date::days(1)), Choose::earliest);
    const std::int64_t from_s = start.time_since_epoch().count();
    const std::int64_t to_s = std::min<std::int64_t>(end.time_since_epoch().count(), until_utc_s);
    double sum = 0;
    for (const auto& r : db.minutes(from_s, to_s, 1500, 0)) sum += r.e_g_wm2 * 60.0;
    return sum;
  } catch (const store::SqliteError& e) {
    spdlog::warn("http vertex-doses: horizontal dose: {}", e.what());
    return std::nullopt;
  }
}

const daemon::ProfileSnapshot* find_profile(const daemon::Snapshot& s, const std::string& name) {
  for (const auto& p : s.profiles)
    if (p.name == name) return &p;
  return nullptr;
}

// `?minute=` as a UTC minute start, or a 400 naming what is wrong.
std::optional<std::int64_t> asked_minute(const httplib::Request& req, httplib::Response& res) {
  const std::string text = req.get_param_value("minute");
  auto parsed = parse_iso8601(text);
  if (!parsed) {
    problem(res, 400, "Bad minute", "minute '" + text + "': " + parsed.message() + " (expected ISO 8601, e.g. 2024-06-21T12:30Z)",
            req.path);
    return std::nullopt;
  }
  const auto s = std::chrono::floor<std::chrono::minutes>(parsed->utc).time_since_epoch();
  return std::chrono::duration_cast<std::chrono::seconds>(s).count();
}

// The profile's replay engine, made for its current definition (the caller entered the replay
// limit, which holds the replay gate). Empty after answering the error.
daemon::DayReplay* replay_engine(ApiState& api, const daemon::Snapshot& s, const daemon::ProfileSnapshot& p,
                                 const std::string& path, httplib::Response& res) {
  if (!api.options.bodies || !p.definition) {
    problem(res, 503, "Replay unavailable", "this server was started without the profiles' bodies", path);
    return nullptr;
  }
  auto made = api.bodies.engine(p.name, p.definition, api.options.bodies, s.direct_table_step_deg, s.sky_model,
                                [&s](const std::string& name) { return find_profile(s, name) != nullptr; }, s.budget_inputs);
  if (!made) {
    problem(res, 500, "Replay failed", "profile " + p.name + ": " + made.message(), path);
    return nullptr;
  }
  return *made;
}

// A minute to replay must be processed already: asking for the future would store a replay
// position past minutes that are still to come.
bool minute_is_past(const daemon::Snapshot& s, std::int64_t minute_utc_s, const std::string& path, httplib::Response& res) {
  if (s.minute && minute_utc_s <= s.minute->minute_utc_s) return true;
  problem(res, 400, "Minute not processed yet",
          "minute " + iso(minute_utc_s) + " is after the last minute processed (" +
              (s.minute ? iso(s.minute->minute_utc_s) : std::string("none yet")) + ")",
          path);
  return false;
}

// The UTC instant the profile's local day begins (its midnight, or the first instant after it
// on a DST day): where the viewer's time slider starts. Null when it cannot be told.
json day_start_text(const daemon::ProfileSnapshot& p, const std::string& local_day) {
  const auto day = parse_iso_day(local_day);
  if (!p.definition || !day) return nullptr;
  return iso(daemon::local_day_span(*p.definition, date::local_days(day->time_since_epoch())).start_utc_s);
}

// /vertex-doses?minute=: the day's doses through that stored minute, replayed, with each zone's
// split for the viewer's hover. The colour scale of the profile's current day is the live one
// (doses only grow, so it bounds every earlier minute and the slider's colours stay comparable);
// an earlier day gets its own, from the replayed doses.
void replayed_doses(ApiState& api, const daemon::Snapshot& s, const daemon::ProfileSnapshot& p,
                    const httplib::Request& req, httplib::Response& res, Admission& admission) {
  const auto minute = asked_minute(req, res);
  if (!minute || !minute_is_past(s, *minute, req.path, res)) return;
  if (!admission.enter(res)) return;  // the replay limit: one at a time, a few waiting
  const SerialScope serial;  // the replay stays on this (low-priority) request thread
  auto* replay = replay_engine(api, s, p, req.path, res);
  if (!replay) return;
  auto db = api.reader(res);  // one connection for the replay and the horizontal dose
  if (!db) return;
  const auto day = p.definition->local_day(std::chrono::sys_seconds(std::chrono::seconds(*minute)));
  const daemon::ReplayPoint point = replay->advance_to(*db, day, *minute + 60);
  api.bodies.trim(p.name);  // its checkpoints grew: the others make room
  const dose::DoseAccumulator& doses = replay->doses();
  const std::string local_day = pipeline::day_text(*replay->day());
  std::vector<double> vertex_total(doses.vertex_count());
  for (std::size_t v = 0; v < vertex_total.size(); ++v) vertex_total[v] = doses.vertex_doses(v).total_jm2();
  json totals = json::array(), zones = json::array();
  for (double v : vertex_total) totals.push_back(round_to(v, 0.01));
  for (const auto& z : doses.all_zone_doses()) {
    const double total = z.mean.total_jm2();
    // The replay's budget over the same minutes: the loop's U95 of this dose, to the bit.
    const dose::ZoneUncertainty u = replay->budget()->zone(z.mean);
    zones.push_back({{"zone", z.zone},
                     {"direct_jm2", z.mean.direct_jm2},
                     {"diffuse_jm2", z.mean.diffuse_jm2},
                     {"reflected_jm2", z.mean.reflected_jm2},
                     {"total_jm2", total},
                     {"sed", dose::jm2_to_sed(total)},
                     {"percent_med", dose::percent_of_med(total, p.skin_type)},
                     {"exposure_ratio", exposure_ratio_json(total, replay->ambient().outdoor_jm2())},
                     {"u_jm2", u.u_jm2()},
                     {"U95_jm2", u.U95_jm2()}});
  }
  const double scale = local_day == p.local_day ? p.map_scale_max_jm2
                                                : std::max(render::default_scale_max(vertex_total), p.med_jm2);
  const std::optional<double> horizontal = horizontal_dose_jm2(*db, local_day, p.timezone, point.until_utc_s);
  res.set_header("Cache-Control", "no-cache");
  res.set_content(json_text(json{{"profile", p.name},
                                 {"minute", iso(*minute)},
                                 {"local_day", local_day},
                                 {"day_start", iso(daemon::local_day_span(*p.definition, *replay->day()).start_utc_s)},
                                 {"posture", point.period ? p.definition->periods[*point.period].name : "reference"},
                                 {"replayed", true},
                                 {"minutes_added", point.minutes_added},
                                 {"minutes_replayed", point.minutes_replayed},
                                 {"last_stored_minute", point.last_minute_utc_s ? json(iso(*point.last_minute_utc_s)) : json(nullptr)},
                                 {"scale_max_jm2", round_to(scale, 0.01)},
                                 {"shared_scale_max_jm2", round_to(shared_scale_max_jm2(s), 0.01)},
                                 {"horizontal_dose_jm2", horizontal ? json(*horizontal) : json(nullptr)},
                                 {"ambient_outdoor_jm2", replay->ambient().outdoor_jm2()},
                                 {"ambient_day_jm2", replay->ambient().all_day_jm2()},
                                 {"zones", zones},
                                 {"total_jm2", totals}}),
                  "application/json");
}

// /day-doses?day=YYYY-MM-DD[&every=N][&zones=a,b]: the zones' doses (J/m2, cumulative from the
// profile's local midnight) at the end of every N-minute step of a stored day, up to the day's end
// or the last minute processed, from one replay through the day.
void day_doses(ApiState& api, const daemon::Snapshot& s, const daemon::ProfileSnapshot& p,
               const httplib::Request& req, httplib::Response& res, Admission& admission) {
  const std::string day_text = req.get_param_value("day");
  const auto parsed = parse_iso_day(day_text);
  if (!parsed) return problem(res, 400, "Bad parameter", "day '" + day_text + "': expected YYYY-MM-DD", req.path);
  long every_min = 10;
  if (req.has_param("every")) {
    const auto v = parse_int(req.get_param_value("every"));
    if (!v || *v < 1 || *v > 60) return problem(res, 400, "Bad parameter", "every: minutes, an integer in [1, 60]", req.path);
    every_min = *v;
  }
  if (!p.definition) return problem(res, 503, "Replay unavailable", "this server has no profile definitions", req.path);
  const date::local_days day(parsed->time_since_epoch());
  const daemon::DaySpan span = daemon::local_day_span(*p.definition, day);
  if (!s.minute || span.start_utc_s > s.minute->minute_utc_s)
    return problem(res, 400, "Day not processed yet", "day " + day_text + " begins after the last minute processed", req.path);
  const std::int64_t end_utc_s = std::min(span.end_utc_s, s.minute->minute_utc_s + 60);
  if (!admission.enter(res)) return;  // the replay limit: one at a time, a few waiting
  const SerialScope serial;  // the replay stays on this (low-priority) request thread
  auto* replay = replay_engine(api, s, p, req.path, res);
  if (!replay) return;
  std::vector<std::uint16_t> zones;
  const auto& names = replay->doses().layout().zone_names;
  if (req.has_param("zones")) {
    std::string list = req.get_param_value("zones");
    for (std::size_t at = 0; at <= list.size();) {
      const std::size_t comma = std::min(list.find(',', at), list.size());
      const std::string name = list.substr(at, comma - at);
      const auto z = replay->doses().zone_index(name);
      if (!z) return problem(res, 400, "Bad parameter", "zones: profile " + p.name + " has no zone '" + name + "'", req.path);
      zones.push_back(*z);
      at = comma + 1;
    }
  } else {
    for (std::size_t z = 0; z < names.size(); ++z) zones.push_back(static_cast<std::uint16_t>(z));
  }
  auto db = api.reader(res);
  if (!db) return;
  json times = json::array(), ambient_outdoor = json::array(), ambient_day = json::array();
  std::vector<json> series(zones.size(), json::array()), ratios(zones.size(), json::array());
  std::vector<json> u_series(zones.size(), json::array()), U95_series(zones.size(), json::array());
  // One pass through the day, up to the end of the last minute processed.
  const std::int64_t minutes_added = replay->sweep(*db, day, end_utc_s, every_min * 60, [&](std::int64_t at_utc_s) {
    times.push_back(iso(at_utc_s));
    const dose::AmbientDose& ambient = replay->ambient();
    ambient_outdoor.push_back(round_to(ambient.outdoor_jm2(), 0.01));
    ambient_day.push_back(round_to(ambient.all_day_jm2(), 0.01));
    for (std::size_t k = 0; k < zones.size(); ++k) {
      const dose::ComponentDoses mean = replay->doses().zone_dose(zones[k]).mean;
      const double total = mean.total_jm2();
      series[k].push_back(round_to(total, 0.01));
      ratios[k].push_back(exposure_ratio_json(total, ambient.outdoor_jm2()));  // unrounded doses: the exact ratio
      const dose::ZoneUncertainty u = replay->budget()->zone(mean);
      u_series[k].push_back(round_to(u.u_jm2(), 0.01));
      U95_series[k].push_back(round_to(u.U95_jm2(), 0.01));
    }
  }).minutes_added;
  api.bodies.trim(p.name);  // its checkpoints grew: the others make room
  json by_zone = json::object(), ratio_by_zone = json::object(), u_by_zone = json::object(), U95_by_zone = json::object();
  for (std::size_t k = 0; k < zones.size(); ++k) {
    by_zone[names[zones[k]]] = std::move(series[k]);
    ratio_by_zone[names[zones[k]]] = std::move(ratios[k]);
    u_by_zone[names[zones[k]]] = std::move(u_series[k]);
    U95_by_zone[names[zones[k]]] = std::move(U95_series[k]);
  }
  res.set_header("Cache-Control", "no-cache");
  res.set_content(json_text(json{{"profile", p.name},
                                 {"local_day", day_text},
                                 {"day_start", iso(span.start_utc_s)},
                                 {"every_min", every_min},
                                 {"minutes_added", minutes_added},
                                 {"times", times},
                                 {"total_jm2", by_zone},
                                 {"ambient_outdoor_jm2", ambient_outdoor},
                                 {"ambient_day_jm2", ambient_day},
                                 {"exposure_ratio", ratio_by_zone},
                                 {"u_jm2", u_by_zone},
                                 {"U95_jm2", U95_by_zone}}),
                  "application/json");
}

}  // namespace

void get_profile_mesh(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission&) {
  const auto s = api.snapshots.load();
  const std::string name = req.matches[1];
  const auto* p = find_profile(*s, name);
  if (!p) return problem(res, 404, "Unknown profile", "no profile named '" + name + "'", req.path);
  std::shared_ptr<const geometry::Mesh> mesh = p->posed_mesh;
  std::string posture = p->posture;
  if (req.has_param("minute")) {
    // The main posture of the period in force at that minute (the reference posture indoors):
    // the schedule says which, no replay needed.
    const auto minute = asked_minute(req, res);
    if (!minute || !minute_is_past(*s, *minute, req.path, res)) return;
    if (!p->definition) return problem(res, 503, "Replay unavailable", "this server has no profile definitions", req.path);
    const auto period = p->definition->active_period_index(std::chrono::sys_seconds(std::chrono::seconds(*minute)));
    const bool posed = period && *period < p->period_meshes.size();
    mesh = posed ? p->period_meshes[*period] : p->mesh;
    posture = posed ? p->definition->periods[*period].name : "reference";
  }
  if (!mesh) return problem(res, 503, "No body yet", "the first minute has not been processed", req.path);
  res.set_header("Cache-Control", "no-cache");
  res.set_header("X-Posture", posture);
  res.set_content(*api.bodies.mesh_document(name, posture, mesh, [&] { return mesh_document(name, posture, *mesh); }),
                  "application/json");
}

void get_profile_day_doses(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission& admission) {
  const auto s = api.snapshots.load();
  const std::string name = req.matches[1];
  const auto* p = find_profile(*s, name);
  if (!p) return problem(res, 404, "Unknown profile", "no profile named '" + name + "'", req.path);
  day_doses(api, *s, *p, req, res, admission);
}

void get_profile_vertex_doses(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission& admission) {
  const auto s = api.snapshots.load();
  const std::string name = req.matches[1];
  const auto* p = find_profile(*s, name);
  if (!p) return problem(res, 404, "Unknown profile", "no profile named '" + name + "'", req.path);
  if (!s->minute || !p->vertex_total_jm2)
    return problem(res, 503, "No doses yet", "the first minute has not been processed", req.path);
  // With ?minute= a replay (the route's cost class replay_if_minute made this request's a replay).
  if (req.has_param("minute")) return replayed_doses(api, *s, *p, req, res, admission);
  const std::int64_t minute = s->minute->minute_utc_s;
  if (auto kept = api.bodies.live_doses(name, minute)) return res.set_content(*kept, "application/json");
  std::optional<double> horizontal;
  if (auto db = store::Store::open_read_only(api.options.database_path))
    horizontal = horizontal_dose_jm2(*db, p->local_day, p->timezone, minute + 60);
  json totals = json::array();
  for (double v : *p->vertex_total_jm2) totals.push_back(round_to(v, 0.01));
  auto text = std::make_shared<const std::string>(json_text(json{
      {"profile", p->name},
      {"minute", iso(minute)},
      {"local_day", p->local_day},
      {"posture", p->posture},
      {"day_start", day_start_text(*p, p->local_day)},
      {"replayed", false},
      {"scale_max_jm2", round_to(p->map_scale_max_jm2, 0.01)},
      {"shared_scale_max_jm2", round_to(shared_scale_max_jm2(*s), 0.01)},
      {"horizontal_dose_jm2", horizontal ? json(*horizontal) : json(nullptr)},
      {"ambient_outdoor_jm2", p->ambient_outdoor_jm2},
      {"ambient_day_jm2", p->ambient_day_jm2},
      {"total_jm2", totals}}));
  api.bodies.keep_live_doses(name, minute, text);
  res.set_content(*text, "application/json");
}

}  // namespace uvdose::http
