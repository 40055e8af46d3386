// The uncertainty budget of zone doses: per-source sensitivities of a day's zone dose and the
// day-to-day propagation (linear for correlated sources, quadrature for independent ones).
#include "engine/dose/uncertainty.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/visibility/sky_sampling.hpp"

namespace uvdose::dose {

std::string_view to_string(UncertaintySource source) {
  switch (source) {
    case UncertaintySource::calibration: return "calibration";
    case UncertaintySource::cosine: return "cosine";
    case UncertaintySource::split: return "split";
    case UncertaintySource::view_factors: return "view_factors";
    case UncertaintySource::body_resolution: return "body_resolution";
    case UncertaintySource::bearings: return "bearings";
    case UncertaintySource::albedo: return "albedo";
  }
  return "?";
}

Correlation day_to_day_correlation(UncertaintySource source) {
  switch (source) {
    case UncertaintySource::split:
    case UncertaintySource::bearings: return Correlation::independent;
    default: return Correlation::full;
  }
}

namespace {
std::string value_text(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}
}  // namespace

Status validate(const UncertaintySettings& s, const std::string& where) {
  auto check = [&](const char* key, double v, double hi) -> Status {
    if (!std::isfinite(v) || v < 0 || v > hi)
      return make_error(where + ": " + key + " = " + value_text(v) + " is not a finite number in [0, " + value_text(hi) + "]");
    return Ok{};
  };
  for (auto st : {check("calibration_uncertainty_pct", s.calibration_pct, 100), check("cosine_error_pct", s.cosine_error_pct, 100),
                  check("diffuse_measured_pct", s.diffuse_measured_pct, 100),
                  check("diffuse_modelled_pct", s.diffuse_modelled_pct, 100), check("albedo_uncertainty", s.albedo_uncertainty, 1),
                  check("view_factor_pct", s.view_factor_pct, 100), check("body_resolution_pct", s.body_resolution_pct, 100)})
    if (!st) return st;
  double previous = -1;
  for (std::size_t i = 0; i < s.cosine_table.size(); ++i) {
    const auto& p = s.cosine_table[i];
    const std::string key = "cosine_error_table[" + std::to_string(i) + "]";
    if (!std::isfinite(p.zenith_deg) || p.zenith_deg < 0 || p.zenith_deg > 90 || p.zenith_deg <= previous)
      return make_error(where + ": " + key + " zenith " + value_text(p.zenith_deg) +
                        " is not a zenith in [0, 90] deg above the previous row's");
    if (auto st = check((key + " error_pct").c_str(), p.error_pct, 100); !st) return st;
    previous = p.zenith_deg;
  }
  return Ok{};
}

double cosine_error_pct_at(const UncertaintySettings& s, double zenith_deg) {
  const auto& t = s.cosine_table;
  if (t.empty()) return s.cosine_error_pct;
  if (zenith_deg <= t.front().zenith_deg) return t.front().error_pct;
  if (zenith_deg >= t.back().zenith_deg) return t.back().error_pct;
  const auto hi = std::upper_bound(t.begin(), t.end(), zenith_deg, [](double z, const CosineErrorPoint& p) { return z < p.zenith_deg; });
  const auto lo = hi - 1;
  const double f = (zenith_deg - lo->zenith_deg) / (hi->zenith_deg - lo->zenith_deg);
  return lo->error_pct + f * (hi->error_pct - lo->error_pct);
}

double view_factor_sampling_pct(int directions) {
  // The Monte Carlo over view-factor seeds on the MakeHuman body (docs/validation.md) measured
  // 0.809 % at N = 32 and 0.174 % at N = 256: N^-0.74, a scrambled net's N^-3/4 at vertices partly
  // blocked, and 11.1 = 0.174 x 256^0.75. The parametric mannequin's 12.3 / N (0.096 % at 128
  // against 1,024 directions) falls faster and is below it at every N: the larger law is kept.
  return directions > 0 ? 11.1 * std::pow(double(directions), -0.75) : 100.0;
}

double view_factor_sampling_pct(int directions, int ground_directions, double albedo) {
  if (directions <= 0) return 100.0;
  const int ground = ground_directions > 0 ? std::min(ground_directions, directions) : directions;
  // The measured law holds with both sides at N; a ground side of M < N adds its extra variance,
  // weighted by the reflected term's size against the diffuse one's (albedo / f, f the dose-weighted
  // diffuse fraction of visibility::ground_directions_for).
  const double weight = std::max(albedo, 0.0) / visibility::kDoseWeightedDiffuseFraction;
  const double extra = weight * weight * (std::pow(double(ground), -1.5) - std::pow(double(directions), -1.5));
  return 11.1 * std::sqrt(std::pow(double(directions), -1.5) + extra);
}

double body_resolution_pct(std::string_view level) {
  if (level == "full" || level == "standard") return 2.0;
  if (level == "medium") return 3.49;
  if (level == "coarse") return 7.52;
  // A vertex count: the level whose count it does not exceed (coarse 3,604, medium 5,977, full 13,380).
  long count = 0;
  for (char c : level) {
    if (c < '0' || c > '9') return 7.52;
    count = count * 10 + (c - '0');
    if (count > 1000000) break;
  }
  if (level.empty()) return 7.52;
  if (count >= 13380) return 2.0;
  if (count >= 5977) return 3.49;
  return 7.52;
}

double bearing_sampling_pct(int bearings) {
  return bearings > 0 ? 0.020 * std::sqrt(16.0 / bearings) : 0.0;
}

double ZoneUncertainty::u_jm2() const {
  double s = 0;
  for (double u : u_jm2_by_source) s += u * u;
  return std::sqrt(s);
}

DayBudget::DayBudget(UncertaintySettings settings) : settings_(std::move(settings)) {}

void DayBudget::add_minute(const BudgetMinute& m, double duration_s) {
  const double b = m.direct_horizontal_wm2 * duration_s, d = m.diffuse_wm2 * duration_s, r = m.reflected_wm2 * duration_s;
  direct_jm2_.add(b);
  diffuse_jm2_.add(d);
  reflected_jm2_.add(r);
  cosine_weighted_jm2_.add(cosine_error_pct_at(settings_, m.zenith_deg) / 100.0 * b);
  // A diffuse error moves light between diffuse and direct: the global (their sum) is what was measured.
  split_weighted_jm2_.add((m.diffuse_modelled ? settings_.diffuse_modelled_pct : settings_.diffuse_measured_pct) / 100.0 * d);
  if (m.reflected_modelled) {
    // dE_r = u_albedo x E_g, E_g = E_b cos z + E_d (the albedo multiplies the global).
    albedo_weighted_jm2_.add(settings_.albedo_uncertainty * (b + d));
  }
  bearing_weighted_jm2_.add(bearing_sampling_pct(m.random_bearings) / 100.0 * b);
}

void DayBudget::reset() { *this = DayBudget(std::move(settings_)); }

ZoneUncertainty DayBudget::zone(const ComponentDoses& z) const {
  ZoneUncertainty u;
  auto set = [&](UncertaintySource s, double v) { u.u_jm2_by_source[static_cast<int>(s)] = std::fabs(v); };
  // The zone's sensitivity to each ambient component: its dose of that component per unit of ambient.
  auto per = [](double zone_jm2, const NeumaierSum& ambient) { return ambient.value() > 0 ? zone_jm2 / ambient.value() : 0.0; };
  const double per_direct = per(z.direct_jm2, direct_jm2_), per_diffuse = per(z.diffuse_jm2, diffuse_jm2_);
  const double per_reflected = per(z.reflected_jm2, reflected_jm2_);
  const double total = z.total_jm2();
  set(UncertaintySource::calibration, settings_.calibration_pct / 100.0 * total);
  set(UncertaintySource::cosine, per_direct * cosine_weighted_jm2_.value());
  set(UncertaintySource::split, split_weighted_jm2_.value() * (per_diffuse - per_direct));
  set(UncertaintySource::view_factors, settings_.view_factor_pct / 100.0 * total);
  set(UncertaintySource::body_resolution, settings_.body_resolution_pct / 100.0 * total);
  set(UncertaintySource::bearings, per_direct * bearing_weighted_jm2_.value());
  set(UncertaintySource::albedo, per_reflected * albedo_weighted_jm2_.value());
  return u;
}

void UncertaintySum::add(const ZoneUncertainty& day) {
  for (int i = 0; i < kUncertaintySourceCount; ++i) {
    const double u = day.u_jm2_by_source[static_cast<std::size_t>(i)];
    if (day_to_day_correlation(static_cast<UncertaintySource>(i)) == Correlation::full)
      linear_jm2_[static_cast<std::size_t>(i)] += u;
    else
      squares_jm2sq_[static_cast<std::size_t>(i)] += u * u;
  }
}

ZoneUncertainty UncertaintySum::total() const {
  ZoneUncertainty u;
  for (std::size_t i = 0; i < u.u_jm2_by_source.size(); ++i) u.u_jm2_by_source[i] = linear_jm2_[i] + std::sqrt(squares_jm2sq_[i]);
  return u;
}

}  // namespace uvdose::dose
