// Physical constants and unit conversions of erythemally weighted UV (DESIGN.md section 3).
#pragma once

#include <array>
#include <numbers>

namespace uvdose::units {

inline constexpr double kUviPerWm2 = 40.0;            // UVI = 40 m2/W x E_ery
inline constexpr double kWm2PerMedPerHour = 0.0583;   // Solar Light: 1 MED/h = 0.0583 W/m2
inline constexpr double kJm2PerMed501 = 210.0;        // Solar Light's MED used by the 501
inline constexpr double kJm2PerSed = 100.0;           // standard erythemal dose
// The physical range of an erythemally weighted irradiance reading, W/m2: from a small negative
// dark offset at night to about 1.5 W/m2 (UV index 60; the highest measured on Earth is near 43).
// A value outside is an instrument, unit or transfer error, never a dose (a mW/m2 file read as
// W/m2 gives values of tens to hundreds). Drivers and the sky derivation both apply it.
inline constexpr double kMinPlausibleWm2 = -0.01;
inline constexpr double kMaxPlausibleWm2 = 1.5;
// The physical range of a radiometer's detector temperature, degC: a reading outside is a sensor
// or transfer fault, never a temperature (the detector is then treated as out of its band).
inline constexpr double kMinPlausibleDetectorC = -60.0;
inline constexpr double kMaxPlausibleDetectorC = 100.0;
// Minimal erythemal dose per Fitzpatrick skin type I..VI, J/m2.
inline constexpr std::array<double, 6> kSkinTypeMedJm2 = {200, 250, 300, 450, 600, 1000};

inline constexpr double kDegPerRad = 180.0 / std::numbers::pi;
inline constexpr double kRadPerDeg = std::numbers::pi / 180.0;

constexpr double deg_to_rad(double deg) { return deg * kRadPerDeg; }
constexpr double rad_to_deg(double rad) { return rad * kDegPerRad; }

constexpr double uvi_to_wm2(double uvi) { return uvi / kUviPerWm2; }
constexpr double wm2_to_uvi(double irradiance_wm2) { return irradiance_wm2 * kUviPerWm2; }
constexpr double med_per_hour_to_wm2(double med_h) { return med_h * kWm2PerMedPerHour; }

}  // namespace uvdose::units
