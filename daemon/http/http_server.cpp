// HttpServer: routes, problem-details errors, the event stream, metrics and static files.
#include "daemon/http/http_server.hpp"

#include <date/date.h>
#include <httplib.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <sys/resource.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>

#include "daemon/store/store.hpp"
#include "daemon/version.hpp"
#include "engine/common/time.hpp"

namespace uvdose::http {
namespace {

using json = nlohmann::json;
using namespace std::chrono;

// A thread pool whose queue is bounded: when every worker is busy and the queue is full, the
// accept loop waits (backpressure) instead of piling up connections without limit.
class BoundedPool final : public httplib::TaskQueue {
 public:
  BoundedPool(std::size_t threads, std::size_t max_queued) : max_queued_(max_queued) {
    for (std::size_t i = 0; i < threads; ++i)
      workers_.emplace_back([this] {
        // Workers run at a lower priority (nice +10) than the minute loop and the instrument
        // pollers: when clients keep both cores busy, the scheduler still gives the loop the CPU
        // it needs, so load slows answers down but never costs a minute. Best effort: a failure
        // only means equal priority.
        setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), 10);
        work();
      });
  }
  void enqueue(std::function<void()> fn) override {
    std::unique_lock lock(mutex_);
    space_.wait(lock, [&] { return jobs_.size() < max_queued_ || shutdown_; });
    jobs_.push_back(std::move(fn));
    lock.unlock();
    ready_.notify_one();
  }
  void shutdown() override {
    {
      std::lock_guard lock(mutex_);
      shutdown_ = true;
    }
    ready_.notify_all();
    space_.notify_all();
    for (auto& t : workers_) t.join();
  }

 private:
  void work() {
    for (;;) {
      std::function<void()> fn;
      {
        std::unique_lock lock(mutex_);
        ready_.wait(lock, [&] { return !jobs_.empty() || shutdown_; });
        if (jobs_.empty()) return;
        fn = std::move(jobs_.front());
        jobs_.pop_front();
      }
      space_.notify_one();
      fn();
    }
  }
  std::size_t max_queued_;
  std::mutex mutex_;
  std::condition_variable ready_, space_;
  std::deque<std::function<void()>> jobs_;
  std::vector<std::thread> workers_;
  bool shutdown_ = false;
};

void problem(httplib::Response& res, int status, const std::string& title, const std::string& detail,
             const std::string& instance = "") {
  json j = {{"type", "about:blank"}, {"title", title}, {"status", status}, {"detail", detail}};
  if (!instance.empty()) j["instance"] = instance;
  res.status = status;
  res.set_content(j.dump(), "application/problem+json");
}

std::string iso(std::int64_t unix_s) { return format_iso8601(UtcMillis(seconds(unix_s))); }

json optional_number(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

json minute_json(const store::MinuteRow& m) {
  return {{"time", iso(m.minute_utc_s)},
          {"minute_utc_s", m.minute_utc_s},
          {"status", m.status},
          {"flags", m.flags},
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
          {"sun", {{"zenith_deg", m.zenith_deg}, {"azimuth_deg", m.azimuth_deg}, {"elevation_deg", m.elevation_deg}}}};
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
                     {"rate_jm2_per_min", z.rate_jm2_per_min},
                     {"thresholds", thresholds}});
  }
  return {{"name", p.name},     {"description", p.description}, {"skin_type", p.skin_type}, {"med_jm2", p.med_jm2},
          {"local_day", p.local_day}, {"outdoors", p.outdoors},   {"period", p.period},       {"zones", zones}};
}

json alert_json(const store::AlertRow& a) {
  return {{"id", a.id},       {"time", iso(a.time_utc_s)}, {"rule", a.rule},   {"kind", a.kind},
          {"profile", a.profile}, {"zone", a.zone},        {"local_day", a.local_day}, {"value", a.value},
          {"threshold", a.threshold}, {"message", a.message}, {"acknowledged", a.acknowledged}};
}

std::string escape_label(const std::string& v) {
  std::string out;
  for (char c : v) {
    if (c == '\\') out += "\\\\";
    else if (c == '"') out += "\\\"";
    else if (c == '\n') out += "\\n";
    else out += c;
  }
  return out;
}

