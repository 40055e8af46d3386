// expose's uncertainty: settings from [[instrument]] and options, per-minute budget terms, and the
// Monte Carlo re-runs with perturbed components (a deterministic normal stream per seed and run).
#include "expose/expose_uncertainty.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <utility>

#include "drivers/instrument_config.hpp"
#include "station/daemon_config.hpp"

namespace uvdose::cli {

Result<dose::UncertaintySettings> uncertainty_settings(const std::string& station_path, dose::UncertaintySettings base,
                                                       const UncertaintyOverrides& overrides) {
  if (!station_path.empty()) {
    auto instruments = drivers::load_instruments(station_path);
    if (!instruments) return instruments.error();
    config::apply_instrument_uncertainty(*instruments, base);
  }
  if (overrides.calibration_pct) base.calibration_pct = *overrides.calibration_pct;
  if (overrides.cosine_error_pct) {
    base.cosine_error_pct = *overrides.cosine_error_pct;
    base.cosine_table.clear();  // the option names one figure for every zenith
  }
  if (overrides.albedo_uncertainty) base.albedo_uncertainty = *overrides.albedo_uncertainty;
  if (auto st = dose::validate(base, station_path.empty() ? std::string("uvdose expose options") : station_path); !st)
    return st.error();
  return base;
}

namespace {
// Each sampled source and its flag, in budget order: the one table sampled(), names() and the
// parser read (body resolution is not sampled: no run can draw another mesh's error).
constexpr std::pair<dose::UncertaintySource, bool MonteCarloSources::*> kSampleable[] = {
    {dose::UncertaintySource::calibration, &MonteCarloSources::calibration},
    {dose::UncertaintySource::cosine, &MonteCarloSources::cosine},
    {dose::UncertaintySource::split, &MonteCarloSources::split},
    {dose::UncertaintySource::view_factors, &MonteCarloSources::view_factors},
    {dose::UncertaintySource::bearings, &MonteCarloSources::bearings},
    {dose::UncertaintySource::albedo, &MonteCarloSources::albedo}};
}  // namespace

bool MonteCarloSources::sampled(dose::UncertaintySource source) const {
  for (const auto& [s, flag] : kSampleable)
    if (s == source) return this->*flag;
  return false;
}

std::vector<std::string> MonteCarloSources::names() const {
  std::vector<std::string> out;
  for (const auto& [source, flag] : kSampleable)
    if (this->*flag) out.emplace_back(dose::to_string(source));
  return out;
}

std::vector<std::string> monte_carlo_source_names() { return MonteCarloSources{}.names(); }

Result<MonteCarloSources> parse_monte_carlo_sources(const std::vector<std::string>& names) {
  MonteCarloSources chosen{false, false, false, false, false, false};
  if (names.empty()) return make_error("--uncertainty-sources: no source named (give all or some of " +
                                       fmt::format("{}", fmt::join(monte_carlo_source_names(), ", ")) + ")");
  for (const std::string& name : names) {
    if (name == "all") return MonteCarloSources{};
    bool known = false;
    for (const auto& [source, flag] : kSampleable)
      if (name == dose::to_string(source)) {
        chosen.*flag = true;
        known = true;
      }
    if (!known)
      return make_error(fmt::format("--uncertainty-sources: '{}' is not a sampled source (all, {})", name,
                                    fmt::join(monte_carlo_source_names(), ", ")));
  }
  return chosen;
}

dose::ZoneUncertainty sampled_sources_only(const dose::ZoneUncertainty& u, const MonteCarloSources& sources) {
  dose::ZoneUncertainty s = u;
  for (int i = 0; i < dose::kUncertaintySourceCount; ++i)
    if (!sources.sampled(static_cast<dose::UncertaintySource>(i))) s.u_jm2_by_source[static_cast<std::size_t>(i)] = 0;
  return s;
}

std::uint64_t monte_carlo_view_factor_seed(std::uint64_t seed, int run) {
  // Wraps modulo 2^64 for any seed (the option takes every uint64); 0 would be the unperturbed sampling.
  const std::uint64_t s = seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(run) + 1;
  return s ? s : 1;
}

double MonteCarloZone::percentile(double p) const {
  if (total_jm2.empty()) return 0;
  const double rank = std::clamp(p, 0.0, 100.0) / 100.0 * static_cast<double>(total_jm2.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(rank));
  const std::size_t hi = std::min(lo + 1, total_jm2.size() - 1);
  return total_jm2[lo] + (rank - static_cast<double>(lo)) * (total_jm2[hi] - total_jm2[lo]);
}

double MonteCarloZone::standard_deviation() const {
  if (total_jm2.size() < 2) return 0;
  double mean = 0;
  for (double v : total_jm2) mean += v / static_cast<double>(total_jm2.size());
  double squares = 0;
  for (double v : total_jm2) squares += (v - mean) * (v - mean);
  return std::sqrt(squares / static_cast<double>(total_jm2.size() - 1));
}

namespace {

// Standard normal draws from splitmix64 and Box-Muller: the same numbers on every platform
// (std::normal_distribution's algorithm is the library's choice).
class NormalStream {
 public:
  explicit NormalStream(std::uint64_t seed) : state_(seed) {}
  double next() {
    if (spare_) {
      const double s = *spare_;
      spare_.reset();
      return s;
    }
    const double u1 = std::max(uniform(), 0x1.0p-53), u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2 * std::numbers::pi * u2);
    return r * std::cos(2 * std::numbers::pi * u2);
  }

