// NREL SPA, written from the published algorithm (Reda and Andreas, NREL/TP-560-34302).
// Step numbers in comments refer to section 3 of the report; rise/transit/set to appendix A.2.
#include "engine/solar/spa.hpp"

#include <algorithm>
#include <cmath>
#include <span>

#include "common/units.hpp"
#include "engine/solar/spa_terms.hpp"

namespace uvdose::solar {
namespace {

using units::deg_to_rad;
using units::rad_to_deg;

constexpr double kSunRadiusDeg = 0.26667;
constexpr double kUnixEpochJd = 2440587.5;
constexpr double kJ2000 = 2451545.0;

double limit_degrees(double deg) {
  double limited = std::fmod(deg, 360.0);
  return limited < 0 ? limited + 360.0 : limited;
}
double limit_degrees_pm180(double deg) {
  double limited = limit_degrees(deg);
  return limited > 180.0 ? limited - 360.0 : limited;
}
double limit_zero_to_one(double x) {
  double f = x - std::floor(x);
  return f;
}
double limit_minutes(double minutes) {
  if (minutes < -20.0) return minutes + 1440.0;
  if (minutes > 20.0) return minutes - 1440.0;
  return minutes;
}

double series(std::span<const terms::Term> table, double jme) {
  double sum = 0;
  for (const auto& t : table) sum += t.a * std::cos(t.b + t.c * jme);
  return sum;
}

// Horner evaluation of sum_k coefficient_k x^k over the series values.
template <std::size_t N>
double polynomial_in_jme(const double (&values)[N], double jme) {
  double acc = 0;
  for (std::size_t k = N; k-- > 0;) acc = acc * jme + values[k];
  return acc;
}

// Steps 3.2: Earth heliocentric longitude L (deg), latitude B (deg), radius R (AU).
void earth_heliocentric(double jme, SolarPosition& p) {
  const double l[] = {series(terms::L0, jme), series(terms::L1, jme), series(terms::L2, jme),
                      series(terms::L3, jme), series(terms::L4, jme), series(terms::L5, jme)};
  const double b[] = {series(terms::B0, jme), series(terms::B1, jme)};
  const double r[] = {series(terms::R0, jme), series(terms::R1, jme), series(terms::R2, jme),
                      series(terms::R3, jme), series(terms::R4, jme)};
  p.l_deg = limit_degrees(rad_to_deg(polynomial_in_jme(l, jme) / 1e8));
  p.b_deg = rad_to_deg(polynomial_in_jme(b, jme) / 1e8);
  p.r_au = polynomial_in_jme(r, jme) / 1e8;
}

// Step 3.4: nutation in longitude and obliquity (deg).
void nutation(double jce, SolarPosition& p) {
  auto cubic = [jce](double a, double b, double c, double d) {
    return a + jce * (b + jce * (c + jce * d));
  };
  const double x[5] = {
      cubic(297.85036, 445267.111480, -0.0019142, 1.0 / 189474.0),   // mean elongation moon-sun
      cubic(357.52772, 35999.050340, -0.0001603, -1.0 / 300000.0),   // mean anomaly of the sun
      cubic(134.96298, 477198.867398, 0.0086972, 1.0 / 56250.0),     // mean anomaly of the moon
      cubic(93.27191, 483202.017538, -0.0036825, 1.0 / 327270.0),    // moon argument of latitude
      cubic(125.04452, -1934.136261, 0.0020708, 1.0 / 450000.0)};    // moon ascending node
  double sum_psi = 0, sum_eps = 0;
  for (const auto& t : terms::kNutation) {
    double arg = 0;
    for (int j = 0; j < 5; ++j) arg += x[j] * t.y[j];
    arg = deg_to_rad(arg);
    sum_psi += (t.a + t.b * jce) * std::sin(arg);
    sum_eps += (t.c + t.d * jce) * std::cos(arg);
  }
  p.delta_psi_deg = sum_psi / 36000000.0;
  p.delta_epsilon_deg = sum_eps / 36000000.0;
}

// Step 3.5: true obliquity of the ecliptic (deg).
double true_obliquity(double jme, double delta_epsilon_deg) {
  const double u = jme / 10.0;
  const double coeff[] = {84381.448, -4680.93, -1.55, 1999.25, -51.38, -249.67,
                          -39.05,    7.12,     27.87, 5.79,    2.45};
  double e0 = polynomial_in_jme(coeff, u);
  return e0 / 3600.0 + delta_epsilon_deg;
}

// Steps 3.1-3.9: everything up to the geocentric right ascension and declination, and nu.
void geocentric(double jd, double delta_t_s, SolarPosition& p) {
  p.jd = jd;
  p.delta_t_s = delta_t_s;
  p.jde = jd + delta_t_s / 86400.0;
  p.jc = (jd - kJ2000) / 36525.0;
  p.jce = (p.jde - kJ2000) / 36525.0;
  p.jme = p.jce / 10.0;

  earth_heliocentric(p.jme, p);
  p.theta_deg = limit_degrees(p.l_deg + 180.0);
  p.beta_deg = -p.b_deg;

  nutation(p.jce, p);
  p.epsilon_deg = true_obliquity(p.jme, p.delta_epsilon_deg);
  p.delta_tau_deg = -20.4898 / (3600.0 * p.r_au);
  p.lambda_deg = p.theta_deg + p.delta_psi_deg + p.delta_tau_deg;

  const double nu0 = limit_degrees(280.46061837 + 360.98564736629 * (jd - kJ2000) +
                                   p.jc * p.jc * (0.000387933 - p.jc / 38710000.0));
  p.nu_deg = nu0 + p.delta_psi_deg * std::cos(deg_to_rad(p.epsilon_deg));

  const double lambda = deg_to_rad(p.lambda_deg);
  const double epsilon = deg_to_rad(p.epsilon_deg);
  const double beta = deg_to_rad(p.beta_deg);
  p.alpha_deg = limit_degrees(rad_to_deg(std::atan2(
      std::sin(lambda) * std::cos(epsilon) - std::tan(beta) * std::sin(epsilon), std::cos(lambda))));
  p.delta_deg = rad_to_deg(std::asin(std::sin(beta) * std::cos(epsilon) +
                                     std::cos(beta) * std::sin(epsilon) * std::sin(lambda)));
}

// Steps 3.10-3.14: topocentric coordinates, elevation with refraction, azimuth.
void topocentric(const Observer& o, bool refraction, SolarPosition& p) {
  p.h_deg = limit_degrees(p.nu_deg + o.longitude_deg - p.alpha_deg);
  p.xi_deg = 8.794 / (3600.0 * p.r_au);

  const double phi = deg_to_rad(o.latitude_deg);
  const double u = std::atan(0.99664719 * std::tan(phi));
  const double x = std::cos(u) + o.elevation_m / 6378140.0 * std::cos(phi);
  const double y = 0.99664719 * std::sin(u) + o.elevation_m / 6378140.0 * std::sin(phi);

  const double xi = deg_to_rad(p.xi_deg);
  const double h = deg_to_rad(p.h_deg);
  const double delta = deg_to_rad(p.delta_deg);
  const double delta_alpha =
      std::atan2(-x * std::sin(xi) * std::sin(h), std::cos(delta) - x * std::sin(xi) * std::cos(h));
  p.delta_alpha_deg = rad_to_deg(delta_alpha);
  p.alpha_prime_deg = p.alpha_deg + p.delta_alpha_deg;
  const double delta_prime = std::atan2((std::sin(delta) - y * std::sin(xi)) * std::cos(delta_alpha),
                                        std::cos(delta) - x * std::sin(xi) * std::cos(h));
  p.delta_prime_deg = rad_to_deg(delta_prime);
  p.h_prime_deg = p.h_deg - p.delta_alpha_deg;

  const double h_prime = deg_to_rad(p.h_prime_deg);
  p.e0_deg = rad_to_deg(std::asin(std::sin(phi) * std::sin(delta_prime) +
                                  std::cos(phi) * std::cos(delta_prime) * std::cos(h_prime)));
  p.delta_e_deg = 0;
  // Refraction only while the sun's upper limb can still be lifted above the horizon.
  if (refraction && p.e0_deg >= -(kSunRadiusDeg + o.atmos_refraction_deg)) {
    p.delta_e_deg = (o.pressure_hpa / 1010.0) * (283.0 / (273.0 + o.temperature_c)) * 1.02 /
                    (60.0 * std::tan(deg_to_rad(p.e0_deg + 10.3 / (p.e0_deg + 5.11))));
  }
  p.elevation_deg = p.e0_deg + p.delta_e_deg;
  p.zenith_deg = 90.0 - p.elevation_deg;

  p.azimuth_astro_deg = limit_degrees(rad_to_deg(
      std::atan2(std::sin(h_prime), std::cos(h_prime) * std::sin(phi) - std::tan(delta_prime) * std::cos(phi))));
  p.azimuth_deg = limit_degrees(p.azimuth_astro_deg + 180.0);
}

double incidence_deg(double zenith_deg, double azimuth_astro_deg, double slope_deg, double rotation_deg) {
  const double z = deg_to_rad(zenith_deg), w = deg_to_rad(slope_deg);
  double c = std::cos(z) * std::cos(w) +
             std::sin(w) * std::sin(z) * std::cos(deg_to_rad(azimuth_astro_deg - rotation_deg));
  return rad_to_deg(std::acos(std::clamp(c, -1.0, 1.0)));
}

// Appendix A.1: equation of time in minutes.
double equation_of_time_min(const SolarPosition& p) {
  const double m_coeff[] = {280.4664567, 360007.6982779, 0.03032028, 1.0 / 49931.0,
                            -1.0 / 15300.0, -1.0 / 2000000.0};
  const double m = limit_degrees(polynomial_in_jme(m_coeff, p.jme));
  const double e = m - 0.0057183 - p.alpha_deg + p.delta_psi_deg * std::cos(deg_to_rad(p.epsilon_deg));
  return limit_minutes(4.0 * e);
}

double resolve_delta_t(const TimeScale& time, double jd) {
  if (time.delta_t_s) return *time.delta_t_s;
  // Decimal year from the Julian day (Julian years around J2000 are close enough for Delta T).
  return delta_t_espenak_meeus(2000.0 + (jd - kJ2000) / 365.25);
}

}  // namespace

double julian_day(double unix_time_s) { return kUnixEpochJd + unix_time_s / 86400.0; }

SolarPosition solar_position(double unix_time_s, const Observer& observer, const TimeScale& time) {
  SolarPosition p;
  const double jd = julian_day(unix_time_s + time.delta_ut1_s);
  geocentric(jd, resolve_delta_t(time, jd), p);
  topocentric(observer, true, p);
  p.incidence_deg = incidence_deg(p.zenith_deg, p.azimuth_astro_deg, observer.slope_deg,
                                  observer.azimuth_rotation_deg);
  p.equation_of_time_min = equation_of_time_min(p);
  return p;
}

SunDirection sun_direction(double unix_time_s, const Observer& observer, const TimeScale& time,
                           bool refraction) {
  SolarPosition p;
  const double jd = julian_day(unix_time_s + time.delta_ut1_s);
  geocentric(jd, resolve_delta_t(time, jd), p);
  topocentric(observer, refraction, p);
  return {p.zenith_deg, p.azimuth_deg, p.elevation_deg};
}

std::string_view to_string(DayStatus status) {
  switch (status) {
    case DayStatus::normal: return "normal";
    case DayStatus::polar_day: return "polar_day";
    case DayStatus::polar_night: return "polar_night";
  }
  return "normal";
}

SunEvents sun_events(int year, int month, int day, double utc_offset_hours, const Observer& o,
                     const TimeScale& time) {
  // Julian day of 0 h UT on the civil date (days_from_civil, proleptic Gregorian).
  const int y = year - (month <= 2);
  const int era = (y >= 0 ? y : y - 399) / 400;
  const int yoe = y - era * 400;
  const int doy = (153 * (month + (month > 2 ? -3 : 9)) + 2) / 5 + day - 1;
  const int doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  const double days_since_epoch = static_cast<double>(era) * 146097 + doe - 719468;
  const double jd0 = kUnixEpochJd + days_since_epoch;
  const double delta_t_s = resolve_delta_t(time, jd0);

  SolarPosition at0;
  geocentric(jd0, delta_t_s, at0);
  const double nu = at0.nu_deg;

  // Geocentric alpha and delta at 0 TT of the day before, the day, and the day after.
  double alpha[3], delta[3];
  for (int i = 0; i < 3; ++i) {
    SolarPosition q;
    geocentric(jd0 + (i - 1), 0.0, q);
    alpha[i] = q.alpha_deg;
    delta[i] = q.delta_deg;
  }

  const double h0_prime = -(kSunRadiusDeg + o.atmos_refraction_deg);
  const double phi = deg_to_rad(o.latitude_deg);

  auto interpolate = [](const double (&v)[3], double n) {
    double a = v[1] - v[0], b = v[2] - v[1];
    if (std::fabs(a) >= 2.0) a = limit_zero_to_one(a);
    if (std::fabs(b) >= 2.0) b = limit_zero_to_one(b);
    return v[1] + n * (a + b + (b - a) * n) / 2.0;
  };
  // Local hour angle H' (deg, +-180) and elevation (deg) at day fraction m.
  struct AtM {
    double h_prime_deg, elevation_deg, delta_prime_deg;
  };
  auto at_fraction = [&](double m) {
    const double nu_m = nu + 360.985647 * m;
    const double n = m + delta_t_s / 86400.0;
    const double alpha_m = interpolate(alpha, n);
    const double delta_m = interpolate(delta, n);
    const double h_m = limit_degrees_pm180(nu_m + o.longitude_deg - alpha_m);
    const double dr = deg_to_rad(delta_m);
    const double elev = rad_to_deg(std::asin(std::sin(phi) * std::sin(dr) +
                                             std::cos(phi) * std::cos(dr) * std::cos(deg_to_rad(h_m))));
    return AtM{h_m, elev, delta_m};
  };
  auto to_local_hours = [utc_offset_hours](double day_fraction) {
    return 24.0 * limit_zero_to_one(day_fraction + utc_offset_hours / 24.0);
  };

  SunEvents events;
  const double m0 = limit_zero_to_one((alpha[1] - o.longitude_deg - nu) / 360.0);
  const AtM transit = at_fraction(m0);
  events.transit_local_h = to_local_hours(m0 - transit.h_prime_deg / 360.0);
  events.transit_elevation_deg = transit.elevation_deg;

  const double dr0 = deg_to_rad(delta[1]);
  const double cos_h0 =
      (std::sin(deg_to_rad(h0_prime)) - std::sin(phi) * std::sin(dr0)) / (std::cos(phi) * std::cos(dr0));
  if (!(std::fabs(cos_h0) <= 1.0)) {  // also catches the poles, where cos(phi) = 0
    const bool sun_up = std::sin(phi) * std::sin(dr0) > std::sin(deg_to_rad(h0_prime));
    events.status = sun_up ? DayStatus::polar_day : DayStatus::polar_night;
    return events;
  }
  const double h0 = rad_to_deg(std::acos(cos_h0));  // in [0, 180]
  auto refine = [&](double m_approx) {
    const double m = limit_zero_to_one(m_approx);
    const AtM a = at_fraction(m);
    return m + (a.elevation_deg - h0_prime) /
                   (360.0 * std::cos(deg_to_rad(a.delta_prime_deg)) * std::cos(phi) *
                    std::sin(deg_to_rad(a.h_prime_deg)));
  };
  events.sunrise_local_h = to_local_hours(refine(m0 - h0 / 360.0));
  events.sunset_local_h = to_local_hours(refine(m0 + h0 / 360.0));
  return events;
}

}  // namespace uvdose::solar
