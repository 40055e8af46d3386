// `uvdosed`: the station daemon. Reads one TOML configuration, runs the minute loop on the real
// or a virtual clock, serves readers, and talks to systemd (notify, watchdog, reload, stop).
#include <CLI/CLI.hpp>
#include <date/date.h>
#include <signal.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/sinks/systemd_sink.h>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <iostream>
#include <string>
#include <thread>

#include "station/daemon_config.hpp"
#include "daemon/http/http_server.hpp"
#include "daemon/http/map_renderer.hpp"
#include "daemon/loop/minute_loop.hpp"
#include "daemon/process/instance_lock.hpp"
#include "daemon/process/station_log_time.hpp"
#include "daemon/process/systemd_notify.hpp"
#include "common/version.hpp"
#include "cli/help_export.hpp"
#include "engine/exposure/mannequin_provider.hpp"

namespace {

using namespace uvdose;

struct Options {
  std::string config_path = "/etc/uvdose/uvdosed.toml";
  std::string check_config;
  std::string clock = "system";
  double speed = 1.0;
  std::string start;
  std::string until;
  std::string log = "stderr";
  std::string log_level;  // empty: [log] level
  std::string database;
  int port = -1;  // -1: [http] port
};

void setup_logging(const std::string& where) {
  std::shared_ptr<spdlog::logger> logger;
  if (where == "journal") logger = std::make_shared<spdlog::logger>("uvdosed", std::make_shared<spdlog::sinks::systemd_sink_mt>());
  else logger = spdlog::stderr_color_mt("uvdosed");
  spdlog::set_default_logger(logger);
  spdlog::flush_on(spdlog::level::info);
}

int run(const Options& opt) {
  auto config = config::load_daemon_config(opt.config_path);
  if (!config) {
    spdlog::error("{}", config.message());
    return 2;
  }
  if (!opt.database.empty()) config->storage.database = opt.database;
  if (opt.port >= 0) config->http.port = opt.port;
  spdlog::set_level(spdlog::level::from_str(opt.log_level.empty() ? config->log.level : opt.log_level));
  // From here on, log lines on stderr are in station time (alerts and the page speak it; set before
  // the first line so the lock's, the store's and the clock's lines read the same), and once the
  // simulated clock is rebased (below) with the virtual time beside the wall's; the journal
  // keeps journald's own stamps. The formatter reads `clock`: the plain stamp comes back before
  // `clock` goes.
  std::unique_ptr<drivers::Clock> clock;  // declared before the formatter's guard, so it outlives it
  const TimeZone* log_zone = nullptr;
  if (opt.log != "journal")
    if (auto zone = TimeZone::locate(config->station.timezone)) log_zone = *zone;
  struct PlainLogTimeAtExit {
    bool set = false;
    ~PlainLogTimeAtExit() {
      if (set) spdlog::default_logger()->set_pattern("%+");
    }
  } plain_log_time;
  if (log_zone) {
    spdlog::default_logger()->set_formatter(process::station_time_formatter(*log_zone, nullptr));
    plain_log_time.set = true;
  }
  std::filesystem::create_directories(std::filesystem::path(config->storage.database).parent_path().empty()
                                          ? std::filesystem::path(".")
                                          : std::filesystem::path(config->storage.database).parent_path());
  // One daemon per database, decided before anything is written.
  bool held_by_another = false;
  auto lock = process::InstanceLock::acquire(config->storage.database, &held_by_another);
  if (!lock) {
    spdlog::error("{}", lock.message());
    return held_by_another ? 3 : 2;  // 2: the database's place cannot be written (docs/reliability.md)
  }
  auto store = store::Store::open(config->storage.database, config->storage.busy_timeout_ms);
  if (!store) {
    spdlog::error("{}", store.message());
    return 2;
  }

  if (opt.clock == "simulated") {
    UtcMillis start = std::chrono::floor<std::chrono::minutes>(std::chrono::system_clock::now());
    if (!opt.start.empty()) {
      auto parsed = parse_iso8601(opt.start);
      if (!parsed) {
        spdlog::error("--start: {}", parsed.message());
        return 2;
      }
      start = parsed->utc;
    }
    // Resume virtual time where the database stops, so a restart neither skips nor repeats minutes.
    if (auto last = store->last_minute_utc_s()) {
      const UtcMillis after_last{std::chrono::seconds(*last + 60)};
      if (after_last > start) {
        if (!opt.start.empty())
          spdlog::warn("--start {}: the database already holds minutes up to {}; resuming after them instead", opt.start,
                       format_iso8601(UtcMillis(std::chrono::seconds(*last))));
        start = after_last;
      }
    }
    clock = std::make_unique<drivers::SimulatedClock>(start, opt.speed);
    spdlog::info("virtual clock from {} at {}x real time", format_iso8601(start), opt.speed);
  } else {
    clock = std::make_unique<drivers::SystemClock>();
  }
  std::optional<UtcMillis> until;
  if (!opt.until.empty()) {
    auto parsed = parse_iso8601(opt.until);
    if (!parsed) {
      spdlog::error("--until: {}", parsed.message());
      return 2;
    }
    until = parsed->utc;
  }

  const exposure::MannequinBodySettings body = config::body_settings(*config);
  // What the view factors cost and how exact each side is follows from these two (docs/configuration.md).
  spdlog::info("view factors: {} directions per vertex, the ground side on {} of them ({})", body.visibility.directions,
               body.visibility.ground_directions > 0 ? std::min(body.visibility.ground_directions, body.visibility.directions)
                                                     : body.visibility.directions,
               config->engine.ground_directions > 0 ? std::string("[engine] ground_directions")
                                                    : fmt::format("from the largest albedo, {}", config->engine.ground_albedo));
  auto provider = exposure::mannequin_body_provider(body);
  if (!provider) {
    spdlog::error("{}", provider.message());
    return 2;
  }

  // Signals go to one thread (sigwait) so that no handler runs inside the loop or SQLite.
  sigset_t signals;
  sigemptyset(&signals);
  for (int s : {SIGTERM, SIGINT, SIGHUP}) sigaddset(&signals, s);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  daemon::SnapshotBox snapshots;
  alerts::OutboxWorker outbox(config->storage.database, config->targets);
  process::SystemdNotifier notifier;
  daemon::MinuteLoop loop(*config, *clock, *store, *provider, snapshots, &outbox);
  if (auto s = loop.initialize(); !s) {
    spdlog::error("{}", s.message());
    return 2;
  }
  // Virtual time starts now that bodies and view factors are ready, at the minute to resume.
  if (auto* sim = dynamic_cast<drivers::SimulatedClock*>(clock.get())) {
    sim->rebase(loop.resume_minute());
    // Rebased before any other thread reads it, the log lines may read it now.
    if (log_zone) spdlog::default_logger()->set_formatter(process::station_time_formatter(*log_zone, sim));
  }
  if (auto s = loop.start_polling(); !s) {
    spdlog::error("{}", s.message());
    return 2;
  }
  outbox.start();
  http::EventBroker events;
  std::unique_ptr<http::HttpServer> server;
  if (config->http.enabled) {
    http::ServerOptions so;
    so.http = config->http;
    so.database_path = config->storage.database;
    so.bodies = *provider;
    so.static_dir = !config->http.static_dir.empty() ? config->http.static_dir
                    : std::filesystem::is_directory(UVDOSE_INSTALLED_WEB_DIR) ? UVDOSE_INSTALLED_WEB_DIR
                                                                               : UVDOSE_SOURCE_WEB_DIR;
    server = std::make_unique<http::HttpServer>(so, snapshots, events, http::make_map_renderer());
    if (auto s = server->start(); !s) {
      spdlog::error("{}", s.message());
      return 2;
    }
    spdlog::info("dashboard on http://{}:{}/", config->http.bind, server->port());
  }
  daemon::StopSignal stop;
  // A minute's alerts reach the stream after the minute itself: the broker gives them the next
  // ids (minute + 1, + 2, ...), so every event has its own id and Last-Event-ID resumes exactly.
  std::vector<std::string> alert_events;
  loop.on_alert = [&](const store::AlertRow& a) {
    if (server)
      alert_events.push_back(nlohmann::json{{"id", a.id}, {"rule", a.rule}, {"profile", a.profile}, {"zone", a.zone},
                                            {"message", a.message}}.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  };
  loop.on_iteration = [&](const daemon::Snapshot& s) {
    notifier.watchdog();
    if (s.minute && server) {
      events.post(s.minute->minute_utc_s, "minute", http::minute_event_json(s));
      for (auto& e : alert_events) events.post(s.minute->minute_utc_s, "alert", std::move(e));
    }
    alert_events.clear();
    if (s.minute) {
      char status[200];
      std::snprintf(status, sizeof status, "minute %s UVI %.1f, %zu profile(s), %llu alert(s)",
                    format_iso8601(UtcMillis(std::chrono::seconds(s.minute->minute_utc_s))).c_str(),
                    s.minute->uvi.value_or(0.0), s.profiles.size(), static_cast<unsigned long long>(s.alerts_total));
      notifier.status(status);
    }
    // An iteration without a minute (none due yet) has nothing to compare with --until.
    if (until && s.minute && UtcMillis(std::chrono::seconds(s.minute->minute_utc_s + 60)) >= *until) stop.request();
  };

  const std::string config_path = opt.config_path;
  config::DaemonConfig running = *config;  // what the loop and the server run with now (the signal thread's)
  std::thread signal_thread([&] {
    for (;;) {
      int sig = 0;
      if (sigwait(&signals, &sig) != 0) continue;
      if (sig == SIGHUP) {
        notifier.reloading();
        auto next = config::load_daemon_config(config_path);
        if (next && !opt.database.empty()) next->storage.database = opt.database;  // as at start
        if (next && opt.port >= 0) next->http.port = opt.port;
        if (!next) {
          spdlog::error("reload rejected, keeping the running configuration: {}", next.message());
        } else {
          // What only a restart can change is named and kept as it runs; the rest applies (a token
          // change bundled with a new port was once dropped whole, the old token still valid).
          if (const auto keys = config::keep_restart_keys(running, *next); !keys.empty()) {
            std::string list;
            for (const auto& k : keys) list += (list.empty() ? "" : ", ") + k;
            spdlog::error("reload: {} changed and need(s) a restart: not applied, the rest of the file is", list);
          }
          if (server && next->http.token != running.http.token) {
            server->set_token(next->http.token);  // at once: a leaked token is revoked by the reload
            spdlog::info("reload: http.token replaced; the previous token is refused from now on");
          }
          if (opt.log_level.empty()) spdlog::set_level(spdlog::level::from_str(next->log.level));
          running = *next;
          loop.request_reload(std::move(*next));
          spdlog::info("reload requested: applied at the next minute");
        }
        notifier.ready("reloaded");
        continue;
      }
      // The main thread's wake-up after --until (or a signal once stopping) is no news: the loop is done.
      if (stop.requested()) return;
      spdlog::info("signal {}: finishing the minute in flight", sig);
      stop.request();
      return;
    }
  });

  notifier.ready("running");
  spdlog::info("uvdosed {} running: station {}, database {}", kVersion, config->station.name, config->storage.database);
  // An --until already reached: nothing to process (not one more minute at every start).
  if (!until || *until > loop.resume_minute()) loop.run(stop);
  else spdlog::info("--until {}: already reached (the database ends at {}); nothing to process", opt.until,
                    format_iso8601(loop.resume_minute()));
  notifier.stopping();
  if (server) server->stop();
  outbox.stop();
  if (signal_thread.joinable()) {
    // Wake the signal thread if it is still waiting (stop came from --until).
    pthread_kill(signal_thread.native_handle(), SIGTERM);
    signal_thread.join();
  }
  // Never exit 0 with minutes that were not kept: systemd and the operator must see it.
  if (auto kept = loop.finish_storage(); !kept) {
    spdlog::critical("uvdosed stopped, losing data: {}", kept.message());
    return 4;
  }
  spdlog::info("uvdosed stopped");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"uvdosed: real-time UV body dose daemon for a meteorological station"};
  app.set_version_flag("--version", std::string("uvdosed ") + uvdose::kVersion);
  Options opt;
  app.add_option("--config", opt.config_path, "configuration file (TOML)");
  app.add_option("--check-config", opt.check_config, "validate this configuration file and exit");
  app.add_option("--clock", opt.clock, "system or simulated (virtual time for tests and demos)")
      ->check(CLI::IsMember({"system", "simulated"}));
  app.add_option("--speed", opt.speed, "virtual seconds per real second (with --clock simulated)")
      ->check(CLI::Range(0.001, 1e6));
  app.add_option("--start", opt.start, "virtual start instant, ISO 8601 (with --clock simulated)");
  app.add_option("--until", opt.until, "stop after the minute reaching this instant, ISO 8601");
  app.add_option("--database", opt.database, "override storage.database");
  app.add_option("--port", opt.port, "override [http] port (0: any free port, printed in the log)")->check(CLI::Range(0, 65535));
  app.add_option("--log", opt.log, "stderr or journal")->check(CLI::IsMember({"stderr", "journal"}));
  app.add_option("--log-level", opt.log_level, "trace, debug, info, warn, error or critical (default: [log] level, info)")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical"}));
  uvdose::cli::add_help_export_flags(
      app, {.section = 8,
            .version = std::string("uvdosed ") + uvdose::kVersion,
            .summary = "real-time UV body dose daemon of a meteorological station",
            .description = {"uvdosed polls the station's UV radiometers every few seconds, closes each UTC minute "
                            "into a calibrated, checked minute record, computes the sun and the erythemal dose of "
                            "every body zone of every configured activity profile, and stores all of it in one "
                            "SQLite transaction per minute. It serves a dashboard, a JSON API and Prometheus "
                            "metrics over HTTP, raises dose and UV index alerts, and talks to systemd (Type=notify, "
                            "watchdog, reload on SIGHUP).",
                            "Its configuration is a TOML file, uvdosed.toml(5). An archive of an older schema is "
                            "copied (VACUUM INTO) to DATABASE.schema-N.bak before it is migrated. The command-line "
                            "tool for the same station is uvdose(1)."},
            .files = {"/etc/uvdose/uvdosed.toml\tthe configuration (uvdosed.toml(5))",
                      "/etc/uvdose/profiles/\tthe activity profiles the configuration names",
                      "/var/lib/uvdose/uvdose.db\tthe station database (storage.database)",
                      "/var/lib/uvdose/uvdose.db.schema-N.bak\tthe copy taken before a schema migration",
                      "/usr/share/uvdose/web/\tthe dashboard", "/usr/lib/systemd/system/uvdosed.service\tthe unit"},
            .exit_status = {"0\tstopped cleanly, or --check-config accepted the file",
                            "1\tan unexpected failure (logged)",
                            "2\tthe configuration, the database or its place refused (logged)",
                            "3\tanother uvdosed holds this database",
                            "4\tstopped with minutes that could not be stored"},
            .see_also = {"uvdose(1)", "uvdosed.toml(5)", "systemd.service(5)"}});
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (!opt.check_config.empty()) {
    auto config = uvdose::config::load_daemon_config(opt.check_config);
    if (!config) {
      std::cerr << config.message() << "\n";
      return 2;
    }
    std::cout << opt.check_config << ": configuration OK (" << config->instruments.size() << " instrument(s), "
              << config->profiles.size() << " profile(s), " << config->alerts.size() << " alert rule(s))\n";
    return 0;
  }
  setup_logging(opt.log);
  try {
    return run(opt);
  } catch (const std::exception& e) {
    spdlog::critical("uvdosed: {}", e.what());
    return 1;
  }
}
