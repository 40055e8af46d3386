// Stiff and extreme cases of the solar position: horizon, poles at the solstices, the ends of
// the supported range, leap days, the year boundary and the date line. No NaN, outputs in range.
#include <gtest/gtest.h>

#include <cmath>

#include "common/time.hpp"
#include "engine/solar/spa.hpp"

namespace uvdose::solar {
namespace {

double unix_of(const char* iso) { return to_unix_seconds(parse_iso8601(iso).value().utc); }

void expect_sane(const SolarPosition& p) {
  for (double v : {p.zenith_deg, p.azimuth_deg, p.elevation_deg, p.incidence_deg, p.equation_of_time_min,
                   p.alpha_prime_deg, p.delta_prime_deg, p.delta_e_deg}) {
    ASSERT_TRUE(std::isfinite(v));
  }
  EXPECT_GE(p.zenith_deg, 0.0);
  EXPECT_LE(p.zenith_deg, 180.0);
  EXPECT_GE(p.azimuth_deg, 0.0);
  EXPECT_LT(p.azimuth_deg, 360.0);
  EXPECT_GE(p.incidence_deg, 0.0);
  EXPECT_LE(p.incidence_deg, 180.0);
  EXPECT_LE(std::fabs(p.equation_of_time_min), 20.0);
  EXPECT_GE(p.delta_e_deg, 0.0);
  EXPECT_LE(p.delta_e_deg, 1.0);
}

TEST(SolarExtremes, RefractionOnlyAboveTheLimbThreshold) {
  Observer o;
  o.latitude_deg = 39.742476;
  o.longitude_deg = -105.1786;
  const auto ev = sun_events(2003, 10, 17, -7.0, o, TimeScale{67.0, 0.0});
  // Scan across sunset in 1 s steps: refraction must drop to exactly zero once the unrefracted
  // sun is below -(0.26667 + 0.5667) deg, and be positive just above.
  const double sunset_unix = unix_of("2003-10-17T00:00:00-07:00") + *ev.sunset_local_h * 3600.0;
  bool saw_on = false, saw_off = false;
  for (double t = sunset_unix - 600; t < sunset_unix + 900; t += 1.0) {
    const auto p = solar_position(t, o, TimeScale{67.0, 0.0});
    expect_sane(p);
    if (p.e0_deg >= -(0.26667 + 0.5667)) {
      EXPECT_GT(p.delta_e_deg, 0.0);
      saw_on = true;
    } else {
      EXPECT_EQ(p.delta_e_deg, 0.0);
      saw_off = true;
    }
  }
  EXPECT_TRUE(saw_on && saw_off);
}

TEST(SolarExtremes, AtSunsetTheRefractedCentreIsAtMinusTheSunRadius) {
  // At SPA's sunset the apparent upper limb touches the horizon: the geocentric refraction-free
  // elevation is -(0.26667 + 0.5667) deg.
  Observer o;
  o.latitude_deg = -35;
  const auto ev = sun_events(1996, 7, 5, 0.0, o);
  const double t = unix_of("1996-07-05T00:00:00Z") + *ev.sunset_local_h * 3600.0;
  o.atmos_refraction_deg = 0.5667;
  const auto p = solar_position(t, o);
  EXPECT_NEAR(p.e0_deg, -(0.26667 + 0.5667), 0.01);
}

struct PolarCase {
  double latitude_deg;
  int month, day;
  DayStatus expected;
};

class SolarPolar : public ::testing::TestWithParam<PolarCase> {};

TEST_P(SolarPolar, StatusAtTheSolsticesAndNoGarbageTimes) {
  const auto& c = GetParam();
  Observer o;
  o.latitude_deg = c.latitude_deg;
  o.longitude_deg = 12.0;
  const auto ev = sun_events(2024, c.month, c.day, 0.0, o);
  EXPECT_EQ(ev.status, c.expected);
  EXPECT_FALSE(ev.sunrise_local_h.has_value());
  EXPECT_FALSE(ev.sunset_local_h.has_value());
  EXPECT_TRUE(std::isfinite(ev.transit_local_h));
  EXPECT_GE(ev.transit_local_h, 0.0);
  EXPECT_LT(ev.transit_local_h, 24.0);
  for (int hour = 0; hour < 24; ++hour) {
    char iso[32];
    std::snprintf(iso, sizeof iso, "2024-%02d-%02dT%02d:00:00Z", c.month, c.day, hour);
    const auto p = solar_position(unix_of(iso), o);
    expect_sane(p);
    if (c.expected == DayStatus::polar_day) {
      EXPECT_LT(p.zenith_deg, 90.0);
    } else {
      EXPECT_GT(p.zenith_deg, 90.0);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Solstices, SolarPolar,
                         ::testing::Values(PolarCase{89.9, 6, 21, DayStatus::polar_day},
                                           PolarCase{89.9, 12, 21, DayStatus::polar_night},
                                           PolarCase{-89.9, 6, 21, DayStatus::polar_night},
                                           PolarCase{-89.9, 12, 21, DayStatus::polar_day}),
                         [](const auto& info) {
                           return std::string(info.param.latitude_deg > 0 ? "north" : "south") + "_month" +
                                  std::to_string(info.param.month);
                         });

TEST(SolarExtremes, EndsOfTheRangeLeapDayYearBoundaryDateLine) {
  Observer o;
  for (const char* iso : {"1900-01-01T00:00:00Z", "1900-01-01T12:00:00Z", "2100-12-31T23:59:59Z",
                          "2024-02-29T12:00:00Z", "2023-12-31T23:59:59Z", "2024-01-01T00:00:00Z"}) {
    for (double lon : {-180.0, 180.0, 0.0}) {
      for (double lat : {-89.9, 0.0, 89.9}) {
        o.latitude_deg = lat;
        o.longitude_deg = lon;
        SCOPED_TRACE(std::string(iso) + " lat " + std::to_string(lat) + " lon " + std::to_string(lon));
        expect_sane(solar_position(unix_of(iso), o));
      }
    }
  }
  // Longitude +180 and -180 are the same meridian.
  o.latitude_deg = 10;
  o.longitude_deg = 180;
  const auto east = solar_position(unix_of("2024-01-01T00:00:00Z"), o);
  o.longitude_deg = -180;
  const auto west = solar_position(unix_of("2024-01-01T00:00:00Z"), o);
  EXPECT_NEAR(east.zenith_deg, west.zenith_deg, 1e-9);
  EXPECT_NEAR(east.azimuth_deg, west.azimuth_deg, 1e-9);
  // The year boundary is continuous: one second apart, positions one second apart.
  const auto before = solar_position(unix_of("2023-12-31T23:59:59Z"), o);
  const auto after = solar_position(unix_of("2024-01-01T00:00:00Z"), o);
  EXPECT_LT(std::fabs(before.zenith_deg - after.zenith_deg), 0.01);
  // 29 February sits between 28 February and 1 March.
  const auto feb28 = solar_position(unix_of("2024-02-28T12:00:00Z"), o);
  const auto feb29 = solar_position(unix_of("2024-02-29T12:00:00Z"), o);
  const auto mar01 = solar_position(unix_of("2024-03-01T12:00:00Z"), o);
  EXPECT_GT(feb29.delta_prime_deg, feb28.delta_prime_deg);
  EXPECT_LT(feb29.delta_prime_deg, mar01.delta_prime_deg);
}

TEST(SolarExtremes, RiseAndSetExistAcrossLatitudesAndDays) {
  Observer o;
  for (double lat = -60.0; lat <= 60.0; lat += 6.0) {
    o.latitude_deg = lat;
    for (int month = 1; month <= 12; ++month) {
      const auto ev = sun_events(2024, month, 15, 0.0, o);
      ASSERT_EQ(ev.status, DayStatus::normal) << lat << " " << month;
      EXPECT_LT(*ev.sunrise_local_h, ev.transit_local_h);
      EXPECT_GT(*ev.sunset_local_h, ev.transit_local_h);
    }
  }
}

}  // namespace
}  // namespace uvdose::solar
