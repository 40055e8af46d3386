// SPA against the report's worked example (Reda and Andreas 2008, table A5.1) and against
// rise/transit/set published by NREL's SPA calculator.
#include <gtest/gtest.h>

#include <cmath>

#include "common/time.hpp"
#include "engine/solar/spa.hpp"

namespace uvdose::solar {
namespace {

double unix_of(const char* iso) { return to_unix_seconds(parse_iso8601(iso).value().utc); }

Observer golden() {
  Observer o;
  o.latitude_deg = 39.742476;
  o.longitude_deg = -105.1786;
  o.elevation_m = 1830.14;
  o.pressure_hpa = 820;
  o.temperature_c = 11;
  o.slope_deg = 30;
  o.azimuth_rotation_deg = -10;
  o.atmos_refraction_deg = 0.5667;
  return o;
}

// Local hours h:m:s to hours.
double hms(int h, int m, int s) { return h + m / 60.0 + s / 3600.0; }

TEST(SolarSpa, ReportExampleMatchesEveryPrintedValue) {
  const auto p = solar_position(unix_of("2003-10-17T12:30:30-07:00"), golden(), TimeScale{67.0, 0.0});
  // Each value to the precision printed in the report (half a unit of the last digit).
  EXPECT_NEAR(p.jd, 2452930.312847, 0.5e-6);
  EXPECT_NEAR(p.l_deg, 24.0182616917, 0.5e-10);
  EXPECT_NEAR(p.b_deg, -0.0001011219, 0.5e-10);
  EXPECT_NEAR(p.r_au, 0.9965422974, 0.5e-10);
  EXPECT_NEAR(p.delta_psi_deg, -0.00399840, 0.5e-8);
  EXPECT_NEAR(p.delta_epsilon_deg, 0.00166657, 0.5e-8);
  EXPECT_NEAR(p.epsilon_deg, 23.440465, 0.5e-6);
  EXPECT_NEAR(p.h_deg, 11.105902, 0.5e-6);
  EXPECT_NEAR(p.zenith_deg, 50.111622, 0.5e-6);
  EXPECT_NEAR(p.azimuth_deg, 194.340241, 0.5e-6);
  EXPECT_NEAR(p.incidence_deg, 25.187000, 0.5e-6);
  // Further values of table A5.1.
  EXPECT_NEAR(p.theta_deg, 204.0182616917, 0.5e-10);
  EXPECT_NEAR(p.lambda_deg, 204.0085519281, 0.5e-10);
  EXPECT_NEAR(p.nu_deg, 318.5119, 0.5e-4);
  EXPECT_NEAR(p.alpha_deg, 202.22741, 0.5e-5);
  EXPECT_NEAR(p.delta_deg, -9.31434, 0.5e-5);
  EXPECT_NEAR(p.alpha_prime_deg, 202.22704, 0.5e-5);
  EXPECT_NEAR(p.delta_prime_deg, -9.316179, 0.5e-6);
  EXPECT_NEAR(p.h_prime_deg, p.h_deg - p.delta_alpha_deg, 1e-12);
  EXPECT_NEAR(p.alpha_prime_deg - p.alpha_deg, p.delta_alpha_deg, 1e-12);
  EXPECT_NEAR(p.e0_deg, 39.872046, 0.5e-6);
  EXPECT_NEAR(p.delta_e_deg, 0.016332, 0.5e-6);
  EXPECT_NEAR(p.azimuth_astro_deg, 14.340241, 0.5e-6);
  // The Astronomical Almanac gives about +14 min 38 s for the equation of time that day.
  EXPECT_NEAR(p.equation_of_time_min, 14.64, 0.02);

  const auto ev = sun_events(2003, 10, 17, -7.0, golden(), TimeScale{67.0, 0.0});
  ASSERT_EQ(ev.status, DayStatus::normal);
  EXPECT_NEAR(*ev.sunrise_local_h, hms(6, 12, 43), 0.5 / 3600);
  EXPECT_NEAR(*ev.sunset_local_h, hms(17, 20, 19), 0.5 / 3600);
  EXPECT_NEAR(ev.transit_local_h, 11.763, 0.01);  // 11:46 local
}

struct RtsCase {
  int year, month, day;
  double latitude_deg, longitude_deg, elevation_m, utc_offset_h;
  double sunrise_h, transit_h, sunset_h;
};

class SolarRiseTransitSet : public ::testing::TestWithParam<RtsCase> {};

TEST_P(SolarRiseTransitSet, WithinOneSecondOfNrelCalculator) {
  const RtsCase& c = GetParam();
  Observer o;
  o.latitude_deg = c.latitude_deg;
  o.longitude_deg = c.longitude_deg;
  o.elevation_m = c.elevation_m;
  const auto ev = sun_events(c.year, c.month, c.day, c.utc_offset_h, o);
  ASSERT_EQ(ev.status, DayStatus::normal);
  const double one_second_h = 1.0 / 3600.0;
  EXPECT_NEAR(*ev.sunrise_local_h, c.sunrise_h, one_second_h);
  EXPECT_NEAR(ev.transit_local_h, c.transit_h, one_second_h);
  EXPECT_NEAR(*ev.sunset_local_h, c.sunset_h, one_second_h);
}

INSTANTIATE_TEST_SUITE_P(
    NrelCalculator, SolarRiseTransitSet,
    ::testing::Values(
        RtsCase{2015, 1, 2, 39.742476, -105.1786, 1830.14, -7, hms(7, 21, 55), hms(12, 4, 45), hms(16, 47, 43)},
        RtsCase{2015, 8, 2, 39.742476, -105.1786, 1830.14, -7, hms(5, 0, 27), hms(12, 6, 58), hms(19, 13, 58)},
        RtsCase{1996, 7, 5, -35, 0, 0, 0, hms(7, 8, 15), hms(12, 4, 36), hms(17, 1, 4)},
        RtsCase{2004, 12, 4, -35, 0, 0, 0, hms(4, 38, 57), hms(11, 50, 22), hms(19, 2, 3)}),
    [](const auto& info) {
      const RtsCase& c = info.param;
      return "lat" + std::to_string(int(std::lround(std::fabs(c.latitude_deg)))) +
             (c.latitude_deg < 0 ? "S_" : "N_") + std::to_string(c.year) + "_" + std::to_string(c.month) + "_" +
             std::to_string(c.day);
    });

TEST(SolarDeltaT, EspenakMeeusKnownValues) {
  // Values tabulated by Espenak and Meeus next to their polynomials.
  EXPECT_NEAR(delta_t_espenak_meeus(1900.0), -2.79, 0.01);
  EXPECT_NEAR(delta_t_espenak_meeus(1950.0), 29.07, 0.01);
  EXPECT_NEAR(delta_t_espenak_meeus(1975.0), 45.45, 0.01);
  EXPECT_NEAR(delta_t_espenak_meeus(2000.0), 63.86, 0.01);
  EXPECT_NEAR(delta_t_espenak_meeus(2005.0), 64.69, 0.1);
  // Continuity at the seams of the piecewise definition (below a second).
  for (double seam : {1900.0, 1920.0, 1941.0, 1961.0, 1986.0, 2005.0, 2050.0, 2150.0}) {
    EXPECT_NEAR(delta_t_espenak_meeus(seam - 1e-9), delta_t_espenak_meeus(seam), 1.0) << seam;
  }
}

TEST(SolarDeltaT, OverrideIsUsed) {
  Observer o = golden();
  const double t = unix_of("2003-10-17T12:30:30-07:00");
  const auto with_default = solar_position(t, o);
  const auto with_override = solar_position(t, o, TimeScale{200.0, 0.0});
  EXPECT_DOUBLE_EQ(with_override.delta_t_s, 200.0);
  EXPECT_NE(with_default.delta_t_s, 200.0);
  EXPECT_NE(with_default.zenith_deg, with_override.zenith_deg);
}

TEST(SolarDeltaUt1, ShiftsTheInstantLikeUt1) {
  Observer o = golden();
  const double t = unix_of("2003-10-17T12:30:30-07:00");
  const auto shifted = solar_position(t, o, TimeScale{67.0, 0.5});
  const auto later = solar_position(t + 0.5, o, TimeScale{67.0, 0.0});
  EXPECT_NEAR(shifted.zenith_deg, later.zenith_deg, 1e-9);
  EXPECT_NEAR(shifted.azimuth_deg, later.azimuth_deg, 1e-9);
}

}  // namespace
}  // namespace uvdose::solar
