// The /api/v1 handlers of the station and the archive: query parameters checked into
// problem-details 400s, the database read on a connection of the request's own, maps rendered
// through ApiState's cache, the CSV export and the event stream (SSE), and /metrics.
#include "daemon/http/api_routes.hpp"

#include <date/date.h>
#include <httplib.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "common/time.hpp"
#include "daemon/http/api_json.hpp"
#include "daemon/http/metrics_text.hpp"
#include "common/version.hpp"
#include "common/parse_number.hpp"

namespace uvdose::http {
namespace {

using json = nlohmann::json;
using namespace std::chrono;

// Parses an ISO 8601 instant, or a plain date (its UTC midnight).
std::optional<std::int64_t> parse_instant(const std::string& text) {
  if (auto p = parse_iso8601(text)) return duration_cast<seconds>(p->utc.time_since_epoch()).count();
  if (auto day = parse_iso_day(text)) return duration_cast<seconds>(day->time_since_epoch()).count();
  return std::nullopt;
}

bool valid_day(const std::string& text) { return parse_iso_day(text).has_value(); }
// Days since 1970 of a valid YYYY-MM-DD.
long day_number(const std::string& text) { return static_cast<long>(parse_iso_day(text)->time_since_epoch().count()); }

// `from` and `to` of /history and /export.csv (default: the last 24 h up to the station's now),
// or false after answering the 400.
bool range_of(ApiState& api, const httplib::Request& req, httplib::Response& res, std::int64_t& from, std::int64_t& to) {
  auto from_p = req.has_param("from") ? parse_instant(req.get_param_value("from")) : std::nullopt;
  auto to_p = req.has_param("to") ? parse_instant(req.get_param_value("to")) : std::nullopt;
  if (req.has_param("from") && !from_p) return problem(res, 400, "Bad parameter", "from: not an ISO 8601 time or date", req.path), false;
  if (req.has_param("to") && !to_p) return problem(res, 400, "Bad parameter", "to: not an ISO 8601 time or date", req.path), false;
  auto s = api.snapshots.load();
  // The station's now: after the last minute, or before the first one the minute to come (a
  // virtual clock's, not the wall's).
  const std::int64_t now = s->minute ? s->minute->minute_utc_s + 60
                           : s->next_minute_utc_s ? s->next_minute_utc_s
                                                  : duration_cast<seconds>(system_clock::now().time_since_epoch()).count();
  to = to_p.value_or(now);
  from = from_p.value_or(to - 86400);
  if (to <= from) return problem(res, 400, "Bad range", "to must be after from", req.path), false;
  if (to - from > std::int64_t{api.options.max_range_days} * 86400)
    return problem(res, 400, "Range too large", "at most " + std::to_string(api.options.max_range_days) + " days", req.path), false;
  return true;
}

// A profile's map in `format` (png: one of five views; ply).
void profile_map(ApiState& api, const httplib::Request& req, httplib::Response& res, const std::string& format) {
  auto s = api.snapshots.load();
  const std::string name = req.matches[1];
  const daemon::ProfileSnapshot* profile = nullptr;
  for (const auto& p : s->profiles)
    if (p.name == name) profile = &p;
  if (!profile) return problem(res, 404, "Unknown profile", "no profile named '" + name + "'", req.path);
  std::string view = req.has_param("view") ? req.get_param_value("view") : "front";
  if (format == "png" && view != "front" && view != "back" && view != "left" && view != "right" && view != "top")
    return problem(res, 400, "Bad view", "view must be front, back, left, right or top", req.path);
  // One scale for the views of a profile (front and back agree), or one for every profile.
  const std::string scale = req.has_param("scale") ? req.get_param_value("scale") : "profile";
  if (scale != "profile" && scale != "shared")
    return problem(res, 400, "Bad scale", "scale must be profile or shared", req.path);
  const double scale_max_jm2 = scale == "shared" ? shared_scale_max_jm2(*s) : profile->map_scale_max_jm2;
  if ((format == "png" && !api.renderer.png) || (format == "ply" && !api.renderer.ply))
    return problem(res, 501, "Not available", "this build has no mannequin renderer", req.path);
  std::string bytes = api.cached_map(*s, name, format == "ply" ? "ply" : view, scale, scale_max_jm2);
  if (bytes.empty()) return problem(res, 503, "No map yet", "the profile has no dose map yet", req.path);
  res.set_header("Cache-Control", "max-age=30");
  // The top of the colour scale this picture was coloured with, for a page that draws the scale.
  res.set_header("X-Scale-Max-Jm2", std::to_string(scale_max_jm2));
  res.set_content(bytes, format == "png" ? "image/png" : "application/octet-stream");
}

}  // namespace

std::optional<long> parse_int(const std::string& text) {
  // The common parser (common/parse_number.hpp); a URL's parameter has no reason for blanks.
  auto v = parse_integer(text, std::numeric_limits<long>::min(), std::numeric_limits<long>::max());
  if (!v) return std::nullopt;
  return static_cast<long>(*v);
}

std::shared_ptr<const std::string> ApiState::profiles_document(const std::shared_ptr<const daemon::Snapshot>& s) {
  {
    std::lock_guard lock(profiles_mutex);
    if (profiles_of == s) return profiles_text;
  }
  json list = json::array();
  for (const auto& p : s->profiles) list.push_back(profile_json(p));
  auto text = std::make_shared<const std::string>(
      json_text(json{{"profiles", list}, {"shared_scale_max_jm2", shared_scale_max_jm2(*s)}}));
  std::lock_guard lock(profiles_mutex);
  profiles_of = s;
  profiles_text = text;
  return text;
}

void ApiState::set_token(std::string token) {
  std::lock_guard lock(token_mutex);
  options.http.token = std::move(token);
}

std::string ApiState::token() const {
  std::lock_guard lock(token_mutex);
  return options.http.token;
}

bool ApiState::authorized(const httplib::Request& req, bool cookie_ok) const {
  const std::string token = this->token();
  if (token.empty()) return false;
  // Compared in constant time: how long a wrong guess takes says nothing of the token.
  const auto same = [&token](const std::string& given) {
    unsigned char diff = given.size() == token.size() ? 0 : 1;
    for (std::size_t i = 0; i < given.size(); ++i) diff |= static_cast<unsigned char>(given[i] ^ token[i % token.size()]);
    return diff == 0;
  };
  const std::string header = req.get_header_value("Authorization");
  if (header.rfind("Bearer ", 0) == 0 && same(header.substr(7))) return true;
  if (!cookie_ok) return false;  // a cookie goes with any request the browser makes: never for writes
  const std::string cookies = req.get_header_value("Cookie");
  for (std::size_t at = 0; at < cookies.size();) {
    std::size_t end = cookies.find(';', at);
    if (end == std::string::npos) end = cookies.size();
    std::string item = cookies.substr(at, end - at);
    item.erase(0, item.find_first_not_of(' '));
    if (item.rfind("uvdose_token=", 0) == 0 && same(httplib::detail::decode_url(item.substr(13), false))) return true;
    at = end + 1;
  }
  return false;
}

bool ApiState::readable(const httplib::Request& req) const {
  return config::is_loopback_bind(options.http.bind) || authorized(req);
}

std::optional<store::Store> ApiState::reader(httplib::Response& res) {
  auto s = store::Store::open_read_only(options.database_path);
  if (!s) {
    problem(res, 503, "Database unavailable", s.message());
    return std::nullopt;
  }
  return std::move(*s);
}

std::string ApiState::cached_map(const daemon::Snapshot& s, const std::string& profile, const std::string& kind,
                                 const std::string& scale, double scale_max_jm2) {
  const std::int64_t minute = s.minute ? s.minute->minute_utc_s : -1;
  const std::string key = profile + "/" + kind + "/" + scale;
  MapEntry* entry = nullptr;
  {
    std::lock_guard lock(map_mutex);
    auto& slot = map_cache[key];
    if (!slot) slot = std::make_unique<MapEntry>();
    entry = slot.get();
  }
  auto current = [&]() -> std::pair<std::int64_t, std::shared_ptr<const std::string>> {
    std::lock_guard lock(entry->value_mutex);
    return {entry->minute, entry->bytes};
  };
  auto [have_minute, have] = current();
  if (have && have_minute >= minute) return *have;
  std::unique_lock render_lock(entry->render_mutex, std::try_to_lock);
  if (!render_lock) {
    if (have && !have->empty()) return *have;  // being rendered: the previous minute's picture
    render_lock.lock();
    std::tie(have_minute, have) = current();
    if (have && have_minute >= minute) return *have;  // rendered while we waited
  }
  std::unique_lock gate(render_gate, std::try_to_lock);
  if (!gate) {
    if (have && !have->empty()) return *have;  // another picture renders: serve this one as it is
    gate.lock();
  }
  auto bytes = std::make_shared<const std::string>(kind == "ply" ? renderer.ply(s, profile)
                                                                 : renderer.png(s, profile, kind, scale_max_jm2));
  std::lock_guard lock(entry->value_mutex);
  // A newer minute may have been rendered by a request that took the lock first: keep it.
  if (entry->minute < minute || !entry->bytes) {
    entry->minute = minute;
    entry->bytes = bytes;
  }
  return *entry->bytes;
}

void get_status(ApiState& api, const httplib::Request&, httplib::Response& res, Admission&) {
  auto s = api.snapshots.load();
  json instruments = json::array();
  const auto time_or_null = [](const std::optional<UtcMillis>& t) { return t ? json(format_iso8601(*t)) : json(nullptr); };
  for (const auto& i : s->instruments) {
    json channels = json::array();
    for (const auto& c : i.channels)
      channels.push_back({{"name", c.name}, {"role", c.role}, {"unit", c.unit}, {"state", c.state},
                          {"last_ok_value", c.last_ok_value ? json(*c.last_ok_value) : json(nullptr)},
                          {"last_ok", time_or_null(c.last_ok)},
                          {"errors_total", c.errors_total},
                          {"errors_last_hour", c.errors_last_hour},
                          {"errors_last_day", c.errors_last_day}});
    instruments.push_back({{"name", i.name},
                           {"up", i.up},
                           {"last_ok", time_or_null(i.last_ok)},
                           {"polls_total", i.polls_total},
                           {"state", i.state},
                           {"errors_total", i.errors_total},
                           {"errors_last_hour", i.errors_last_hour},
                           {"errors_last_day", i.errors_last_day},
                           {"channels", channels},
                           {"detector_temperature",
                            {{"value_c", i.detector_temperature_c ? json(*i.detector_temperature_c) : json(nullptr)},
                             {"setpoint_c", i.temperature_band.setpoint_c},
                             {"band_c", i.temperature_band.band_c},
                             {"out_of_band", i.temperature_out_of_band}}}});
  }
  json j = {{"station",
             {{"name", s->station_name},
              {"latitude_deg", s->latitude_deg},
              {"longitude_deg", s->longitude_deg},
              {"elevation_m", s->elevation_m},
              {"timezone", s->timezone}}},
            {"version", kVersion},
            // The station's clock: virtual in a demo or test, where "now" is the last minute's time.
            {"clock", {{"virtual", s->clock_virtual}, {"speed", s->clock_speed}, {"station_day", s->station_day}}},
            {"uptime_s", duration_cast<seconds>(system_clock::now() - s->started_at).count()},
            {"last_minute", s->minute ? json(iso(s->minute->minute_utc_s)) : json(nullptr)},
            {"minutes_processed", s->minutes_processed},
            {"minutes_missing", s->minutes_missing},
            {"minutes_closure_failed", s->minutes_closure_failed},
            {"minutes_direct_capped", s->minutes_direct_capped},
            {"instruments", instruments},
            {"database",
             {{"pending_minutes", s->pending_commits},
              {"journal_minutes", s->journal_minutes},
              {"journal_files", s->journal_files},
              {"dropped_minutes", s->minutes_dropped},
              {"unsaved_minutes", s->pending_commits + s->journal_minutes},
              {"error", s->database_error},
              {"journal_error", s->journal_error},
              // Rows a clock that ran ahead stored: they never block recording (docs/reliability.md).
              {"ahead_of_clock",
               {{"minutes", s->ahead_of_clock_minutes},
                {"first", s->ahead_of_clock_minutes ? json(iso(s->ahead_of_clock_first_utc_s)) : json(nullptr)},
                {"last", s->ahead_of_clock_minutes ? json(iso(s->ahead_of_clock_last_utc_s)) : json(nullptr)},
                {"superseded", s->minutes_superseded}}}}}};
  res.set_content(json_text(j), "application/json");
}

void get_openapi(ApiState&, const httplib::Request&, httplib::Response& res, Admission&) {
  res.set_content(openapi_document(), "application/json");
}

void get_quality_flags(ApiState&, const httplib::Request&, httplib::Response& res, Admission&) {
  res.set_header("Cache-Control", "max-age=3600");
  res.set_content(json_text(json{{"flags", quality_flags_json()}}), "application/json");
}

void get_current(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission&) {
  auto s = api.snapshots.load();
  // The table's readiness check answers before the first minute; a snapshot can only gain one.
  if (!s->minute) return problem(res, 503, "No minute yet", "the first minute has not been processed", req.path);
  res.set_content(current_json(*s), "application/json");
}

void get_profiles(ApiState& api, const httplib::Request&, httplib::Response& res, Admission&) {
  res.set_content(*api.profiles_document(api.snapshots.load()), "application/json");
}

void get_profile(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission&) {
  auto s = api.snapshots.load();
  for (const auto& p : s->profiles)
    if (p.name == req.matches[1]) return res.set_content(json_text(profile_json(p)), "application/json");
  problem(res, 404, "Unknown profile", "no profile named '" + std::string(req.matches[1]) + "'", req.path);
}

void get_profile_map_png(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission&) {
  profile_map(api, req, res, "png");
}

void get_profile_map_ply(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission&) {
  profile_map(api, req, res, "ply");
}

void get_history(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission&) {
  std::int64_t from = 0, to = 0;
  if (!range_of(api, req, res, from, to)) return;
  long limit = 1440, offset = 0;
  if (req.has_param("limit")) {
    auto v = parse_int(req.get_param_value("limit"));
    if (!v || *v < 1 || *v > api.options.max_history_rows)
      return problem(res, 400, "Bad parameter", "limit: an integer in [1, " + std::to_string(api.options.max_history_rows) + "]", req.path);
    limit = *v;
  }
  if (req.has_param("offset")) {
    auto v = parse_int(req.get_param_value("offset"));
    // Bounded so that offset + limit stays far inside the store's int: a larger offset once
    // wrapped to the first page (2^31) or a negative next_offset (2^63 - 1).
    constexpr long kMaxOffset = 1'000'000'000;  // some 1,900 years of minutes
    if (!v || *v < 0 || *v > kMaxOffset)
      return problem(res, 400, "Bad parameter", "offset: an integer in [0, " + std::to_string(kMaxOffset) + "]", req.path);
    offset = *v;
  }
  auto db = api.reader(res);
  if (!db) return;
  auto rows = db->minutes(from, to, static_cast<int>(limit) + 1, static_cast<int>(offset));
  const bool more = rows.size() > static_cast<std::size_t>(limit);
  if (more) rows.pop_back();
  json minutes = json::array();
  for (const auto& r : rows) minutes.push_back(minute_json(r));
  json j = {{"from", iso(from)}, {"to", iso(to)}, {"limit", limit}, {"offset", offset},
            {"count", rows.size()}, {"next_offset", more ? json(offset + limit) : json(nullptr)}, {"minutes", minutes}};
  res.set_content(json_text(j), "application/json");
}

void get_export_csv(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission& admission) {
  std::int64_t from = 0, to = 0;
  if (!range_of(api, req, res, from, to)) return;
  // Streamed a day of minutes at a time from its own read-only connection: a 400-day export
  // holds one page in memory, not 120 MB, and only a few run at once (the slot goes with the
  // content provider, so it is held until the last byte or the client's disconnect).
  if (!admission.enter(res)) return;
  auto db = api.reader(res);
  if (!db) return;
  auto shared = std::make_shared<store::Store>(std::move(*db));
  auto next = std::make_shared<std::int64_t>(from);
  res.set_header("Content-Disposition", "attachment; filename=\"uvdose-minutes.csv\"");
  res.set_chunked_content_provider(
      "text/csv",
      [shared, next, from, to, slot = admission.hold()](std::size_t, httplib::DataSink& sink) {
        std::ostringstream o;
        o.precision(17);
        if (*next == from)
          o << "time,status,flags,global,diffuse,direct_normal,reflected,uvi,e_b,e_d,e_r,e_g,zenith,azimuth\n";
        auto opt = [&](const std::optional<double>& v) {
          if (v) o << *v;
        };
        const std::int64_t page_end = std::min(to, *next + 86400);
        try {
          for (const auto& r : shared->minutes(*next, page_end, 1440 + 1, 0)) {
            o << iso(r.minute_utc_s) << ',' << store::to_string(r.status) << ',' << r.flags << ',';
            opt(r.global_wm2);
            o << ',';
            opt(r.diffuse_wm2);
            o << ',';
            opt(r.direct_normal_wm2);
            o << ',';
            opt(r.reflected_wm2);
            o << ',';
            opt(r.uvi);
            o << ',' << r.e_b_wm2 << ',' << r.e_d_wm2 << ',' << r.e_r_wm2 << ',' << r.e_g_wm2 << ',' << r.zenith_deg
              << ',' << r.azimuth_deg << '\n';
          }
        } catch (const store::SqliteError& e) {
          spdlog::warn("export: {}", e.what());
          return false;  // the client sees a cut stream, not a complete-looking file
        }
        const std::string text = o.str();
        if (!text.empty() && !sink.write(text.data(), text.size())) return false;
        *next = page_end;
        if (*next >= to) sink.done();
        return true;
      });
}

void get_daily(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission&) {
  auto s = api.snapshots.load();
  // Without a range, each profile's own today (its day follows its time zone, not the station's).
  std::map<std::string, std::string> today_of;
  for (const auto& p : s->profiles)
    if (!p.local_day.empty()) today_of[p.name] = p.local_day;
  const bool own_today = !req.has_param("from") && !req.has_param("to");
  std::string from, to;
  if (own_today && !today_of.empty()) {
    from = to = today_of.begin()->second;
    for (const auto& [name, day] : today_of) {
      from = std::min(from, day);
      to = std::max(to, day);
    }
  } else {
    from = req.has_param("from") ? req.get_param_value("from") : "";
    to = req.has_param("to") ? req.get_param_value("to") : from;
    if (from.empty()) from = to;
  }
  if (from.empty()) from = to = date::format("%F", floor<days>(system_clock::now()));
  if (!valid_day(from)) return problem(res, 400, "Bad parameter", "from: expected YYYY-MM-DD", req.path);
  if (!valid_day(to)) return problem(res, 400, "Bad parameter", "to: expected YYYY-MM-DD", req.path);
  if (to < from) return problem(res, 400, "Bad range", "to must not be before from", req.path);
  if (day_number(to) - day_number(from) >= api.options.max_range_days)
    return problem(res, 400, "Range too large", "at most " + std::to_string(api.options.max_range_days) + " days", req.path);
  const std::string profile = req.has_param("profile") ? req.get_param_value("profile") : "";
  if (!profile.empty()) {
    bool known = false;
    for (const auto& p : s->profiles) known = known || p.name == profile;
    if (!known) return problem(res, 404, "Unknown profile", "no profile named '" + profile + "'", req.path);
  }
  auto db = api.reader(res);
  if (!db) return;
  json rows = json::array();
  for (const auto& d : db->doses_range(from, to)) {
    if (!profile.empty() && d.profile != profile) continue;
    if (own_today && today_of.contains(d.profile) && today_of[d.profile] != d.local_day) continue;
    rows.push_back({{"profile", d.profile}, {"zone", d.zone}, {"local_day", d.local_day}, {"timezone", d.timezone},
                    {"direct_jm2", d.direct_jm2}, {"diffuse_jm2", d.diffuse_jm2}, {"reflected_jm2", d.reflected_jm2},
                    {"total_jm2", d.total_jm2}, {"max_total_jm2", d.max_total_jm2}, {"sed", d.total_jm2 / 100.0},
                    {"ambient_outdoor_jm2", d.ambient_outdoor_jm2 ? json(*d.ambient_outdoor_jm2) : json(nullptr)},
                    {"ambient_day_jm2", d.ambient_day_jm2 ? json(*d.ambient_day_jm2) : json(nullptr)},
                    {"exposure_ratio", exposure_ratio_json(d.total_jm2, d.ambient_outdoor_jm2)},
                    // null in rows stored before schema 6: unknown, never 0
                    {"u_jm2", d.u_jm2 ? json(*d.u_jm2) : json(nullptr)},
                    {"U95_jm2", d.U95_jm2 ? json(*d.U95_jm2) : json(nullptr)}});
  }
  res.set_content(json_text(json{{"from", from}, {"to", to}, {"doses", rows}}), "application/json");
}

void get_events(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission& admission) {
  std::uint64_t after = api.events.latest_sequence();
  const std::string last_id = req.get_header_value("Last-Event-ID");
  if (!last_id.empty()) {
    auto id = parse_int(last_id);
    if (!id) return problem(res, 400, "Bad Last-Event-ID", "expected the minute timestamp of an event", req.path);
    after = api.events.sequence_after_id(*id);
  }
  // The slot is taken here and held by the content provider: exactly max_event_streams streams
  // are open at most, from the handler to the stream's end.
  if (!admission.enter(res)) return;
  res.set_header("Cache-Control", "no-cache");
  res.set_header("X-Accel-Buffering", "no");
  auto cursor = std::make_shared<std::uint64_t>(after);
  auto first = std::make_shared<bool>(true);
  ApiState* state = &api;
  res.set_chunked_content_provider(
      "text/event-stream", [state, cursor, first, slot = admission.hold()](std::size_t, httplib::DataSink& sink) {
        if (*first) {
          *first = false;
          const std::string hello = "retry: 5000\n: uvdose event stream\n\n";
          return sink.write(hello.data(), hello.size());
        }
        auto batch = state->events.next(*cursor, std::chrono::seconds(15));
        if (state->events.is_shut_down()) {
          sink.done();
          return false;
        }
        std::string out;
        if (batch.empty()) out = ": keep-alive\n\n";
        for (const auto& e : batch) {
          out += "id: " + std::to_string(e.id) + "\nevent: " + e.type + "\ndata: " + e.data + "\n\n";
          *cursor = e.sequence;
        }
        return sink.write(out.data(), out.size());
      });
}

void get_metrics(ApiState& api, const httplib::Request&, httplib::Response& res, Admission&) {
  res.set_content(metrics_text(*api.snapshots.load(), kVersion), "text/plain; version=0.0.4; charset=utf-8");
}

}  // namespace uvdose::http
