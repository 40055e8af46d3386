// The uncertainty budget's terms of one prepared minute for one profile (engine/dose/uncertainty):
// what `uvdose expose` and uvdosed both add to a day's budget, so neither writes the step twice.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "engine/dose/uncertainty.hpp"
#include "engine/pipeline/minute_pipeline.hpp"
#include "engine/profile/profile.hpp"

namespace uvdose::pipeline {

// The ambient components of the minute as the profile's period `period` sees them (its own ground's
// albedo replaces the station's E_r, as ProfileExposure::add_minute does) and its bearing model.
dose::BudgetMinute budget_minute(const PreparedMinute& minute, const profile::Profile& profile, std::size_t period,
                                 double station_albedo);

// What a day budget needs beside the minutes: the instrument's figures and the station's albedo
// (the E_r model of minutes whose period has no ground of its own). uvdosed's loop and every
// replay of a stored day (DayReplay) are given the same one, so their U95 agree to the bit.
struct BudgetInputs {
  dose::UncertaintySettings settings;
  double station_albedo = 0;
  bool operator==(const BudgetInputs&) const = default;
};

// Adds one minute to a profile's day budget when the profile dosed it (a period in force and the
// minute not missing, as ProfileExposure::add_minute decides): the one step uvdosed's loop, its
// recovery, DayReplay and `uvdose expose` take, so a day's budget is the same sums in each.
void add_to_day_budget(dose::DayBudget& budget, const PreparedMinute& minute, const profile::Profile& profile,
                       std::optional<std::size_t> period, double station_albedo);

}  // namespace uvdose::pipeline
