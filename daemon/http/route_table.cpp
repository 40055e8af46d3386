// The route table itself, and what is derived from it: the routes on httplib::Server, the access
// check, the readiness check, each cost class's limit (Admission) and the OpenAPI paths.
#include "daemon/http/route_table.hpp"

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <stdexcept>

#include "daemon/http/api_json.hpp"
#include "daemon/http/api_routes.hpp"
#include "daemon/http/openapi_document.hpp"  // generated from openapi.json

namespace uvdose::http {
namespace {

using json = nlohmann::json;

// One row per operation of the API. A new route is a row here, a named handler and its
// operation in openapi.json (route_table_test checks the document and this table both ways).
constexpr std::array kRoutes = {
    Route{"GET", "/api/v1/status", "/api/v1/status", get_status, Access::read, Cost::cheap, Needs::nothing},
    Route{"GET", "/api/v1/current", "/api/v1/current", get_current, Access::read, Cost::cheap, Needs::first_minute},
    Route{"GET", "/api/v1/quality-flags", "/api/v1/quality-flags", get_quality_flags, Access::read, Cost::cheap,
          Needs::nothing},
    Route{"GET", "/api/v1/profiles", "/api/v1/profiles", get_profiles, Access::read, Cost::cheap, Needs::nothing},
    Route{"GET", R"(/api/v1/profiles/([^/]+))", "/api/v1/profiles/{name}", get_profile, Access::read, Cost::cheap,
          Needs::nothing},
    Route{"GET", R"(/api/v1/profiles/([^/]+)/map\.png)", "/api/v1/profiles/{name}/map.png", get_profile_map_png,
          Access::read, Cost::cheap, Needs::first_minute},
    Route{"GET", R"(/api/v1/profiles/([^/]+)/map\.ply)", "/api/v1/profiles/{name}/map.ply", get_profile_map_ply,
          Access::read, Cost::cheap, Needs::first_minute},
    Route{"GET", R"(/api/v1/profiles/([^/]+)/mesh)", "/api/v1/profiles/{name}/mesh", get_profile_mesh, Access::read,
          Cost::cheap, Needs::first_minute},
    Route{"GET", R"(/api/v1/profiles/([^/]+)/day-doses)", "/api/v1/profiles/{name}/day-doses", get_profile_day_doses,
          Access::read, Cost::replay, Needs::first_minute},
    Route{"GET", R"(/api/v1/profiles/([^/]+)/vertex-doses)", "/api/v1/profiles/{name}/vertex-doses",
          get_profile_vertex_doses, Access::read, Cost::replay_if_minute, Needs::first_minute},
    Route{"GET", "/api/v1/history", "/api/v1/history", get_history, Access::read, Cost::cheap, Needs::nothing},
    Route{"GET", R"(/api/v1/export\.csv)", "/api/v1/export.csv", get_export_csv, Access::read, Cost::export_csv,
          Needs::nothing},
    Route{"GET", "/api/v1/daily", "/api/v1/daily", get_daily, Access::read, Cost::cheap, Needs::nothing},
    Route{"GET", "/api/v1/station-days", "/api/v1/station-days", get_station_days, Access::read, Cost::cheap,
          Needs::nothing},
    Route{"GET", "/api/v1/alerts", "/api/v1/alerts", get_alerts, Access::read, Cost::cheap, Needs::nothing},
    Route{"POST", "/api/v1/alerts/acknowledge", "/api/v1/alerts/acknowledge", post_alerts_acknowledge, Access::write,
          Cost::cheap, Needs::nothing},
    Route{"POST", R"(/api/v1/alerts/([0-9]{1,18})/acknowledge)", "/api/v1/alerts/{id}/acknowledge",
          post_alert_acknowledge, Access::write, Cost::cheap, Needs::nothing},
    Route{"GET", "/api/v1/events", "/api/v1/events", get_events, Access::read, Cost::stream, Needs::nothing},
    Route{"GET", R"(/api/v1/openapi\.json)", "/api/v1/openapi.json", get_openapi, Access::read, Cost::cheap,
          Needs::nothing},
    Route{"GET", "/metrics", "/metrics", get_metrics, Access::read, Cost::cheap, Needs::nothing},
    // Rendered once per minute and cached (ApiState::snapshot_png): cheap after the first request.
    Route{"GET", R"(/snapshot\.png)", "/snapshot.png", get_snapshot_png, Access::read, Cost::cheap, Needs::first_minute},
};

// A slot of a counted limit (exports, streams): given back when its last holder lets it go.
struct CountedSlot {
  explicit CountedSlot(std::atomic<int>& n) : in_use(n) {}
  ~CountedSlot() { in_use.fetch_sub(1); }
  std::atomic<int>& in_use;
};

// Takes a slot when fewer than `limit` are in use: the check and the increment are one atomic
// step, so no two requests can both take the last slot (the stream limit was once about twice
// its setting).
std::shared_ptr<const void> take_slot(std::atomic<int>& in_use, int limit) {
  int have = in_use.load();
  do {
    if (have >= limit) return nullptr;
  } while (!in_use.compare_exchange_weak(have, have + 1));
  return std::make_shared<const CountedSlot>(in_use);
}

void busy(httplib::Response& res, int retry_after_s, const std::string& title, const std::string& detail,
          const std::string& path) {
  res.set_header("Retry-After", std::to_string(retry_after_s));
  problem(res, 503, title, detail, path);
}

}  // namespace

std::string_view to_string(Access a) {
  switch (a) {
    case Access::public_access: return "public";
    case Access::read: return "read";
    case Access::write: return "write";
  }
  return "unknown";
}

std::string_view to_string(Cost c) {
  switch (c) {
    case Cost::cheap: return "cheap";
    case Cost::replay: return "replay";
    case Cost::replay_if_minute: return "replay_if_minute";
    case Cost::export_csv: return "export";
    case Cost::stream: return "stream";
  }
  return "unknown";
}

std::span<const Route> route_table() { return kRoutes; }

Cost cost_of(const Route& route, const httplib::Request& req) {
  if (route.cost == Cost::replay_if_minute) return req.has_param("minute") ? Cost::replay : Cost::cheap;
  return route.cost;
}

Admission::Admission(ApiState& api, Cost cost, std::string path) : api_(api), cost_(cost), path_(std::move(path)) {
  if (cost_ == Cost::replay_if_minute)
    throw std::logic_error("Admission of " + path_ + ": resolve replay_if_minute with cost_of first");
}

bool Admission::enter(httplib::Response& res) {
  if (slot_) return true;
  switch (cost_) {
    case Cost::cheap: {
      static const auto kFree = std::make_shared<const int>(0);  // nothing to give back
      slot_ = kFree;
      return true;
    }
    case Cost::replay:
      slot_ = api_.bodies.enter_replay();
      if (!slot_) busy(res, 2, "Replay busy", "another replay of a stored day is running; try again", path_);
      break;
    case Cost::export_csv:
      slot_ = take_slot(api_.exports, api_.options.max_concurrent_exports);
      if (!slot_)
        busy(res, 5, "Too many exports",
             "at most " + std::to_string(api_.options.max_concurrent_exports) + " exports at once; retry later", path_);
      break;
    case Cost::stream:
      slot_ = take_slot(api_.streams, api_.options.max_event_streams);
      if (!slot_)
        busy(res, 5, "Too many streams",
             "the event stream limit (" + std::to_string(api_.options.max_event_streams) + ") is reached; retry later",
             path_);
      break;
    case Cost::replay_if_minute:
      break;  // resolved in the constructor
  }
  return slot_ != nullptr;
}

bool check_access(const Route& route, const ApiState& api, const httplib::Request& req, httplib::Response& res) {
  if (route.access == Access::public_access) return true;
  if (!api.readable(req)) {
    problem(res, 401, "Unauthorized", "this server needs the access token (Authorization: Bearer ...)", req.path);
    return false;
  }
  if (route.access == Access::read) return true;
  if (api.token().empty()) {
    problem(res, 403, "Forbidden", "writes (acknowledging alerts) need http.token in the configuration", req.path);
    return false;
  }
  if (!api.authorized(req, /*cookie_ok=*/false)) {
    problem(res, 401, "Unauthorized", "Authorization: Bearer <token> required", req.path);
    return false;
  }
  return true;
}

bool check_ready(const Route& route, const ApiState& api, const httplib::Request& req, httplib::Response& res) {
  if (route.needs == Needs::nothing) return true;
  const auto s = api.snapshots.load();
  if (s->minute) return true;
  // The first minute is processed once its minute has passed on the station's clock: at most a
  // minute of it, which a virtual clock runs through `speed` times faster (and a second to spare).
  const double speed = s->clock_speed > 0 ? s->clock_speed : 1.0;
  const int retry_s = static_cast<int>(std::clamp(std::ceil(60.0 / speed) + 1.0, 1.0, 62.0));
  busy(res, retry_s, "No minute yet",
       "the first minute has not been processed; this resource needs its data (retry in " + std::to_string(retry_s) +
           " s)",
       req.path);
  return false;
}

void dispatch(const Route& route, ApiState& api, const httplib::Request& req, httplib::Response& res) {
  if (!check_access(route, api, req, res) || !check_ready(route, api, req, res)) return;
  Admission admission(api, cost_of(route, req), req.path);
  route.handler(api, req, res, admission);
  // A costly answer that never entered its limit escaped the limit: the handler is wrong.
  if (admission.cost() != Cost::cheap && !admission.entered() && res.status < 300)
    spdlog::error("http {} {}: answered without entering its {} limit", req.method, req.path, to_string(admission.cost()));
}

void install_routes(httplib::Server& svr, ApiState& api) {
  ApiState* state = &api;  // handlers keep the pointer: the state outlives the server's threads
  for (const Route& route : kRoutes) {
    const Route* row = &route;  // a row of the static table: lives as long as the program
    auto handler = [row, state](const httplib::Request& req, httplib::Response& res) { dispatch(*row, *state, req, res); };
    if (route.method == "GET")
      svr.Get(std::string(route.pattern), handler);
    else if (route.method == "POST")
      svr.Post(std::string(route.pattern), handler);
    else
      throw std::logic_error("route table: method " + std::string(route.method) + " of " + std::string(route.pattern));
  }
}

const std::string& openapi_document() {
  static const std::string document = [] {
    json doc = json::parse(kOpenApiDocument);
    const json& documented = doc.at("paths");
    json paths = json::object();
    for (const Route& route : kRoutes) {
      std::string method(route.method);
      for (auto& c : method) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      const std::string path(route.openapi_path);
      if (!documented.contains(path) || !documented[path].contains(method))
        throw std::logic_error("openapi.json documents no " + method + " " + path + " (a row of the route table)");
      json op = documented[path][method];
      op["x-uvdose-access"] = std::string(to_string(route.access));
      op["x-uvdose-cost"] = std::string(to_string(route.cost));
      op["x-uvdose-needs"] = route.needs == Needs::first_minute ? "first_minute" : "nothing";
      paths[path][method] = std::move(op);
    }
    doc["paths"] = std::move(paths);
    return json_text(doc);
  }();
  return document;
}

}  // namespace uvdose::http
