// The GUM uncertainty budget of a zone dose: the standard uncertainty (k = 1) each source gives a
// zone's day dose, and its propagation through the sums over minutes and days with stated correlations.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "common/result.hpp"
#include "engine/dose/accumulator.hpp"
#include "engine/dose/neumaier.hpp"

namespace uvdose::dose {

enum class UncertaintySource : int { calibration = 0, cosine, split, view_factors, body_resolution, bearings, albedo };
inline constexpr int kUncertaintySourceCount = 7;
std::string_view to_string(UncertaintySource source);

// How the errors of one source in successive sums relate. Within a day every source is taken as
// fully correlated over its minutes (the same calibration, cosine response, ground, body and view
// factors serve every minute); between days this decides: fully correlated errors add linearly,
// independent ones in quadrature.
enum class Correlation { full, independent };
// calibration, cosine, view_factors, body_resolution, albedo: full (one instrument, one ground,
// one body); split (the sky of the day decides the diffuse error) and bearings (each day draws
// its own bearing offsets): independent.
Correlation day_to_day_correlation(UncertaintySource source);

struct CosineErrorPoint {
  double zenith_deg = 0;
  double error_pct = 0;  // standard uncertainty of the direct beam's reading at that zenith, %
  bool operator==(const CosineErrorPoint&) const = default;
};

// Every figure is a standard uncertainty (k = 1). The defaults and their sources are in
// docs/validation.md ("Uncertainty budget").
struct UncertaintySettings {
  double calibration_pct = 5.0;   // [[instrument]] calibration_uncertainty_pct
  double cosine_error_pct = 2.3;  // [[instrument]] cosine_error_pct: +-4 % rectangular
  std::vector<CosineErrorPoint> cosine_table;  // [[instrument]] cosine_error_table; non-empty: replaces cosine_error_pct
  double diffuse_measured_pct = 5.0;   // a measured diffuse (shadow band or disc) against the truth
  double diffuse_modelled_pct = 20.0;  // a diffuse fraction applied to global-only records
  double albedo_uncertainty = 0.02;    // absolute, on the albedo that models E_r ([sky] albedo_uncertainty)
  double view_factor_pct = 0.292;      // from view_factor_sampling_pct(N): N = 128
  double body_resolution_pct = 7.52;   // from body_resolution_pct(level)
  bool operator==(const UncertaintySettings&) const = default;
};

// Refuses NaN, infinite and negative figures (and a cosine table out of zenith order), naming
// `where` (the file or option) and the key with its value.
Status validate(const UncertaintySettings& settings, const std::string& where);

// The cosine error at a zenith: the table linearly interpolated (flat beyond its ends), or the constant.
double cosine_error_pct_at(const UncertaintySettings& settings, double zenith_deg);
// View-factor sampling with N directions, % of a zone's dose (RMS over the lit zones): 11.1 N^-3/4,
// the MakeHuman body's Monte Carlo over view-factor seeds (0.809 % at N = 32, 0.174 % at 256,
// docs/validation.md); the parametric mannequin's 12.3 / N (docs/performance.md) lies below it.
double view_factor_sampling_pct(int directions);
// The same with the ground side on `ground_directions` of them (visibility::SkySampling::
// ground_directions; 0: all) on ground of erythemal albedo `albedo`: the ground's extra variance
// weighted by the reflected term against the diffuse one.
double view_factor_sampling_pct(int directions, int ground_directions, double albedo);
// Body resolution (docs/performance.md, issue 23's table, lit zones' RMS against full on a clear
// day): coarse 7.52 %, medium 3.49 %, full 2 % (the bound full is held to). A vertex count takes the
// level it does not exceed. Unknown names: the coarse figure (the conservative one).
double body_resolution_pct(std::string_view level);
// The day-dose error of K random bearings with moving offsets (docs/performance.md: 0.020 % RMS at
// K = 16 against K = 128), scaled as sqrt(16 / K); 0 for K <= 0 (no random bearing).
double bearing_sampling_pct(int bearings);

// What one dosed minute contributes to the budget: the ambient horizontal components (the zone's
// share of each is taken as the day's share: its sensitivities are the zone's component doses over
// the ambient ones), and how they were obtained.
struct BudgetMinute {
  double direct_horizontal_wm2 = 0;  // E_b cos z
  double diffuse_wm2 = 0;
  double reflected_wm2 = 0;
  double zenith_deg = 0;
  bool diffuse_modelled = false;    // from a diffuse fraction, not measured
  bool reflected_modelled = false;  // E_r = albedo x E_g
  double albedo = 0;                // the albedo that modelled E_r
  int random_bearings = 0;          // K of an orientation `random` period (0: bearing not random)
};

// One zone's budget over one sum (a day or a longer period), J/m2 at k = 1 per source.
struct ZoneUncertainty {
  std::array<double, kUncertaintySourceCount> u_jm2_by_source{};
  double u_jm2() const;  // combined: sources independent of one another, in quadrature
  double U95_jm2() const { return 2.0 * u_jm2(); }  // k = 2
  double of(UncertaintySource s) const { return u_jm2_by_source[static_cast<int>(s)]; }
};

// The minutes of one day (reset at the profile's local midnight, as its daily accumulator).
class DayBudget {
 public:
  explicit DayBudget(UncertaintySettings settings);
  const UncertaintySettings& settings() const { return settings_; }
  void add_minute(const BudgetMinute& minute, double duration_s);
  void reset();
  // The budget of a zone whose dose over the same minutes is `zone`.
  ZoneUncertainty zone(const ComponentDoses& zone) const;

 private:
  UncertaintySettings settings_;
  // Ambient horizontal doses, J/m2, and the same weighted by each minute's relative uncertainty.
  NeumaierSum direct_jm2_, diffuse_jm2_, reflected_jm2_;
  NeumaierSum cosine_weighted_jm2_, split_weighted_jm2_, albedo_weighted_jm2_, bearing_weighted_jm2_;
};

// The sum of a zone's day budgets over several days: each source by its day-to-day correlation.
class UncertaintySum {
 public:
  void add(const ZoneUncertainty& day);
  ZoneUncertainty total() const;
  void reset() { *this = {}; }

 private:
  std::array<double, kUncertaintySourceCount> linear_jm2_{};
  std::array<double, kUncertaintySourceCount> squares_jm2sq_{};
};

}  // namespace uvdose::dose
