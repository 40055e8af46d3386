// The /api/v1 resources (status, current, profiles and their maps, history, CSV export, daily
// doses, alerts, the event stream, metrics) as named handlers, and the state they share. Which
// route calls which handler, with what access and limits, is route_table.cpp's table.
#pragma once

#include <atomic>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>

#include "daemon/http/body_cache.hpp"
#include "daemon/http/event_broker.hpp"
#include "daemon/http/http_server.hpp"
#include "daemon/http/route_table.hpp"
#include "daemon/loop/snapshot.hpp"
#include "store/store.hpp"

namespace httplib {
class Server;
struct Request;
struct Response;
}  // namespace httplib

namespace uvdose::http {

// What the handlers share for the server's lifetime; owned by HttpServer, which outlives every
// request (it stops the server before it goes).
struct ApiState {
  ApiState(ServerOptions o, daemon::SnapshotBox& s, EventBroker& e, MapRenderer r)
      : options(std::move(o)), snapshots(s), events(e), renderer(std::move(r)) {}

  ServerOptions options;
  daemon::SnapshotBox& snapshots;
  EventBroker& events;
  MapRenderer renderer;
  std::atomic<int> streams{0};  // open /api/v1/events streams (Admission, cost class stream)
  std::atomic<int> exports{0};  // CSV exports being streamed (Admission, cost class export_csv)
  BodyCache bodies;             // the 3D viewer's documents and the replay engines
  mutable std::mutex token_mutex;  // guards options.http.token (a reload changes it)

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

  // /snapshot.png, rendered once per minute (held while it renders, so that a burst of
  // publishers at the turn of a minute renders it once).
  std::mutex snapshot_png_mutex;
  std::int64_t snapshot_png_minute = std::numeric_limits<std::int64_t>::min();
  std::shared_ptr<const std::string> snapshot_png;

  std::shared_ptr<const std::string> profiles_document(const std::shared_ptr<const daemon::Snapshot>& s);
  // `kind` is a PNG view ("front", ...) or "ply"; `scale` names the colour scale ("profile" or
  // "shared", part of the cache key: two pictures per view at most) whose top is scale_max_jm2.
  std::string cached_map(const daemon::Snapshot& s, const std::string& profile, const std::string& kind,
                         const std::string& scale, double scale_max_jm2);

  // The request carries the token: Authorization: Bearer, or (for reads, when `cookie_ok`) the
  // dashboard's uvdose_token cookie. Never in the URL (URLs are logged and kept in histories),
  // and never with no token set. Compared in constant time.
  bool authorized(const httplib::Request& req, bool cookie_ok = true) const;
  // A reload rotates the token at once: the old one stops working with the next request.
  void set_token(std::string token);
  std::string token() const;
  // Off loopback every request needs the token; on loopback only writes do.
  bool readable(const httplib::Request& req) const;

  // A read-only connection of this request's own; empty after answering 503 when the database
  // cannot be opened.
  std::optional<store::Store> reader(httplib::Response& res);
};

// The handlers, one per row of the route table (route_table.cpp); each is called after its
// row's access and readiness checks, and enters its cost class's limit through `admission`.
// api_routes.cpp: the station, the snapshot's views, the archive's minutes, maps, the stream.
void get_status(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission& admission);
void get_openapi(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission& admission);
void get_quality_flags(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission& admission);
void get_current(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission& admission);
void get_profiles(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission& admission);
void get_profile(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission& admission);
void get_profile_map_png(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission& admission);
void get_profile_map_ply(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission& admission);
void get_history(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission& admission);
void get_export_csv(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission& admission);
void get_daily(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission& admission);
void get_events(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission& admission);
void get_metrics(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission& admission);
// snapshot_png.cpp's picture: the station's static image for publishing.
void get_snapshot_png(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission& admission);
// alert_routes.cpp: the alert list (active ones grouped by rule) and acknowledging.
void get_alerts(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission& admission);
void post_alert_acknowledge(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission& admission);
void post_alerts_acknowledge(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission& admission);
// body_routes.cpp: the 3D viewer's body and doses of a profile, live or replayed.
void get_profile_mesh(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission& admission);
void get_profile_day_doses(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission& admission);
void get_profile_vertex_doses(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission& admission);
// history_routes.cpp: the history views' station summary per local day.
void get_station_days(ApiState& api, const httplib::Request& req, httplib::Response& res, Admission& admission);

// A decimal integer that fills the whole text (common/parse_number.hpp: a sign allowed, no blanks),
// or empty (trailing bytes, blanks, overflow).
std::optional<long> parse_int(const std::string& text);

}  // namespace uvdose::http
