// The whole uvdosed configuration (one TOML file): station, instruments, loop, sky, engine,
// profiles, alerts and their targets, storage and HTTP. Every error names file, line and key;
// unknown keys are errors everywhere.
#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "station/notification_targets.hpp"
#include "station/station_config.hpp"
#include "store/store.hpp"
#include "drivers/instrument_config.hpp"
#include "common/result.hpp"
#include "engine/dose/uncertainty.hpp"
#include "engine/exposure/mannequin_provider.hpp"
#include "engine/exposure/profile_exposure.hpp"
#include "engine/profile/profile.hpp"

namespace uvdose::config {

// Each instrument is sampled every instrument.poll_interval_s (a divisor of 60); a minute's
// value is the mean of its samples.
struct LoopSettings {
  int close_delay_ms = 2000;        // wait after the minute ends for late samples
  int max_interpolation_gap_min = 0;  // 0: never interpolate; else gaps up to this are filled
  int max_backfill_missing_min = 10080;  // after downtime, at most a week of "missing" rows
};

struct SkySettings {
  double albedo = 0.03;   // erythemal ground albedo when no reflected sensor exists
  double albedo_uncertainty = 0.02;  // its standard uncertainty (absolute), for the dose budget
  double mu_min = 0.05;   // low-sun limit of the E_b derivation (DESIGN.md section 3)
  std::optional<double> diffuse_fraction;  // global-only stations
  // Total ozone of the clear-sky bound on the direct beam (engine/sky/clear_sky.hpp). Not given:
  // the lowest ozone_du of the instruments (a simulated one's model, else the calibration's), as
  // less ozone is more UV and so the wider bound; 300 DU without instruments.
  double ozone_du = 300;
  // The diffuse sky's radiance distribution (engine/sky/sky_model.hpp): "isotropic" (as SimUVEx)
  // or "brunger_hooper" (circumsolar and horizon terms). `uvdose expose --sky-model` is the same.
  sky::SkyModel model = sky::SkyModel::isotropic;
};

struct EngineSettings {
  geometry::BodyKind body = geometry::BodyKind::makehuman;  // docs/body.md
  std::string resolution = "full";  // geometry::default_resolution(body) unless named; makehuman: full, medium, coarse or a count; parametric: coarse .. fine
  double height_m = 1.75;             // parametric only
  double build = 1.0;                 // parametric only
  int directions = 256;
  // The view factors' ground side (visibility::SkySampling::ground_directions) as written: 0 (the
  // default) from the largest albedo of [sky] and the profiles' periods. `ground_directions_used`
  // is what the body is built with (the written value, or the one the albedo gives).
  int ground_directions = 0;
  int ground_directions_used = 0;
  double ground_albedo = 0.03;  // the albedo that sized it (the budget's view-factor term)
  int threads = 0;
  std::string cache_dir;  // view-factor cache; empty: <database dir>/cache
  // Sun-zenith step of the direct-beam tables (0: K direct ray casts every minute).
  double direct_table_step_deg = exposure::kDefaultDirectTableStepDeg;
  // Fill the tables in the background along the day's sun path (engine/pipeline/table_warmer.hpp).
  bool warm_direct_tables = true;
};

struct ProfileRef {
  std::string name;   // as the API and metrics name it
  std::string path;   // resolved against the config file's directory
  profile::Profile profile;
};

enum class AlertKind { dose, uvi };
// ratio: the zone's exposure ratio (its dose over the ambient outdoor dose of the profile's day).
enum class DoseUnit { jm2, sed, med_fraction, ratio };
inline constexpr double kMaxRatioThreshold = 10;  // no zone gets ten times the horizontal dose

enum class AlertLifetime { day_end, acknowledged };

struct AlertRule {
  std::string name;
  AlertKind kind = AlertKind::dose;
  std::string profile = "*";  // a profile name or "*"
  std::string zone = "*";     // a zone name or "*"
  double threshold = 0;       // in `unit` (dose) or UVI
  DoseUnit unit = DoseUnit::sed;
  // dose: fire when the value reaches the threshold (`on = "value"`, the default) or when its upper
  // bound does, value + U95 (`on = "upper"`: the band straddling the threshold is enough).
  enum class On { value, upper } on = On::value;
  double clear_below = 0;     // uvi: the condition ends below this (hysteresis)
  std::vector<std::string> actions;  // "log", "webhook:<name>", "program:<name>"
  // How long a fired alert stays in the active list: to the end of its own local day (the
  // profile's for doses, the station's for the UVI), or until someone acknowledges it.
  AlertLifetime until = AlertLifetime::day_end;
  int line = 0;
};

struct HttpSettings {
  bool enabled = true;
  std::string bind = "127.0.0.1";
  int port = 8080;
  std::string token;    // required to bind anything but loopback, and to acknowledge alerts
  int threads = 8;
  std::string static_dir;  // dashboard files; empty: the installed share/uvdose/web
  // On a loopback bind, the Host names answered besides the loopback ones (localhost, 127.0.0.0/8,
  // ::1): a local reverse proxy's name, say. Any other Host is refused, so that a web page cannot
  // read the API through DNS rebinding (its name resolving to 127.0.0.1). Lower case.
  std::vector<std::string> allowed_hosts;
};

struct StorageSettings {
  std::string database = "/var/lib/uvdose/uvdose.db";
  store::RetentionPolicy retention;
  int busy_timeout_ms = 5000;
  int state_checkpoint_min = 10;  // minutes between stored engine states (a restart replays the rest)
  // Where minutes go when neither the database nor <database>.journal beside it takes them (the
  // disk is full): a directory on another file system. Empty: none.
  std::string spill_dir;
};

// [reports]: the station's UV reports (report/) written by uvdosed into a directory that a
// publisher (rsync, FTP) copies: at start and after each local midnight of the station, the month
// and the year of the day that ended (uv-YYYY-MM.*, uv-YYYY.*) and that day's UV index curve.
struct ReportSettings {
  std::string directory;  // empty: no reports; must exist (a vanished mount is logged, never recreated)
  bool day_plot = true;   // also uv-YYYY-MM-DD.png of the day that ended
};

struct LogSettings {
  std::string level = "info";  // trace, debug, info, warn, error, critical (uvdosed --log-level wins)
};

struct DaemonConfig {
  std::string file;
  Station station;
  std::vector<drivers::InstrumentConfig> instruments;
  LoopSettings loop;
  SkySettings sky;
  EngineSettings engine;
  std::vector<ProfileRef> profiles;
  std::vector<AlertRule> alerts;
  alerts::NotificationTargets targets;
  StorageSettings storage;
  HttpSettings http;
  ReportSettings reports;
  LogSettings log;
};

Result<DaemonConfig> load_daemon_config(const std::string& path);

// The built-in mannequin as [engine] describes it; the view-factor cache defaults to
// <database dir>/cache.
exposure::MannequinBodySettings body_settings(const DaemonConfig& config);
Result<DaemonConfig> parse_daemon_config(const toml::table& root, const std::string& file);

// The one definition of a loopback bind: "localhost", an IPv4 address in 127.0.0.0/8 or ::1
// (parsed, so "127.evil.example" is not one). The configuration check and the server both use it.
bool is_loopback_bind(const std::string& host);
// Whether a server bound as `http` answers a request whose Host header is `host_header`
// ("name", "name:port", "[v6]:port"): always off loopback (the token guards it there); on loopback
// only loopback names and addresses and http.allowed_hosts. A request without Host (HTTP/1.0) is
// not a browser's, so it passes.
bool host_allowed(const HttpSettings& http, std::string_view host_header);
// A token of at least 16 characters, none of them blank or control.
bool usable_token(const std::string& token);

// The keys whose new value a running daemon cannot adopt (the HTTP listener, the body and its view
// factors, the database connection), as "[table] key", for a reload to refuse naming them.
// Everything else (station, sky, instruments, profiles, alerts, targets, retention, http.token)
// is applied by a reload.
// A reload applies what it can: the keys only a restart can change are set back in `next` to what
// `running` has, and named (empty: the whole file applies).
std::vector<std::string> keep_restart_keys(const DaemonConfig& running, DaemonConfig& next);
std::vector<std::string> keys_needing_restart(const DaemonConfig& running, const DaemonConfig& next);

// A dose threshold in J/m2 for a skin type (unit med_fraction uses the type's MED; unit ratio
// the day's ambient outdoor dose so far, so that it is 0 before the profile's first sunny minute
// outdoors, when a ratio rule cannot fire).
double threshold_jm2(const AlertRule& rule, int skin_type, double ambient_outdoor_jm2 = 0);

// The instruments' figures laid over a budget: the largest calibration and cosine figures of any
// [[instrument]] (one of them measured the minute; the budget does not know which), the first table.
void apply_instrument_uncertainty(const std::vector<drivers::InstrumentConfig>& instruments, dose::UncertaintySettings& settings);
// uvdosed's budget: defaults, the instruments', [sky] albedo_uncertainty, the body's resolution and directions.
dose::UncertaintySettings budget_settings(const DaemonConfig& config);

}  // namespace uvdose::config
