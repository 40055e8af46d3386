// The inputs over which the solar position is valid, in one place: NREL SPA's own ranges (Reda and
// Andreas 2008, `validate_inputs` of spa.c), narrowed where the physics is narrower. Every check is
// written as "finite and inside", so NaN and infinities fail it (a plain `v < lo || v > hi` lets NaN
// through and printed "zenith_deg": null or a sunrise in year 1574).
#pragma once

#include <date/date.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <sstream>
#include <string>

#include "common/result.hpp"
#include "engine/solar/spa.hpp"

namespace uvdose::solar {

struct InputLimit {
  const char* field;  // the name a CSV column or a config key uses
  double lo, hi;      // inclusive
};

inline constexpr InputLimit kLatitudeLimit{"lat", -90.0, 90.0};
inline constexpr InputLimit kLongitudeLimit{"lon", -180.0, 180.0};
inline constexpr InputLimit kElevationLimit{"elevation_m", -1000.0, 9000.0};     // Dead Sea shore to above Everest
inline constexpr InputLimit kPressureLimit{"pressure_hpa", 1.0, 1200.0};
inline constexpr InputLimit kTemperatureLimit{"temperature_c", -90.0, 70.0};     // the recorded extremes
inline constexpr InputLimit kRefractionLimit{"refraction_deg", 0.0, 5.0};        // SPA: |x| <= 5; never negative
inline constexpr InputLimit kDeltaTLimit{"delta_t_s", -8000.0, 8000.0};          // SPA: |TT - UT1| <= 8000 s
// SPA requires |UT1 - UTC| < 1 s; leap seconds keep it within 0.9 s.
inline constexpr InputLimit kDeltaUt1Limit{"delta_ut1_s", -0.9, 0.9};
inline constexpr InputLimit kSlopeLimit{"slope_deg", -360.0, 360.0};              // SPA's bounds
inline constexpr InputLimit kAzimuthRotationLimit{"azimuth_rotation_deg", -360.0, 360.0};
inline constexpr InputLimit kUtcOffsetHoursLimit{"utc_offset_h", -18.0, 18.0};   // SPA's time-zone bound
inline constexpr int kFirstValidYear = -2000, kLastValidYear = 6000;             // SPA's validated years

inline bool within(double value, const InputLimit& limit) {
  return std::isfinite(value) && value >= limit.lo && value <= limit.hi;
}

// "<label>: <value> is outside [lo, hi]" (NaN printed as nan), or Ok.
inline Status check_limit(double value, const InputLimit& limit, const std::string& label) {
  if (within(value, limit)) return Ok{};
  std::ostringstream msg;
  msg << label << ": " << value << " is outside [" << limit.lo << ", " << limit.hi << "]";
  return make_error(msg.str());
}

// Observer and time scale together; `label` turns a field name into how the caller names it
// ("--lat", "field 'lat'").
inline Status check_inputs(const Observer& o, const TimeScale& ts,
                           const std::function<std::string(const char*)>& label) {
  const std::pair<double, const InputLimit*> checks[] = {
      {o.latitude_deg, &kLatitudeLimit},       {o.longitude_deg, &kLongitudeLimit},
      {o.elevation_m, &kElevationLimit},       {o.pressure_hpa, &kPressureLimit},
      {o.temperature_c, &kTemperatureLimit},   {o.atmos_refraction_deg, &kRefractionLimit},
      {o.slope_deg, &kSlopeLimit},             {o.azimuth_rotation_deg, &kAzimuthRotationLimit},
      {ts.delta_ut1_s, &kDeltaUt1Limit}};
  for (const auto& [v, limit] : checks)
    if (auto s = check_limit(v, *limit, label(limit->field)); !s) return s;
  if (ts.delta_t_s)
    if (auto s = check_limit(*ts.delta_t_s, kDeltaTLimit, label(kDeltaTLimit.field)); !s) return s;
  return Ok{};
}

// The year of `utc` (and of the local date at `offset`) inside SPA's validated years, and the offset
// inside its time-zone bound.
inline Status check_instant(std::chrono::sys_time<std::chrono::milliseconds> utc, std::chrono::minutes offset,
                            const std::string& label) {
  if (!within(offset.count() / 60.0, kUtcOffsetHoursLimit))
    return make_error(label + ": UTC offset " + std::to_string(offset.count() / 60.0) + " h is outside [-18, 18] h");
  using namespace std::chrono;
  for (auto t : {utc, utc + duration_cast<milliseconds>(offset)}) {
    const int year = int(date::year_month_day(floor<days>(t)).year());
    if (year < kFirstValidYear || year > kLastValidYear)
      return make_error(label + ": year " + std::to_string(year) + " is outside the solar position algorithm's " +
                        std::to_string(kFirstValidYear) + " to " + std::to_string(kLastValidYear));
  }
  return Ok{};
}

}  // namespace uvdose::solar
