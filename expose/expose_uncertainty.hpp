// The uncertainty side of `uvdose expose`: the budget's settings from the station's [[instrument]]
// tables and the options, each dosed minute's budget terms, and the Monte Carlo check
// (`--uncertainty-runs N`) that re-runs the minutes with perturbed inputs and compares spreads.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "common/result.hpp"
#include "engine/dose/uncertainty.hpp"
#include "engine/exposure/profile_exposure.hpp"
#include "engine/pipeline/minute_pipeline.hpp"

namespace uvdose::cli {

// The budget of a run: `base` (defaults or options) with the station's [[instrument]] figures laid
// over it (config::apply_instrument_uncertainty), then `overrides` (options given on the command line).
struct UncertaintyOverrides {
  std::optional<double> calibration_pct, cosine_error_pct, albedo_uncertainty;
};
Result<dose::UncertaintySettings> uncertainty_settings(const std::string& station_path, dose::UncertaintySettings base,
                                                       const UncertaintyOverrides& overrides);

// The sources a Monte Carlo run perturbs (`--uncertainty-sources`, default all six): the analytic
// budget restricted to them is what its spread is compared with. The body resolution is a model
// error, never sampled.
struct MonteCarloSources {
  bool calibration = true, cosine = true, split = true, albedo = true, bearings = true;
  // Each run's bodies get view factors from their own scramble seed: needs a re-seeding provider
  // (ExposeDependencies::reseeded_bodies), and costs one view-factor pass per posture and run.
  bool view_factors = true;
  bool sampled(dose::UncertaintySource source) const;
  std::vector<std::string> names() const;  // dose::to_string of each sampled source, in budget order
};
// From source names (dose::to_string's, or "all"); errors name the unknown one and list the known.
Result<MonteCarloSources> parse_monte_carlo_sources(const std::vector<std::string>& names);
// The source names `--uncertainty-sources` takes.
std::vector<std::string> monte_carlo_source_names();

dose::ZoneUncertainty sampled_sources_only(const dose::ZoneUncertainty& u, const MonteCarloSources& sources);

// The same bodies as a run's provider, their view factors drawn with another scramble seed (never 0).
using ReseededBodies = std::function<Result<exposure::BodyProvider>(std::uint64_t view_factor_seed)>;

// The view-factor seed of Monte Carlo run `run` under `seed`: never 0 (0 is the unperturbed sampling).
std::uint64_t monte_carlo_view_factor_seed(std::uint64_t seed, int run);

struct MonteCarloZone {
  std::string zone;
  std::vector<double> total_jm2;  // one per run, sorted
  double percentile(double p) const;  // p in [0, 100], linear between order statistics
  double standard_deviation() const;  // over the runs (n - 1), 0 for fewer than two: the k = 1 spread
};

// Runs the buffered minutes `runs` times through new ProfileExposures of `profile`, each run with
// its own draws of the sampled `sources`: one calibration factor, one cosine-error multiplier and
// one albedo offset per run (fully correlated), one diffuse-split error per local day (independent
// between days), its own bearing seed, and its own view-factor seed (bodies from
// `reseeded(monte_carlo_view_factor_seed(seed, run))`; else every run shares `bodies`, cached).
// A source not sampled keeps its unperturbed value. Deterministic for a given `seed`; the draws of
// one source do not depend on which others are sampled. Refuses view_factors without `reseeded`.
Result<std::vector<MonteCarloZone>> run_uncertainty_monte_carlo(const std::vector<pipeline::PreparedMinute>& minutes,
                                                                const profile::Profile& profile,
                                                                const exposure::BodyProvider& bodies,
                                                                const ReseededBodies& reseeded,
                                                                const exposure::ExposureOptions& options,
                                                                const dose::UncertaintySettings& settings,
                                                                const MonteCarloSources& sources, int runs,
                                                                std::uint64_t seed);

}  // namespace uvdose::cli
