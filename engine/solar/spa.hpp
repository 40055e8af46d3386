// NREL Solar Position Algorithm (Reda and Andreas, NREL/TP-560-34302, 2004, rev. 2008):
// topocentric sun position, incidence on a tilted surface, equation of time, rise/transit/set.
#pragma once

#include <optional>
#include <string_view>

namespace uvdose::solar {

// Where the sun is observed from, and the air it is seen through.
struct Observer {
  double latitude_deg = 0;       // [-90, 90], north positive
  double longitude_deg = 0;      // [-180, 180], east positive
  double elevation_m = 0;        // above sea level
  double pressure_hpa = 1013.25; // annual mean local pressure (refraction)
  double temperature_c = 15;     // annual mean local temperature (refraction)
  double atmos_refraction_deg = 0.5667;  // refraction at sunrise and sunset
  double slope_deg = 0;          // surface tilt from horizontal, for the incidence angle
  double azimuth_rotation_deg = 0;  // surface azimuth from south, eastward negative (SPA's gamma)
};

// Time scales: TT - UT1 and UT1 - UTC. When delta_t_s is empty the Espenak and Meeus
// polynomial for the instant's decimal year is used.
struct TimeScale {
  std::optional<double> delta_t_s;
  double delta_ut1_s = 0;
};

// Every intermediate quantity of the algorithm, named as in the report (angles in degrees).
struct SolarPosition {
  double jd = 0, jde = 0, jc = 0, jce = 0, jme = 0;
  double delta_t_s = 0;
  double l_deg = 0, b_deg = 0, r_au = 0;        // Earth heliocentric longitude, latitude, radius
  double theta_deg = 0, beta_deg = 0;           // geocentric longitude, latitude
  double delta_psi_deg = 0, delta_epsilon_deg = 0, epsilon_deg = 0;  // nutation, true obliquity
  double delta_tau_deg = 0, lambda_deg = 0;     // aberration, apparent sun longitude
  double nu_deg = 0;                            // apparent sidereal time at Greenwich
  double alpha_deg = 0, delta_deg = 0;          // geocentric right ascension, declination
  double h_deg = 0;                             // observer local hour angle
  double xi_deg = 0;                            // equatorial horizontal parallax
  double delta_alpha_deg = 0;                   // parallax in right ascension
  double alpha_prime_deg = 0, delta_prime_deg = 0, h_prime_deg = 0;  // topocentric
  double e0_deg = 0;                            // topocentric elevation without refraction
  double delta_e_deg = 0;                       // refraction correction applied
  double elevation_deg = 0, zenith_deg = 0;     // topocentric, refracted
  double azimuth_astro_deg = 0;                 // from south, westward
  double azimuth_deg = 0;                       // from north, eastward, [0, 360)
  double incidence_deg = 0;                     // on the surface of Observer::slope_deg
  double equation_of_time_min = 0;              // apparent minus mean solar time
};

// `unix_time_s` is UTC seconds since 1970 (proleptic Gregorian calendar).
SolarPosition solar_position(double unix_time_s, const Observer& observer, const TimeScale& time = {});

// Topocentric position only (zenith, azimuth, elevation), without refraction when
// `refraction` is false; faster entry point for the minute loop and the references.
struct SunDirection {
  double zenith_deg, azimuth_deg, elevation_deg;
};
SunDirection sun_direction(double unix_time_s, const Observer& observer, const TimeScale& time = {},
                           bool refraction = true);

enum class DayStatus { normal, polar_day, polar_night };
std::string_view to_string(DayStatus status);

// Sunrise, transit and sunset of the local civil date (year, month, day) in a zone of fixed
// offset `utc_offset_hours`, as SPA computes them (section A.2). Times are local hours in
// [0, 24). On a polar day or night only the transit is defined.
struct SunEvents {
  DayStatus status = DayStatus::normal;
  double transit_local_h = 0;
  std::optional<double> sunrise_local_h;
  std::optional<double> sunset_local_h;
  double transit_elevation_deg = 0;  // geocentric elevation at transit (refraction-free)
};
SunEvents sun_events(int year, int month, int day, double utc_offset_hours, const Observer& observer,
                     const TimeScale& time = {});

// Espenak and Meeus (NASA, 2006) polynomial expressions for Delta T = TT - UT, seconds,
// for a decimal year y = year + (month - 0.5) / 12.
double delta_t_espenak_meeus(double decimal_year);

// Julian day (UT) of a UTC unix time.
double julian_day(double unix_time_s);

}  // namespace uvdose::solar
