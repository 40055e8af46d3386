// `uvdose expose`: a profile's dose on the built-in body over a file of minute records.
// Options and wiring only; the work is run_expose (expose_job.cpp), the daemon's code path.
#include <unistd.h>

#include <iostream>
#include <memory>

#include "cli/body_option.hpp"
#include "cli/sampling_options.hpp"
#include "common/number_option.hpp"
#include "expose/archive_options.hpp"
#include "cli/commands.hpp"
#include "expose/expose_job.hpp"
#include "expose/expose_render.hpp"
#include "expose/expose_uncertainty.hpp"
#include "engine/exposure/mannequin_provider.hpp"
#include "engine/profile/profile.hpp"

namespace uvdose::cli {
namespace {

struct ExposeCommand {
  ExposeOptions job;
  std::string unit = "w/m2";
  std::string sky_model = "isotropic";
  ArchiveCliOptions archive;
  exposure::MannequinBodySettings mannequin;
  std::string resolution;  // empty: geometry::default_resolution of the body chosen
  bool no_progress = false;
  // Pictures of the run's total dose.
  std::string colour_map = "both";
  double scale_max_jm2 = 0;
  bool no_render = false;
  std::vector<std::string> uncertainty_sources{"all"};  // the Monte Carlo's sampled sources, by name
  int ground_directions = 0;  // 0: visibility::ground_directions_for(directions, the largest albedo)
};

int run(ExposeCommand& cmd) {
  auto unit = sky::parse_irradiance_unit(cmd.unit);
  if (!unit) {
    std::cerr << "uvdose expose: --unit: " << unit.message() << "\n";
    return 1;
  }
  cmd.job.unit = *unit;
  auto sky_model = sky::parse_sky_model(cmd.sky_model);
  if (!sky_model) {
    std::cerr << "uvdose expose: --sky-model: " << sky_model.message() << "\n";
    return 1;
  }
  cmd.job.sky_model = *sky_model;
  cmd.archive.unit = cmd.unit;
  cmd.archive.use_file_sun = cmd.job.use_file_sun;
  if (!cmd.archive.time_is.empty()) cmd.job.time_is_end = cmd.archive.time_is == "end";
  const int sources = !cmd.job.irradiance_path.empty() + !cmd.job.inputs.empty() + !cmd.job.database_path.empty();
  if (sources != 1) {
    std::cerr << "uvdose expose: give one of --irradiance FILE, archive FILES... (with --format) or --database FILE\n";
    return 1;
  }
  if (auto s = resolve(cmd.archive, cmd.job.reader, cmd.job.period); !s) {
    std::cerr << "uvdose expose: " << s.message() << "\n";
    return 1;
  }
  cmd.job.progress = !cmd.no_progress && isatty(STDERR_FILENO);
  cmd.mannequin.resolution = cmd.resolution.empty() ? std::string(geometry::default_resolution(cmd.mannequin.body)) : cmd.resolution;
  // The ground side's directions from the largest albedo the run stands on; the budget's model
  // figures follow the body actually built (docs/validation.md).
  cmd.mannequin = body_for_run(cmd.job, cmd.mannequin, cmd.ground_directions);
  auto provider = exposure::mannequin_body_provider(cmd.mannequin);
  if (!provider) {
    std::cerr << "uvdose expose: " << provider.message() << "\n";
    return 1;
  }
  auto sampled = parse_monte_carlo_sources(cmd.uncertainty_sources);
  if (!sampled) {
    std::cerr << "uvdose expose: " << sampled.message() << "\n";
    return 1;
  }
  cmd.job.uncertainty_sources = *sampled;
  ExposeDependencies deps;
  deps.bodies = std::move(provider.value());
  // The Monte Carlo's view-factor term: the same bodies, their directions drawn with the run's seed.
  // Not through the disk cache: an entry per run and posture (160 KB each on the full body) would
  // be read again only by this very command, and would crowd the cache uvdosed shares.
  deps.reseeded_bodies = [settings = cmd.mannequin](std::uint64_t view_factor_seed) {
    exposure::MannequinBodySettings s = settings;
    s.visibility.view_factor_seed = view_factor_seed;
    s.visibility.cache_dir.clear();
    return exposure::mannequin_body_provider(s);
  };
  // The render module: PLY with vertex colours and PNG views of the total dose of the whole run.
  if (!cmd.no_render) {
    auto maps = parse_render_maps(cmd.colour_map);
    if (!maps) {
      std::cerr << "uvdose expose: --colour-map: " << maps.message() << "\n";
      return 1;
    }
    ExposeRenderSettings pictures;
    pictures.maps = std::move(maps.value());
    pictures.scale_max_jm2 = cmd.scale_max_jm2;
    pictures.threads = cmd.mannequin.visibility.threads;
    // The title names the profile; a profile that fails to load is reported by run_expose itself.
    // (Any zone will do for the name: UTC, so that timezone = "station" loads without the station.)
    profile::ProfileClock any_zone;
    any_zone.override_zone = "UTC";
    if (auto prof = profile::load_profile(cmd.job.profile_path, any_zone)) pictures.title = prof->name;
    deps.render = make_expose_render(std::move(pictures));
  }
  return run_expose(cmd.job, deps, std::cout, std::cerr);
}

}  // namespace

void register_expose(CLI::App& app, Runner& run_command) {
  auto cmd = std::make_shared<ExposeCommand>();
  auto* sub = app.add_subcommand("expose", "UV dose per body zone for an activity profile over minute records");
  sub->add_option("--profile", cmd->job.profile_path, "activity profile (TOML, see docs/profiles.md)")->required();
  sub->add_option("--irradiance", cmd->job.irradiance_path,
                  "CSV of minute records: time (UTC ISO 8601) and any of global, diffuse, direct_normal, reflected");
  sub->add_option("files", cmd->job.inputs, "archive files, directories or globs in --format (instead of --irradiance)");
  sub->add_option("--database", cmd->job.database_path, "replay the minutes uvdosed stored in this database (flags and all)");
  add_archive_options(sub, cmd->archive, false);
  sub->add_flag("--report", cmd->job.report,
                "also monthly and yearly zone doses (CSV, JSON) and monthly_doses.png, for runs of months or years");
  sub->add_option("--station", cmd->job.station_path,
                  "uvdosed TOML whose [station] places the sun (and gives the zone of a profile with timezone = \"station\")");
  sub->add_option("--profile-time-zone", cmd->job.profile_time_zone,
                  "IANA zone the profile's schedule and local days are read in, instead of the profile's own timezone");
  sub->add_option("--out", cmd->job.out_dir, "output directory")->required();
  sub->add_option("--unit", cmd->unit, "unit of the irradiance columns: w/m2, mw/m2, med/h or uvi")
      ->check(CLI::IsMember({"w/m2", "mw/m2", "med/h", "uvi"}, CLI::ignore_case));
  sub->add_flag("--use-file-sun", cmd->job.use_file_sun, "take the sun from the zenith and azimuth columns");
  sub->add_option("--mu-min", cmd->job.mu_min, "cos z below which E_b is not derived from global - diffuse (0.001 to 0.5, as uvdosed)")
      ->check(finite_in(sky::kMuMinLowest, sky::kMuMinHighest));
  sub->add_option("--ozone-du", cmd->job.ozone_du,
                  "total ozone of the clear-sky bound on the direct beam, DU (100 to 700; uvdosed: [sky] ozone_du)")
      ->capture_default_str()
      ->check(finite_in(100.0, 700.0));
  sub->add_option("--sky-model", cmd->sky_model,
                  "diffuse sky radiance: isotropic (default, as SimUVEx) or brunger_hooper (circumsolar and horizon terms; "
                  "uvdosed: [sky] model)")
      ->check(CLI::IsMember({"isotropic", "brunger_hooper"}));
  sub->add_option("--albedo", cmd->job.albedo, "erythemal ground albedo when there is no reflected column")
      ->check(finite_in(0.0, 1.0));
  sub->add_option("--diffuse-fraction", cmd->job.diffuse_fraction, "global-only files: diffuse = fraction x global")
      ->check(finite_in(0.0, 1.0));
  sub->add_option("--zones", cmd->job.zones, "report only these zones (default: all)")->delimiter(',');
  add_body_option(sub, cmd->mannequin.body, "makehuman (default) or parametric");
  sub->add_option("--height", cmd->mannequin.height_m, "parametric body: height, m")->check(finite_in(0.5, 2.5));
  sub->add_option("--build", cmd->mannequin.build, "parametric body: girth factor, 0.7 slim .. 1.5 heavy")->check(finite_in(0.6, 1.6));
  sub->add_option("--resolution", cmd->resolution,
                  "body resolution (makehuman: full (default), medium, coarse or a count; parametric: standard (default), coarse .. fine)");
  add_sampling_options(sub, cmd->mannequin.visibility);
  sub->add_option("--ground-directions", cmd->ground_directions,
                  "directions of a vertex's sequence the ground side takes (default 0: from the largest albedo, "
                  "1/8 of --directions on grass, all on snow; docs/performance.md)")
      ->check(finite_in(0, 1 << 20));
  sub->add_option("--threads", cmd->mannequin.visibility.threads, "threads (0: all)")->check(finite_in(0, 4096));
  sub->add_option("--direct-table-step", cmd->job.direct_table_step_deg,
                  "sun-zenith step (deg) of the direct-beam tables of random and sun-relative bearings; 0: rays every minute")
      ->check(finite_in(0.0, 10.0));
  sub->add_option("--cache-dir", cmd->mannequin.visibility.cache_dir, "view-factor cache directory");
  sub->add_flag("--no-progress", cmd->no_progress, "no progress bar even on a terminal");
  sub->add_option("--colour-map", cmd->colour_map, "pictures in the paper's false colour, viridis, or both")
      ->check(CLI::IsMember({"paper", "viridis", "both"}));
  sub->add_option("--scale-max", cmd->scale_max_jm2, "top of the colour scale, J/m2 (default: the largest vertex dose)")
      ->check(finite_positive(1e12));
  sub->add_flag("--no-render", cmd->no_render, "write no PLY or PNG pictures");
  sub->add_option("--calibration-uncertainty-pct", cmd->job.calibration_uncertainty_pct,
                  "radiometer calibration, standard uncertainty % (default: the station's [[instrument]], else 5)")
      ->check(finite_in(0.0, 100.0));
  sub->add_option("--cosine-error-pct", cmd->job.cosine_error_pct,
                  "radiometer cosine error of the direct beam, standard uncertainty % (default: [[instrument]], else 2.3)")
      ->check(finite_in(0.0, 100.0));
  sub->add_option("--albedo-uncertainty", cmd->job.albedo_uncertainty, "standard uncertainty of a modelling albedo (default 0.02)")
      ->check(finite_in(0.0, 1.0));
  sub->add_option("--uncertainty-runs", cmd->job.uncertainty_runs,
                  "Monte Carlo check of the uncertainty budget with N perturbed runs (total_zone_uncertainty_mc.csv)")
      ->check(finite_in(0, 100000));
  sub->add_option("--uncertainty-seed", cmd->job.uncertainty_seed, "seed of the Monte Carlo runs (same seed, same numbers)")
      ->check(whole_number_in(0, UINT64_MAX));
  sub->add_option("--uncertainty-sources", cmd->uncertainty_sources,
                  "sources the Monte Carlo runs perturb: all (default) or some of calibration, cosine, split, view_factors, "
                  "bearings, albedo (view_factors recomputes every posture's view factors per run)")
      ->delimiter(',');
  sub->callback([&run_command, cmd] { run_command = [cmd] { return run(*cmd); }; });
}

}  // namespace uvdose::cli
