// Parsing of the uvdosed configuration: each table through the strict common TomlReader; instruments
// through the drivers' own parser; profiles through the engine's profile parser.
#include "station/daemon_config.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>

#include <algorithm>
#include <cctype>

#include <cmath>
#include <filesystem>
#include <set>
#include <variant>

#include "common/toml_reader.hpp"
#include "common/units.hpp"
#include "engine/visibility/sky_sampling.hpp"
#include "engine/geometry/body_zones.hpp"
#include "engine/geometry/mannequin.hpp"
#include "drivers/sim/uv_model.hpp"
#include "engine/sky/derive.hpp"

namespace uvdose::config {
namespace {

namespace fs = std::filesystem;

std::string resolve(const std::string& file, const std::string& path) {
  if (path.empty() || fs::path(path).is_absolute()) return path;
  return (fs::path(file).parent_path() / path).lexically_normal().string();
}

void parse_loop(TomlReader r, LoopSettings& s) {
  s.close_delay_ms = static_cast<int>(r.integer("close_delay_ms", s.close_delay_ms, 0, 30000));
  s.max_interpolation_gap_min = static_cast<int>(r.integer("max_interpolation_gap_min", s.max_interpolation_gap_min, 0, 60));
  s.max_backfill_missing_min = static_cast<int>(r.integer("max_backfill_missing_min", s.max_backfill_missing_min, 0, 525600));
  r.finish();
}

void parse_sky(TomlReader r, SkySettings& s) {
  s.albedo = r.number("albedo", s.albedo, 0, 1);
  s.albedo_uncertainty = r.number("albedo_uncertainty", s.albedo_uncertainty, 0, 1);
  s.mu_min = r.number("mu_min", s.mu_min, sky::kMuMinLowest, sky::kMuMinHighest);
  s.diffuse_fraction = r.optional_number("diffuse_fraction", 0, 1);
  if (auto ozone = r.optional_number("ozone_du", 100, 700)) s.ozone_du = *ozone;
  const std::string model = r.choice("model", std::string(sky::to_string(s.model)), {"isotropic", "brunger_hooper"});
  s.model = sky::parse_sky_model(model).value();  // the choice above admits only the names it parses
  r.finish();
}

// The lowest total ozone any instrument assumes (SkySettings::ozone_du when [sky] gives none):
// less ozone is more UV, so the widest bound of those the instruments stand for.
std::optional<double> lowest_instrument_ozone_du(const std::vector<drivers::InstrumentConfig>& instruments) {
  std::optional<double> lowest;
  auto take = [&](double du) { lowest = lowest ? std::min(*lowest, du) : du; };
  for (const auto& i : instruments) {
    // A simulated station's sky is its model's ozone; the calibration's default does not apply.
    if (i.simulated) take(drivers::sim::lowest_ozone_du(i.simulated->model));
    else std::visit([&](const auto& settings) { take(settings.common.ozone_du); }, i.settings);
  }
  return lowest;
}

void parse_engine(TomlReader r, EngineSettings& s, const std::string& file) {
  s.body = *geometry::parse_body_kind(r.choice("body", std::string(to_string(s.body)), geometry::body_kind_names()));
  s.resolution = r.string("resolution", std::string(geometry::default_resolution(s.body)));
  // Checked here, so that --check-config, the start and a reload refuse the same files.
  exposure::MannequinBodySettings check;
  check.body = s.body;
  check.resolution = s.resolution;
  if (auto v = exposure::check_body_settings(check); !v) r.fail("resolution", v.message());
  s.height_m = r.number("height_m", s.height_m, 1.0, 2.3);
  s.build = r.number("build", s.build, 0.6, 1.6);
  s.directions = static_cast<int>(r.integer("directions", s.directions, 4, 65536));
  s.ground_directions = static_cast<int>(r.integer("ground_directions", s.ground_directions, 0, 65536));
  s.threads = static_cast<int>(r.integer("threads", s.threads, 0, 256));
  s.cache_dir = resolve(file, r.string("cache_dir", ""));
  s.direct_table_step_deg = r.number("direct_table_step_deg", s.direct_table_step_deg, 0.0, 10.0);
  s.warm_direct_tables = r.boolean("warm_direct_tables", s.warm_direct_tables);
  r.finish();
}

void parse_storage(TomlReader r, StorageSettings& s, const std::string& file) {
  s.database = resolve(file, r.string("database", s.database));
  s.retention.raw_days = static_cast<int>(r.integer("retention_raw_days", s.retention.raw_days, 0, 36500));
  s.retention.minute_days = static_cast<int>(r.integer("retention_minute_days", s.retention.minute_days, 0, 36500));
  s.retention.outbox_days = static_cast<int>(r.integer("retention_outbox_days", s.retention.outbox_days, 0, 36500));
  s.busy_timeout_ms = static_cast<int>(r.integer("busy_timeout_ms", s.busy_timeout_ms, 0, 600000));
  s.state_checkpoint_min = static_cast<int>(r.integer("state_checkpoint_min", s.state_checkpoint_min, 1, 1440));
  s.spill_dir = resolve(file, r.string("spill_dir", ""));
  r.finish();
}

void parse_http(TomlReader r, HttpSettings& s, const std::string& file) {
  s.enabled = r.boolean("enabled", s.enabled);
  s.bind = r.string("bind", s.bind);
  s.port = static_cast<int>(r.integer("port", s.port, 0, 65535));
  s.token = r.string("token", s.token);
  s.threads = static_cast<int>(r.integer("threads", s.threads, 1, 256));
  s.static_dir = resolve(file, r.string("static_dir", ""));
  s.allowed_hosts.clear();
  for (std::string h : r.strings("allowed_hosts")) {
    std::transform(h.begin(), h.end(), h.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    const bool name_chars = !h.empty() && h.size() <= 253 && std::all_of(h.begin(), h.end(), [](unsigned char c) {
      return std::isalnum(c) || c == '.' || c == '-' || c == '[' || c == ']' || c == ':';
    });
    if (!name_chars) r.fail("allowed_hosts", "'" + h + "' is not a host name (letters, digits, '.' and '-'; no port)");
    s.allowed_hosts.push_back(std::move(h));
  }
  // A dotted quad must be an address: "999.1.1.1" passed the check and failed at start.
  const bool dotted_digits = !s.bind.empty() && std::all_of(s.bind.begin(), s.bind.end(), [](unsigned char c) {
    return std::isdigit(c) || c == '.';
  });
  in_addr bind_v4{};
  if (dotted_digits && ::inet_pton(AF_INET, s.bind.c_str(), &bind_v4) != 1)
    r.fail("bind", "'" + s.bind + "' is not an IPv4 address");
  // A token is a secret: blank or short ones are refused wherever the server binds.
  if (!s.token.empty() && !usable_token(s.token))
    r.fail("token", "a token needs at least 16 characters and no spaces");
  // Anything but loopback is reachable from the network: refuse it without a token.
  if (!is_loopback_bind(s.bind) && s.token.empty())
    r.fail("bind", "binding " + s.bind + " requires http.token (at least 16 characters)");
  r.finish();
}

}  // namespace

bool is_loopback_bind(const std::string& host) {
  if (host == "localhost") return true;
  in_addr v4{};
  if (::inet_pton(AF_INET, host.c_str(), &v4) == 1) return (ntohl(v4.s_addr) >> 24) == 127;  // 127.0.0.0/8
  in6_addr v6{};
  if (::inet_pton(AF_INET6, host.c_str(), &v6) == 1) return IN6_IS_ADDR_LOOPBACK(&v6);
  return false;  // a host name other than localhost may resolve anywhere
}

bool host_allowed(const HttpSettings& http, std::string_view host_header) {
  if (host_header.empty() || !is_loopback_bind(http.bind)) return true;
  std::string host(host_header);
  std::transform(host.begin(), host.end(), host.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (host.front() == '[') {  // [v6] or [v6]:port
    const auto close = host.find(']');
    if (close == std::string::npos) return false;
    const std::string rest = host.substr(close + 1);
    if (!rest.empty() && (rest[0] != ':' || rest.find_first_not_of("0123456789", 1) != std::string::npos)) return false;
    host = host.substr(1, close - 1);
  } else if (const auto colon = host.rfind(':'); colon != std::string::npos) {
    if (host.find_first_not_of("0123456789", colon + 1) != std::string::npos) return false;
    host.resize(colon);
  }
  if (!host.empty() && host.back() == '.') host.pop_back();  // "localhost." is localhost
  if (is_loopback_bind(host)) return true;
  return std::find(http.allowed_hosts.begin(), http.allowed_hosts.end(), host) != http.allowed_hosts.end();
}

bool usable_token(const std::string& token) {
  if (token.size() < 16) return false;
  return std::none_of(token.begin(), token.end(), [](unsigned char c) { return std::isspace(c) || std::iscntrl(c); });
}

std::vector<std::string> keep_restart_keys(const DaemonConfig& running, DaemonConfig& next) {
  std::vector<std::string> keys;
  // One line per key that only a restart can change: named when it differs, then set back to
  // what runs, so the rest of the file can still be applied.
  const auto keep = [&](const char* key, auto member) {
    if (member(running) != member(next)) {
      keys.emplace_back(key);
      member(next) = member(running);
    }
  };
  keep("[http] enabled", [](auto& c) -> auto& { return c.http.enabled; });
  keep("[http] bind", [](auto& c) -> auto& { return c.http.bind; });
  keep("[http] port", [](auto& c) -> auto& { return c.http.port; });
  keep("[http] threads", [](auto& c) -> auto& { return c.http.threads; });
  keep("[http] static_dir", [](auto& c) -> auto& { return c.http.static_dir; });
  keep("[http] allowed_hosts", [](auto& c) -> auto& { return c.http.allowed_hosts; });
  keep("[engine] body", [](auto& c) -> auto& { return c.engine.body; });
  keep("[engine] resolution", [](auto& c) -> auto& { return c.engine.resolution; });
  keep("[engine] height_m", [](auto& c) -> auto& { return c.engine.height_m; });
  keep("[engine] build", [](auto& c) -> auto& { return c.engine.build; });
  keep("[engine] directions", [](auto& c) -> auto& { return c.engine.directions; });
  // The written key, or a change of albedo that resizes the ground side (the body is built once).
  keep("[engine] ground_directions (or the albedo that sizes it)", [](auto& c) -> auto& { return c.engine.ground_directions_used; });
  keep("[engine] threads", [](auto& c) -> auto& { return c.engine.threads; });
  keep("[engine] cache_dir", [](auto& c) -> auto& { return c.engine.cache_dir; });
  keep("[storage] database", [](auto& c) -> auto& { return c.storage.database; });
  keep("[storage] busy_timeout_ms", [](auto& c) -> auto& { return c.storage.busy_timeout_ms; });
  return keys;
}

std::vector<std::string> keys_needing_restart(const DaemonConfig& a, const DaemonConfig& b) {
  DaemonConfig kept = b;
  return keep_restart_keys(a, kept);
}

double threshold_jm2(const AlertRule& rule, int skin_type, double ambient_outdoor_jm2) {
  switch (rule.unit) {
    case DoseUnit::ratio: return rule.threshold * std::max(0.0, ambient_outdoor_jm2);
    case DoseUnit::jm2: return rule.threshold;
    case DoseUnit::sed: return rule.threshold * units::kJm2PerSed;
    case DoseUnit::med_fraction: return rule.threshold * units::kSkinTypeMedJm2.at(static_cast<std::size_t>(skin_type - 1));
  }
  return rule.threshold;
}

Result<DaemonConfig> parse_daemon_config(const toml::table& root, const std::string& file) {
  return parse_result([&]() -> Result<DaemonConfig> {
    DaemonConfig c;
    c.file = file;
    TomlReader doc(root, file);
    doc.only({"station", "instrument", "loop", "sky", "engine", "profile", "alert", "webhook", "program", "storage", "http", "reports", "log"});
    auto station = parse_station(root, file);
    if (!station) return station.error();
    c.station = *station;

    auto instruments = drivers::parse_instruments(root, file);
    if (!instruments) return instruments.error();
    c.instruments = std::move(*instruments);
    // parse_instruments has read these tables already; they are read again only to name a key's line.
    std::vector<TomlReader> instrument_tables = doc.tables("instrument");
    std::set<std::string> names;
    for (std::size_t k = 0; k < c.instruments.size(); ++k) {
      const auto& i = c.instruments[k];
      if (!names.insert(i.name).second) instrument_tables.at(k).fail("name", "instrument name '" + i.name + "' is used twice");
      // The daemon samples on a grid aligned to the UTC minute.
      const double p = i.poll_interval_s;
      if (p < 1 || p > 60 || p != std::floor(p) || 60 % static_cast<int>(p) != 0)
        instrument_tables.at(k).fail("poll_interval_s",
                                     "must be a whole divisor of 60 s (1, 2, 3, 4, 5, 6, 10, 12, 15, 20, 30, 60)");
    }

    if (auto r = doc.optional_table("loop")) parse_loop(*r, c.loop);
    if (auto ozone = lowest_instrument_ozone_du(c.instruments)) c.sky.ozone_du = *ozone;
    if (auto r = doc.optional_table("sky")) parse_sky(*r, c.sky);
    if (auto r = doc.optional_table("engine")) parse_engine(*r, c.engine, file);
    if (auto r = doc.optional_table("storage")) parse_storage(*r, c.storage, file);
    if (auto r = doc.optional_table("http")) parse_http(*r, c.http, file);
    if (auto r = doc.optional_table("reports")) {
      c.reports.directory = resolve(file, r->string("directory", ""));
      c.reports.day_plot = r->boolean("day_plot", c.reports.day_plot);
      r->finish();
    }
    if (auto r = doc.optional_table("log")) {
      c.log.level = r->choice("level", c.log.level, {"trace", "debug", "info", "warn", "error", "critical"});
      r->finish();
    }

    for (TomlReader& r : doc.tables("profile")) {
      ProfileRef p;
      p.path = resolve(file, r.required_string("file"));
      // A profile with timezone = "station" keeps the station's clock.
      profile::ProfileClock clock;
      clock.station_zone = c.station.timezone;
      clock.station_from = "[station] timezone of " + file;
      auto loaded = profile::load_profile(p.path, clock);
      if (!loaded) r.fail("file", loaded.message());
      p.profile = std::move(*loaded);
      p.name = r.string("name", p.profile.name);
      for (const auto& other : c.profiles)
        if (other.name == p.name) r.fail("name", "profile name '" + p.name + "' used twice");
      c.profiles.push_back(std::move(p));
      r.finish();
    }

    // The ground side's directions, once the albedos (the station's and the periods') are known.
    double largest_albedo = c.sky.albedo;
    for (const auto& p : c.profiles) largest_albedo = profile::largest_albedo(p.profile, largest_albedo);
    c.engine.ground_directions_used = c.engine.ground_directions > 0
                                          ? c.engine.ground_directions
                                          : visibility::ground_directions_for(c.engine.directions, largest_albedo);
    c.engine.ground_albedo = largest_albedo;

    for (TomlReader& r : doc.tables("webhook")) {
      alerts::WebhookTarget w;
      w.name = r.required_string("name");
      w.url = r.required_string("url");
      if (auto u = alerts::parse_http_url(w.url); !u) r.fail("url", u.message());
      w.timeout = std::chrono::milliseconds(r.integer("timeout_ms", 5000, 100, 120000));
      if (!c.targets.webhooks.emplace(w.name, w).second) r.fail("name", "webhook '" + w.name + "' defined twice");
      r.finish();
    }
    for (TomlReader& r : doc.tables("program")) {
      alerts::ProgramTarget p;
      p.name = r.required_string("name");
      p.argv = r.strings("argv");
      if (p.argv.empty()) r.fail("argv", "expected a non-empty array: the program and its arguments");
      p.timeout = std::chrono::milliseconds(r.integer("timeout_ms", 10000, 100, 600000));
      if (!c.targets.programs.emplace(p.name, p).second) r.fail("name", "program '" + p.name + "' defined twice");
      r.finish();
    }

    for (TomlReader& r : doc.tables("alert")) {
      AlertRule a;
      a.line = r.line();
      a.name = r.required_string("name");
      const std::string kind = r.choice("kind", "dose", {"dose", "uvi"});
      a.kind = kind == "uvi" ? AlertKind::uvi : AlertKind::dose;
      if (a.kind == AlertKind::dose) {
        a.profile = r.string("profile", "*");
        a.zone = r.string("zone", "*");
        const std::string unit = r.choice("unit", "sed", {"jm2", "sed", "med_fraction", "ratio"});
        a.unit = unit == "jm2" ? DoseUnit::jm2 : unit == "sed" ? DoseUnit::sed : unit == "ratio" ? DoseUnit::ratio : DoseUnit::med_fraction;
        // A ratio is the zone's dose over the ambient outdoor dose: a top of the shoulder reaches
        // about 0.8, a sun-facing vertical site at a low sun a little over 1.
        a.threshold = a.unit == DoseUnit::ratio ? r.required_number("threshold", 1e-6, kMaxRatioThreshold)
                                                : r.required_number("threshold", 1e-9, 1e9);
        a.on = r.choice("on", "value", {"value", "upper"}) == "upper" ? AlertRule::On::upper : AlertRule::On::value;
        // The daemon's bodies are the built-in body's ([engine] body, parsed above): its zones are
        // the ones a rule may name.
        if (a.zone != "*") {
          const auto zones = c.engine.body == geometry::BodyKind::parametric ? geometry::mannequin_zone_names() : geometry::body_zone_names();
          if (std::find(zones.begin(), zones.end(), a.zone) == zones.end()) {
            std::string list;
            for (const auto& z : zones) list += (list.empty() ? "" : ", ") + z;
            r.fail("zone", "no zone '" + a.zone + "' on the body (zones: " + list + ")");
          }
        }
        if (a.profile != "*") {
          bool found = false;
          for (const auto& p : c.profiles) found = found || p.name == a.profile;
          if (!found) r.fail("profile", "no [[profile]] named '" + a.profile + "'");
        }
      } else {
        a.profile = "";
        a.zone = "";
        a.threshold = r.required_number("threshold", 0, 40);
        a.clear_below = r.number("clear_below", a.threshold, 0, 40);
        if (a.clear_below > a.threshold) r.fail("clear_below", "must not exceed threshold");
      }
      a.until = r.choice("until", "day_end", {"day_end", "acknowledged"}) == "acknowledged" ? AlertLifetime::acknowledged
                                                                                              : AlertLifetime::day_end;
      a.actions = r.strings("actions");
      if (a.actions.empty()) a.actions = {"log"};
      for (const auto& action : a.actions) {
        const auto colon = action.find(':');
        const std::string kind_of = action.substr(0, colon);
        const std::string target = colon == std::string::npos ? "" : action.substr(colon + 1);
        if (action == "log") continue;
        if (kind_of == "webhook" && c.targets.webhooks.contains(target)) continue;
        if (kind_of == "program" && c.targets.programs.contains(target)) continue;
        r.fail("actions", "'" + action + "' is not log, webhook:<a [[webhook]] name> or program:<a [[program]] name>");
      }
      for (const auto& other : c.alerts)
        if (other.name == a.name) r.fail("name", "alert '" + a.name + "' defined twice");
      c.alerts.push_back(std::move(a));
      r.finish();
    }
    return c;
  });
}

Result<DaemonConfig> load_daemon_config(const std::string& path) { return load_toml_file(path, parse_daemon_config); }

exposure::MannequinBodySettings body_settings(const DaemonConfig& config) {
  exposure::MannequinBodySettings body;
  body.body = config.engine.body;
  body.resolution = config.engine.resolution;
  body.height_m = config.engine.height_m;
  body.build = config.engine.build;
  body.visibility.directions = config.engine.directions;
  body.visibility.ground_directions = config.engine.ground_directions_used;
  body.visibility.threads = config.engine.threads;
  body.visibility.cache_dir = config.engine.cache_dir.empty()
                                  ? (std::filesystem::path(config.storage.database).parent_path() / "cache").string()
                                  : config.engine.cache_dir;
  return body;
}

void apply_instrument_uncertainty(const std::vector<drivers::InstrumentConfig>& instruments, dose::UncertaintySettings& settings) {
  std::optional<double> calibration, cosine;
  std::vector<dose::CosineErrorPoint> table;
  for (const auto& i : instruments) {
    if (i.calibration_uncertainty_pct) calibration = std::max(calibration.value_or(0.0), *i.calibration_uncertainty_pct);
    if (i.cosine_error_pct) cosine = std::max(cosine.value_or(0.0), *i.cosine_error_pct);
    if (!i.cosine_error_table.empty() && table.empty())
      for (const auto& [zenith, pct] : i.cosine_error_table) table.push_back({zenith, pct});
  }
  if (calibration) settings.calibration_pct = *calibration;
  if (cosine) settings.cosine_error_pct = *cosine;
  if (!table.empty()) settings.cosine_table = std::move(table);
}

dose::UncertaintySettings budget_settings(const DaemonConfig& config) {
  dose::UncertaintySettings s;
  apply_instrument_uncertainty(config.instruments, s);
  s.albedo_uncertainty = config.sky.albedo_uncertainty;
  s.body_resolution_pct = dose::body_resolution_pct(config.engine.resolution);
  s.view_factor_pct = dose::view_factor_sampling_pct(config.engine.directions, config.engine.ground_directions_used,
                                                     config.engine.ground_albedo);
  return s;
}

}  // namespace uvdose::config
