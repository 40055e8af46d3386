// The work of `uvdose expose`: stream minute records (a minute CSV, station archive files or
// uvdosed's database) through ProfileExposure (the daemon's code path) and write per-zone doses. Independent of how bodies are built, so
// it runs and is tested with any PosedBody provider.
#pragma once

#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "common/result.hpp"
#include "archive/archive_merge.hpp"
#include "engine/exposure/mannequin_provider.hpp"
#include "engine/dose/accumulator.hpp"
#include "engine/dose/uncertainty.hpp"
#include "engine/exposure/profile_exposure.hpp"
#include "engine/sky/derive.hpp"
#include "expose/expose_uncertainty.hpp"

namespace uvdose::cli {

struct ExposeOptions {
  std::string profile_path;
  std::string irradiance_path;  // CSV: time (UTC ISO 8601) and any of global, diffuse, direct_normal, reflected
  // Archive files in reader.format (files, directories, globs; merged in time order). Empty:
  // irradiance_path alone. reader.unit, reader.time_is_end and reader.use_file_sun are set from
  // the fields below.
  std::vector<std::string> inputs;
  archive::ReaderOptions reader;
  archive::ArchiveMerge::Period period;  // --from, --to (files and database alike)
  std::string database_path;  // replay uvdosed's stored minutes instead of files (flags and all)
  bool report = false;        // monthly and yearly zone doses (CSV, JSON) and a PNG of monthly doses
  std::string station_path;     // uvdosed TOML with [station]; needed unless use_file_sun
  std::optional<archive::FilePosition> site;  // places the sun without a station file (a campaign's own site)
  std::string profile_time_zone;  // every profile's zone instead of its own (--profile-time-zone); empty: the profile's
  std::string out_dir;
  sky::IrradianceUnit unit = sky::IrradianceUnit::wm2;
  bool time_is_end = false;   // a record's time is the end of its minute (default: the start, as BSRN)
  bool use_file_sun = false;  // take zenith and azimuth columns instead of computing the sun
  double mu_min = 0.05;
  // Total ozone of the clear-sky bound on the direct beam (engine/sky/clear_sky.hpp); give uvdosed's
  // ([sky] ozone_du, else its instruments' lowest) for the daemon's numbers.
  double ozone_du = 300;
  double albedo = 0.03;                     // station ground, when no reflected column
  std::optional<double> diffuse_fraction;   // global-only files: E_d = f x E_g
  std::vector<std::string> zones;           // zones to report (empty: all)
  bool progress = false;                    // a progress bar on `err` (a terminal)
  double direct_table_step_deg = exposure::kDefaultDirectTableStepDeg;  // 0: direct rays every minute
  sky::SkyModel sky_model = sky::SkyModel::isotropic;  // --sky-model, as uvdosed's [sky] model
  // The uncertainty budget (engine/dose/uncertainty.hpp): the body's resolution and view-factor
  // figures set by the caller, the station's [[instrument]] figures laid over it by run_expose.
  dose::UncertaintySettings uncertainty{};
  std::optional<double> calibration_uncertainty_pct, cosine_error_pct, albedo_uncertainty;  // options over the station
  int uncertainty_runs = 0;            // > 0: the Monte Carlo check with that many runs
  std::uint64_t uncertainty_seed = 1;  // its seed (the same seed, the same numbers)
  // The sources its runs perturb (--uncertainty-sources): all by default; view_factors needs
  // ExposeDependencies::reseeded_bodies.
  MonteCarloSources uncertainty_sources{};
  // The budget's model figures of the body a run builds: its resolution's error and its view
  // factors' sampling error (`uvdose expose` and a campaign's shards alike).
  // `ground_directions` and `albedo`: the ground side's directions and the albedo that sized them.
  void follow_body(const std::string& resolution, int directions, int ground_directions, double albedo) {
    uncertainty.body_resolution_pct = dose::body_resolution_pct(resolution);
    uncertainty.view_factor_pct = dose::view_factor_sampling_pct(directions, ground_directions, albedo);
  }
};

// The geometry side's pictures of the final dose (PLY with vertex colours, PNG renders).
// Empty with `--no-render` (and in tests): run_expose then says that renders are off.
using RenderOutputs =
    std::function<Status(const exposure::PosedBody& body, const dose::DoseAccumulator& total, const std::string& out_dir)>;

struct ExposeDependencies {
  exposure::BodyProvider bodies;
  RenderOutputs render;
  // `bodies` again with view factors from another scramble seed: what the Monte Carlo check's
  // view-factor term draws per run. Empty (bodies whose view factors are not sampled by rays, as
  // the tests' analytic ones): the Monte Carlo leaves view_factors out, and says so in its sources.
  ReseededBodies reseeded_bodies{};
};

// Writes into out_dir: daily_zone_doses.csv, daily_zone_doses.json (days and the total),
// total_zone_doses.csv and dose_state.bin (the final accumulator state); prints a summary table
// on `out`. Every period (day, month, year, total) carries its ambient dose (horizontal global over
// the profile's outdoor minutes and over all minutes) and every zone its exposure ratio. Returns the process exit code (0 on success; errors on `err` name file and line).
int run_expose(const ExposeOptions& options, const ExposeDependencies& deps, std::ostream& out, std::ostream& err);

// The body settings a run builds with, its view factors' ground side sized by the largest albedo
// it stands on (the station's `albedo`, or a period's of its profile; a profile that does not load
// is left to run_expose to report): `requested_ground_directions` > 0 is taken as given. Sets the
// budget's body figures (follow_body) to match. `uvdose expose` and a campaign's shards alike.
exposure::MannequinBodySettings body_for_run(ExposeOptions& options, exposure::MannequinBodySettings body,
                                             int requested_ground_directions);

}  // namespace uvdose::cli