 private:
  double uniform() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  }
  std::uint64_t state_;
  std::optional<double> spare_;
};

}  // namespace

Result<std::vector<MonteCarloZone>> run_uncertainty_monte_carlo(const std::vector<pipeline::PreparedMinute>& minutes,
                                                                const profile::Profile& profile,
                                                                const exposure::BodyProvider& bodies,
                                                                const ReseededBodies& reseeded,
                                                                const exposure::ExposureOptions& options,
                                                                const dose::UncertaintySettings& settings,
                                                                const MonteCarloSources& sources, int runs,
                                                                std::uint64_t seed) {
  if (sources.view_factors && !reseeded)
    return make_error("the uncertainty Monte Carlo cannot sample view_factors: these bodies have no re-seeded view factors "
                      "(leave view_factors out of --uncertainty-sources)");
  const exposure::BodyProvider cached = exposure::caching_provider(bodies);
  std::vector<MonteCarloZone> zones;
  for (int run = 0; run < runs; ++run) {
    // Every draw is made whether its source is sampled or not: a source's draws stay the same
    // whichever others are sampled (the runs of `--uncertainty-sources X` are those of all, for X).
    NormalStream normal(seed * 0x100000001B3ull + static_cast<std::uint64_t>(run) + 1);
    const double calibration_draw = normal.next(), cosine_draw_all = normal.next(), albedo_draw = normal.next();
    const double calibration = 1.0 + (sources.calibration ? settings.calibration_pct / 100.0 * calibration_draw : 0.0);
    const double cosine_draw = sources.cosine ? cosine_draw_all : 0.0;
    const double albedo_offset = sources.albedo ? settings.albedo_uncertainty * albedo_draw : 0.0;
    std::map<date::local_days, double> split_draw;  // one per local day of the profile

    profile::Profile perturbed = profile;
    for (auto& p : perturbed.periods)
      if (p.albedo) p.albedo = std::clamp(*p.albedo + albedo_offset, 0.0, 1.0);
    exposure::ExposureOptions o = options;
    o.report_increments = false;
    o.bearing_seed = sources.bearings ? seed * 1000003ull + static_cast<std::uint64_t>(run) + 1 : options.bearing_seed;
    exposure::BodyProvider run_bodies = cached;
    if (sources.view_factors) {
      // This run's own draw of every body's view-factor directions (bodies freed when the run ends).
      auto fresh = reseeded(monte_carlo_view_factor_seed(seed, run));
      if (!fresh) return fresh.error();
      run_bodies = std::move(*fresh);
    }
    auto created = exposure::ProfileExposure::create(std::move(perturbed), run_bodies, o);
    if (!created) return created.error();
    exposure::ProfileExposure& pe = *created;
    dose::DoseAccumulator total = pe.new_accumulator();

    for (const pipeline::PreparedMinute& m : minutes) {
      sky::Components c = m.components;
      const double zenith = m.sun.zenith_deg;
      const double mu = zenith < 90 ? std::cos(zenith * std::numbers::pi / 180.0) : 0.0;
      const date::local_days day = profile.local_day(m.minute_start_utc);
      auto [it, fresh] = split_draw.try_emplace(day, 0.0);
      if (fresh) it->second = normal.next() * (sources.split ? 1.0 : 0.0);
      // The diffuse error moves light between diffuse and direct (the measured global stays); the
      // cosine error is the direct beam's; the calibration scales every reading.
      const double split_pct = (c.flags & sky::kFlagDiffuseFromFraction) ? settings.diffuse_modelled_pct : settings.diffuse_measured_pct;
      const double diffuse = std::max(0.0, c.diffuse_wm2 * (1.0 + split_pct / 100.0 * it->second));
      double direct_h = std::max(0.0, c.direct_normal_wm2 * mu - (diffuse - c.diffuse_wm2));
      if (c.direct_normal_wm2 <= 0) direct_h = 0;  // no beam (night, low sun): nothing to move it into
      direct_h *= 1.0 + dose::cosine_error_pct_at(settings, zenith) / 100.0 * cosine_draw;
      c.diffuse_wm2 = calibration * diffuse;
      c.direct_normal_wm2 = mu > 0 ? calibration * direct_h / mu : 0.0;
      c.global_wm2 = calibration * (direct_h + diffuse);
      if (c.flags & sky::kFlagReflectedFromAlbedo) {
        const double albedo = c.global_wm2 > 0 && m.components.global_wm2 > 0 ? m.components.reflected_wm2 / m.components.global_wm2 : 0.0;
        c.reflected_wm2 = std::max(0.0, albedo + albedo_offset) * c.global_wm2;
      } else {
        c.reflected_wm2 *= calibration;
      }
      pe.add_minute({m.minute_start_utc, c, m.sun_geometry()}, total);
    }
    if (zones.empty())
      for (std::uint16_t z : pe.zones_read()) zones.push_back({pe.layout().zone_names[z], {}});
    const auto& read = pe.zones_read();
    for (std::size_t i = 0; i < read.size(); ++i) zones[i].total_jm2.push_back(total.zone_dose(read[i]).mean.total_jm2());
  }
  for (auto& z : zones) std::sort(z.total_jm2.begin(), z.total_jm2.end());
  return zones;
}

}  // namespace uvdose::cli
