// A prepared minute's budget terms: horizontal direct, diffuse and reflected, how each was obtained.
#include "engine/pipeline/minute_budget.hpp"

#include <cmath>
#include <numbers>

namespace uvdose::pipeline {

dose::BudgetMinute budget_minute(const PreparedMinute& minute, const profile::Profile& profile, std::size_t period,
                                 double station_albedo) {
  const sky::Components& c = minute.components;
  const profile::Period& p = profile.periods.at(period);
  const double zenith = minute.sun.zenith_deg;
  dose::BudgetMinute m;
  m.zenith_deg = zenith;
  m.direct_horizontal_wm2 = zenith < 90 ? c.direct_normal_wm2 * std::cos(zenith * std::numbers::pi / 180.0) : 0.0;
  m.diffuse_wm2 = c.diffuse_wm2;
  m.diffuse_modelled = (c.flags & sky::kFlagDiffuseFromFraction) != 0;
  if (p.albedo) {
    m.reflected_wm2 = *p.albedo * c.global_wm2;
    m.reflected_modelled = true;
    m.albedo = *p.albedo;
  } else {
    m.reflected_wm2 = c.reflected_wm2;
    m.reflected_modelled = (c.flags & sky::kFlagReflectedFromAlbedo) != 0;
    m.albedo = station_albedo;
  }
  m.random_bearings = p.orientation.mode == profile::OrientationMode::random ? p.orientation.bearings : 0;
  return m;
}

void add_to_day_budget(dose::DayBudget& budget, const PreparedMinute& minute, const profile::Profile& profile,
                       std::optional<std::size_t> period, double station_albedo) {
  if (!period || (minute.components.flags & sky::kFlagMissing)) return;  // not dosed: no term
  budget.add_minute(budget_minute(minute, profile, *period, station_albedo), exposure::ProfileExposure::kMinuteS);
}

}  // namespace uvdose::pipeline