// Parses an ISO 8601 instant, or a plain date (its UTC midnight).
std::optional<std::int64_t> parse_instant(const std::string& text) {
  if (auto p = parse_iso8601(text)) return duration_cast<seconds>(p->utc.time_since_epoch()).count();
  if (auto day = parse_iso_day(text)) return duration_cast<seconds>(day->time_since_epoch()).count();
  return std::nullopt;
}

bool valid_day(const std::string& text) { return parse_iso_day(text).has_value(); }

std::optional<long> parse_int(const std::string& text) {
  try {
    std::size_t used = 0;
    long v = std::stol(text, &used);
    if (used != text.size()) return std::nullopt;
    return v;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

}  // namespace

std::string current_json(const daemon::Snapshot& s) {
  json j = s.minute ? minute_json(*s.minute) : json(nullptr);
  return j.dump();
}

std::string minute_event_json(const daemon::Snapshot& s) {
  json profiles = json::array();
  for (const auto& p : s.profiles) profiles.push_back(profile_json(p));
  json j = {{"minute", s.minute ? minute_json(*s.minute) : json(nullptr)}, {"profiles", profiles}};
  return j.dump();
}

namespace {
// A sample value in the exposition format: the shortest text that reads back to the same double
// (so bucket bounds print as le="0.005", not 0.0050000000000000001), and Prometheus' spelling
// of the non-finite values.
std::string sample_value(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "+Inf" : "-Inf";
  char buf[32];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc{} ? std::string(buf, end) : std::string("NaN");
}
}  // namespace

std::string metrics_text(const daemon::Snapshot& s, const std::string& version) {
  std::ostringstream o;
  // Every double goes through sample_value; integers (counts, timestamps) print exactly as they are.
  const auto num = [](double v) { return sample_value(v); };
  auto head = [&](const char* name, const char* type, const char* help) {
    o << "# HELP " << name << ' ' << help << "\n# TYPE " << name << ' ' << type << "\n";
  };
  head("uvdose_build_info", "gauge", "Build of uvdosed (always 1).");
  o << "uvdose_build_info{version=\"" << escape_label(version) << "\"} 1\n";
  if (s.minute && s.minute->uvi) {
    head("uvdose_uv_index", "gauge", "UV index of the last minute (40 m2/W times global erythemal irradiance).");
    o << "uvdose_uv_index " << num(*s.minute->uvi) << "\n";
  }
  if (s.minute) {
    head("uvdose_erythemal_irradiance_watts_per_square_meter", "gauge",
         "Erythemally weighted irradiance components of the last minute.");
    const auto& m = *s.minute;
    for (auto [component, value] : {std::pair{"global", m.e_g_wm2}, std::pair{"direct_normal", m.e_b_wm2},
                                    std::pair{"diffuse", m.e_d_wm2}, std::pair{"reflected", m.e_r_wm2}}) {
      o << "uvdose_erythemal_irradiance_watts_per_square_meter{component=\"" << component << "\"} " << num(value) << "\n";
    }
    head("uvdose_last_minute_timestamp_seconds", "gauge", "Start of the last processed minute (unix time).");
    o << "uvdose_last_minute_timestamp_seconds " << m.minute_utc_s << "\n";
  }
  head("uvdose_dose_joules_per_square_meter", "gauge", "Erythemal dose accumulated today per profile and zone.");
  for (const auto& p : s.profiles)
    for (const auto& z : p.zones)
      o << "uvdose_dose_joules_per_square_meter{profile=\"" << escape_label(p.name) << "\",zone=\""
        << escape_label(z.zone) << "\"} " << num(z.total_jm2) << "\n";
  head("uvdose_instrument_up", "gauge", "1 when the instrument's last poll gave at least one good channel.");
  for (const auto& i : s.instruments) o << "uvdose_instrument_up{instrument=\"" << escape_label(i.name) << "\"} " << (i.up ? 1 : 0) << "\n";
  head("uvdose_instrument_errors_total", "counter", "Channel faults of each instrument by kind.");
  for (const auto& i : s.instruments)
    for (const auto& [kind, n] : i.errors_total)
      o << "uvdose_instrument_errors_total{instrument=\"" << escape_label(i.name) << "\",kind=\"" << escape_label(kind)
        << "\"} " << n << "\n";
  head("uvdose_loop_duration_seconds", "histogram", "CPU-bound work of one minute's loop iteration.");
  for (std::size_t b = 0; b < daemon::Snapshot::kLoopBucketsS.size(); ++b)
    o << "uvdose_loop_duration_seconds_bucket{le=\"" << num(daemon::Snapshot::kLoopBucketsS[b]) << "\"} "
      << s.loop_duration_bucket_counts[b] << "\n";
  o << "uvdose_loop_duration_seconds_bucket{le=\"+Inf\"} " << s.loop_duration_count << "\n";
  o << "uvdose_loop_duration_seconds_sum " << num(s.loop_duration_sum_s) << "\n";
  o << "uvdose_loop_duration_seconds_count " << s.loop_duration_count << "\n";
  head("uvdose_alerts_total", "counter", "Alerts fired since the daemon started.");
  o << "uvdose_alerts_total " << s.alerts_total << "\n";
  // Named after records, not "minutes": Prometheus' linter wants time quantities in seconds, and
  // these are counts of minute records.
  head("uvdose_minute_records_missing_total", "counter", "Minute records without a usable measurement since start.");
  o << "uvdose_minute_records_missing_total " << s.minutes_missing << "\n";
  head("uvdose_database_pending_records", "gauge", "Minute records held in memory while the database refuses writes.");
  o << "uvdose_database_pending_records " << s.pending_commits << "\n";
  return o.str();
}

struct HttpServer::Impl {
  ServerOptions options;
  daemon::SnapshotBox& snapshots;
  EventBroker& events;
  MapRenderer renderer;
  httplib::Server server;
  std::atomic<int> streams{0};
  // Mannequin pictures, cached per profile and view for the minute they show. Rendering is the
  // one expensive thing a client can ask for, so it is bounded: one render per picture at a time
  // (when a minute arrives and many clients ask at once, one renders and the others wait for it),
  // and one render in the whole server at a time (render_gate). A client that would have to wait
  // for a render while an older picture exists gets that one (a minute old) straight away.
  struct MapEntry {
    std::mutex render_mutex;  // held while this picture renders
    std::mutex value_mutex;   // guards minute and bytes
    std::int64_t minute = std::numeric_limits<std::int64_t>::min();
    std::shared_ptr<const std::string> bytes;
  };
  std::mutex map_mutex;  // guards map_cache itself (entries are never removed)
  std::map<std::string, std::unique_ptr<MapEntry>> map_cache;
  std::mutex render_gate;

  // The profiles document changes once a minute but is asked for by every dashboard and poller:
  // serialise it once per snapshot. The snapshot is held, so its address cannot be reused.
  std::mutex profiles_mutex;
  std::shared_ptr<const daemon::Snapshot> profiles_of;
  std::shared_ptr<const std::string> profiles_text;

  std::shared_ptr<const std::string> profiles_document(const std::shared_ptr<const daemon::Snapshot>& s) {
    {
      std::lock_guard lock(profiles_mutex);
      if (profiles_of == s) return profiles_text;
    }
    json list = json::array();
    for (const auto& p : s->profiles) list.push_back(profile_json(p));
    auto text = std::make_shared<const std::string>(json{{"profiles", list}}.dump());
    std::lock_guard lock(profiles_mutex);
    profiles_of = s;
    profiles_text = text;
    return text;
  }

  Impl(ServerOptions o, daemon::SnapshotBox& s, EventBroker& e, MapRenderer r)
      : options(std::move(o)), snapshots(s), events(e), renderer(std::move(r)) {}

  bool authorized(const httplib::Request& req) const {
    const auto& token = options.http.token;
    if (token.empty()) return false;
    if (req.get_header_value("Authorization") == "Bearer " + token) return true;
    return req.has_param("token") && req.get_param_value("token") == token;
  }
  // Off loopback every request needs the token; on loopback only writes do.
  bool readable(const httplib::Request& req) const {
    const auto& b = options.http.bind;
    const bool loopback = b == "127.0.0.1" || b == "::1" || b == "localhost";
    return loopback || authorized(req);
  }

  std::optional<store::Store> reader(httplib::Response& res) {
    auto s = store::Store::open_read_only(options.database_path);
    if (!s) {
      problem(res, 503, "Database unavailable", s.message());
      return std::nullopt;
    }
    return std::move(*s);
  }

  std::string cached_map(const daemon::Snapshot& s, const std::string& profile, const std::string& kind) {
    const std::int64_t minute = s.minute ? s.minute->minute_utc_s : -1;
    const std::string key = profile + "/" + kind;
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
                                                                   : renderer.png(s, profile, kind));
    std::lock_guard lock(entry->value_mutex);
    // A newer minute may have been rendered by a request that took the lock first: keep it.
    if (entry->minute < minute || !entry->bytes) {
      entry->minute = minute;
      entry->bytes = bytes;
    }
    return *entry->bytes;
  }
};

HttpServer::HttpServer(ServerOptions options, daemon::SnapshotBox& snapshots, EventBroker& events, MapRenderer renderer)
    : impl_(std::make_unique<Impl>(std::move(options), snapshots, events, std::move(renderer))) {
  routes();
}

HttpServer::~HttpServer() { stop(); }

void HttpServer::routes() {
  auto& svr = impl_->server;
  Impl* impl = impl_.get();
  const std::size_t threads = static_cast<std::size_t>(impl->options.http.threads + impl->options.max_event_streams);
  svr.new_task_queue = [threads] { return new BoundedPool(threads, 4 * threads); };
  svr.set_read_timeout(5, 0);
  svr.set_write_timeout(5, 0);
  svr.set_keep_alive_timeout(5);
  svr.set_payload_max_length(64 * 1024);

  svr.set_pre_routing_handler([impl](const httplib::Request& req, httplib::Response& res) {
    const bool api = req.path.rfind("/api/", 0) == 0 || req.path == "/metrics";
    if (api && !impl->readable(req)) {
      problem(res, 401, "Unauthorized", "this server needs the access token (Authorization: Bearer ...)", req.path);
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  svr.set_exception_handler([](const httplib::Request& req, httplib::Response& res, std::exception_ptr ep) {
    std::string what = "internal error";
    try {
      std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    spdlog::error("http {} {}: {}", req.method, req.path, what);
    problem(res, 500, "Internal Server Error", what, req.path);
  });
  svr.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) return;
    const int status = res.status;
    problem(res, status, status == 404 ? "Not Found" : status == 405 ? "Method Not Allowed" : "Request Error",
            "no resource here for " + req.method + " " + req.path,
            req.path);
  });

  svr.Get("/api/v1/status", [impl](const httplib::Request&, httplib::Response& res) {
    auto s = impl->snapshots.load();
    json instruments = json::array();
    for (const auto& i : s->instruments) {
      instruments.push_back({{"name", i.name},
                             {"up", i.up},
                             {"last_ok", i.last_ok ? json(format_iso8601(*i.last_ok)) : json(nullptr)},
                             {"polls_total", i.polls_total},
                             {"errors_total", i.errors_total}});
    }
    json j = {{"station",
               {{"name", s->station_name},
                {"latitude_deg", s->latitude_deg},
                {"longitude_deg", s->longitude_deg},
                {"elevation_m", s->elevation_m},
                {"timezone", s->timezone}}},
              {"version", kVersion},
              {"uptime_s", duration_cast<seconds>(system_clock::now() - s->started_at).count()},
              {"last_minute", s->minute ? json(iso(s->minute->minute_utc_s)) : json(nullptr)},
              {"minutes_processed", s->minutes_processed},
              {"minutes_missing", s->minutes_missing},
              {"instruments", instruments},
              {"database", {{"pending_minutes", s->pending_commits}, {"error", s->database_error}}}};
    res.set_content(j.dump(), "application/json");
  });

  svr.Get("/api/v1/current", [impl](const httplib::Request& req, httplib::Response& res) {
    auto s = impl->snapshots.load();
    if (!s->minute) return problem(res, 503, "No minute yet", "the first minute has not been processed", req.path);
    res.set_content(current_json(*s), "application/json");
  });

  svr.Get("/api/v1/profiles", [impl](const httplib::Request&, httplib::Response& res) {
    res.set_content(*impl->profiles_document(impl->snapshots.load()), "application/json");
  });

  svr.Get(R"(/api/v1/profiles/([^/]+))", [impl](const httplib::Request& req, httplib::Response& res) {
    auto s = impl->snapshots.load();
    for (const auto& p : s->profiles)
      if (p.name == req.matches[1]) return res.set_content(profile_json(p).dump(), "application/json");
    problem(res, 404, "Unknown profile", "no profile named '" + std::string(req.matches[1]) + "'", req.path);
  });

  svr.Get(R"(/api/v1/profiles/([^/]+)/map\.(png|ply))", [impl](const httplib::Request& req, httplib::Response& res) {
    auto s = impl->snapshots.load();
    const std::string name = req.matches[1], format = req.matches[2];
    bool known = false;
    for (const auto& p : s->profiles) known = known || p.name == name;
    if (!known) return problem(res, 404, "Unknown profile", "no profile named '" + name + "'", req.path);
    std::string view = req.has_param("view") ? req.get_param_value("view") : "front";
    if (format == "png" && view != "front" && view != "back" && view != "left" && view != "right" && view != "top")
      return problem(res, 400, "Bad view", "view must be front, back, left, right or top", req.path);
    if ((format == "png" && !impl->renderer.png) || (format == "ply" && !impl->renderer.ply))
      return problem(res, 501, "Not available", "this build has no mannequin renderer", req.path);
    std::string bytes = impl->cached_map(*s, name, format == "ply" ? "ply" : view);
    if (bytes.empty()) return problem(res, 503, "No map yet", "the profile has no dose map yet", req.path);
    res.set_header("Cache-Control", "max-age=30");
    res.set_content(bytes, format == "png" ? "image/png" : "application/octet-stream");
  });

  auto range = [impl](const httplib::Request& req, httplib::Response& res, std::int64_t& from, std::int64_t& to) {
    auto from_p = req.has_param("from") ? parse_instant(req.get_param_value("from")) : std::nullopt;
    auto to_p = req.has_param("to") ? parse_instant(req.get_param_value("to")) : std::nullopt;
    if (req.has_param("from") && !from_p) return problem(res, 400, "Bad parameter", "from: not an ISO 8601 time or date", req.path), false;
    if (req.has_param("to") && !to_p) return problem(res, 400, "Bad parameter", "to: not an ISO 8601 time or date", req.path), false;
    auto s = impl->snapshots.load();
    const std::int64_t now = s->minute ? s->minute->minute_utc_s + 60 : duration_cast<seconds>(system_clock::now().time_since_epoch()).count();
    to = to_p.value_or(now);
    from = from_p.value_or(to - 86400);
    if (to <= from) return problem(res, 400, "Bad range", "to must be after from", req.path), false;
    if (to - from > std::int64_t{impl->options.max_range_days} * 86400)
      return problem(res, 400, "Range too large", "at most " + std::to_string(impl->options.max_range_days) + " days", req.path), false;
    return true;
  };

  svr.Get("/api/v1/history", [impl, range](const httplib::Request& req, httplib::Response& res) {
    std::int64_t from = 0, to = 0;
    if (!range(req, res, from, to)) return;
    long limit = 1440, offset = 0;
    if (req.has_param("limit")) {
      auto v = parse_int(req.get_param_value("limit"));
      if (!v || *v < 1 || *v > impl->options.max_history_rows)
        return problem(res, 400, "Bad parameter", "limit: an integer in [1, " + std::to_string(impl->options.max_history_rows) + "]", req.path);
      limit = *v;
    }
    if (req.has_param("offset")) {
      auto v = parse_int(req.get_param_value("offset"));
      if (!v || *v < 0) return problem(res, 400, "Bad parameter", "offset: a non-negative integer", req.path);
      offset = *v;
    }
    auto db = impl->reader(res);
    if (!db) return;
    auto rows = db->minutes(from, to, static_cast<int>(limit) + 1, static_cast<int>(offset));
    const bool more = rows.size() > static_cast<std::size_t>(limit);
    if (more) rows.pop_back();
    json minutes = json::array();
    for (const auto& r : rows) minutes.push_back(minute_json(r));
    json j = {{"from", iso(from)}, {"to", iso(to)}, {"limit", limit}, {"offset", offset},
              {"count", rows.size()}, {"next_offset", more ? json(offset + limit) : json(nullptr)}, {"minutes", minutes}};
    res.set_content(j.dump(), "application/json");
  });

  svr.Get("/api/v1/export.csv", [impl, range](const httplib::Request& req, httplib::Response& res) {
    std::int64_t from = 0, to = 0;
    if (!range(req, res, from, to)) return;
    auto db = impl->reader(res);
    if (!db) return;
    std::ostringstream o;
    o.precision(17);
    o << "time,status,flags,global,diffuse,direct_normal,reflected,uvi,e_b,e_d,e_r,e_g,zenith,azimuth\n";
    auto opt = [&](const std::optional<double>& v) {
      if (v) o << *v;
    };
    for (const auto& r : db->minutes(from, to, 600000, 0)) {
      o << iso(r.minute_utc_s) << ',' << r.status << ',' << r.flags << ',';
      opt(r.global_wm2);
      o << ',';
      opt(r.diffuse_wm2);
      o << ',';
      opt(r.direct_normal_wm2);
      o << ',';
      opt(r.reflected_wm2);
      o << ',';
      opt(r.uvi);
      o << ',' << r.e_b_wm2 << ',' << r.e_d_wm2 << ',' << r.e_r_wm2 << ',' << r.e_g_wm2 << ',' << r.zenith_deg << ','
        << r.azimuth_deg << '\n';
    }
    res.set_header("Content-Disposition", "attachment; filename=\"uvdose-minutes.csv\"");
    res.set_content(o.str(), "text/csv");
  });

  svr.Get("/api/v1/daily", [impl](const httplib::Request& req, httplib::Response& res) {
    auto s = impl->snapshots.load();
    std::string today = s->profiles.empty() ? "" : s->profiles.front().local_day;
    std::string from = req.has_param("from") ? req.get_param_value("from") : today;
    std::string to = req.has_param("to") ? req.get_param_value("to") : from;
    if (from.empty()) from = to = date::format("%F", floor<days>(system_clock::now()));
    if (!valid_day(from)) return problem(res, 400, "Bad parameter", "from: expected YYYY-MM-DD", req.path);
    if (!valid_day(to)) return problem(res, 400, "Bad parameter", "to: expected YYYY-MM-DD", req.path);
    if (to < from) return problem(res, 400, "Bad range", "to must not be before from", req.path);
    const std::string profile = req.has_param("profile") ? req.get_param_value("profile") : "";
    if (!profile.empty()) {
      bool known = false;
      for (const auto& p : s->profiles) known = known || p.name == profile;
      if (!known) return problem(res, 404, "Unknown profile", "no profile named '" + profile + "'", req.path);
    }
    auto db = impl->reader(res);
    if (!db) return;
    json rows = json::array();
    for (const auto& d : db->doses_range(from, to)) {
      if (!profile.empty() && d.profile != profile) continue;
      rows.push_back({{"profile", d.profile}, {"zone", d.zone}, {"local_day", d.local_day},
                      {"direct_jm2", d.direct_jm2}, {"diffuse_jm2", d.diffuse_jm2}, {"reflected_jm2", d.reflected_jm2},
                      {"total_jm2", d.total_jm2}, {"max_total_jm2", d.max_total_jm2}, {"sed", d.total_jm2 / 100.0}});
    }
    res.set_content(json{{"from", from}, {"to", to}, {"doses", rows}}.dump(), "application/json");
  });

  svr.Get("/api/v1/alerts", [impl](const httplib::Request& req, httplib::Response& res) {
    long limit = 100;
    if (req.has_param("limit")) {
      auto v = parse_int(req.get_param_value("limit"));
      if (!v || *v < 1 || *v > 1000) return problem(res, 400, "Bad parameter", "limit: an integer in [1, 1000]", req.path);
      limit = *v;
    }
    const bool active = req.has_param("active") && req.get_param_value("active") != "0";
    auto db = impl->reader(res);
    if (!db) return;
    json list = json::array();
    for (const auto& a : db->alerts(static_cast<int>(limit), active)) list.push_back(alert_json(a));
    res.set_content(json{{"alerts", list}}.dump(), "application/json");
  });

  svr.Post(R"(/api/v1/alerts/([0-9]+)/acknowledge)", [impl](const httplib::Request& req, httplib::Response& res) {
    if (impl->options.http.token.empty())
      return problem(res, 403, "Forbidden", "acknowledging alerts needs http.token in the configuration", req.path);
    if (!impl->authorized(req)) return problem(res, 401, "Unauthorized", "Authorization: Bearer <token> required", req.path);
    auto id = parse_int(req.matches[1]);
    if (!id) return problem(res, 404, "Unknown alert", "no such alert", req.path);
    // A single-row update on its own connection: SQLite serialises it with the loop's writes.
    auto db = store::Store::attach(impl->options.database_path);
    if (!db) return problem(res, 503, "Database unavailable", db.message(), req.path);
    try {
      if (!db->acknowledge_alert(*id)) return problem(res, 404, "Unknown alert", "no alert " + std::to_string(*id), req.path);
    } catch (const store::SqliteError& e) {
      return problem(res, 503, "Database unavailable", e.what(), req.path);
    }
    res.set_content(json{{"id", *id}, {"acknowledged", true}}.dump(), "application/json");
  });

  svr.Get("/api/v1/events", [impl](const httplib::Request& req, httplib::Response& res) {
    if (impl->streams.load() >= impl->options.max_event_streams)
      return problem(res, 503, "Too many streams", "the event stream limit is reached; retry later", req.path);
    std::uint64_t after = impl->events.latest_sequence();
    const std::string last_id = req.get_header_value("Last-Event-ID");
    if (!last_id.empty()) {
      auto id = parse_int(last_id);
      if (!id) return problem(res, 400, "Bad Last-Event-ID", "expected the minute timestamp of an event", req.path);
      after = impl->events.sequence_after_id(*id);
    }
    impl->streams++;
    res.set_header("Cache-Control", "no-cache");
    res.set_header("X-Accel-Buffering", "no");
    auto cursor = std::make_shared<std::uint64_t>(after);
    auto first = std::make_shared<bool>(true);
    res.set_chunked_content_provider(
        "text/event-stream",
        [impl, cursor, first](std::size_t, httplib::DataSink& sink) {
          if (*first) {
            *first = false;
            const std::string hello = "retry: 5000\n: uvdose event stream\n\n";
            return sink.write(hello.data(), hello.size());
          }
          auto batch = impl->events.next(*cursor, std::chrono::seconds(15));
          if (impl->events.is_shut_down()) {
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
        },
        [impl](bool) { impl->streams--; });
  });

  svr.Get("/metrics", [impl](const httplib::Request&, httplib::Response& res) {
    res.set_content(metrics_text(*impl->snapshots.load(), kVersion), "text/plain; version=0.0.4; charset=utf-8");
  });

  if (!impl->options.static_dir.empty() && std::filesystem::is_directory(impl->options.static_dir)) {
    // set_mount_point refuses paths with "..", so nothing outside the directory is served.
    svr.set_mount_point("/", impl->options.static_dir);
  } else {
    svr.Get("/", [impl](const httplib::Request&, httplib::Response& res) {
      res.set_content("uvdosed: no dashboard files at '" + impl->options.static_dir + "'; the API is under /api/v1",
                      "text/plain");
    });
  }
}

Status HttpServer::start() {
  auto& svr = impl_->server;
  if (impl_->options.http.port == 0) {
    port_ = svr.bind_to_any_port(impl_->options.http.bind);
    if (port_ <= 0) return make_error("http: cannot bind " + impl_->options.http.bind);
  } else {
    if (!svr.bind_to_port(impl_->options.http.bind, impl_->options.http.port))
      return make_error("http: cannot bind " + impl_->options.http.bind + ":" + std::to_string(impl_->options.http.port));
    port_ = impl_->options.http.port;
  }
  thread_ = std::thread([this] { impl_->server.listen_after_bind(); });
  return Ok{};
}

void HttpServer::stop() {
  impl_->events.shutdown();
  impl_->server.stop();
  if (thread_.joinable()) thread_.join();
}

}  // namespace uvdose::http
