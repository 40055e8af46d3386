// SPA against an independent implementation: PyEphem positions recorded by
// tests/scripts/make_ephem_reference.py (1,200 random instants 1950-2100, random sites).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "common/time.hpp"
#include "common/units.hpp"
#include "engine/solar/spa.hpp"

namespace uvdose::solar {
namespace {

// Angle between two directions given as (zenith, azimuth) in degrees: atan2 of the cross and
// dot products of the unit vectors, accurate down to tiny angles (unlike acos of the dot).
double separation_deg(double z1, double a1, double z2, double a2) {
  using units::deg_to_rad;
  auto unit = [](double z, double a) {
    return std::array<double, 3>{std::sin(deg_to_rad(z)) * std::sin(deg_to_rad(a)),
                                 std::sin(deg_to_rad(z)) * std::cos(deg_to_rad(a)), std::cos(deg_to_rad(z))};
  };
  const auto u = unit(z1, a1), v = unit(z2, a2);
  const double cx = u[1] * v[2] - u[2] * v[1], cy = u[2] * v[0] - u[0] * v[2], cz = u[0] * v[1] - u[1] * v[0];
  const double dot = u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
  return units::rad_to_deg(std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), dot));
}

TEST(SolarReference, AgreesWithPyEphemWithin0002Degrees) {
  std::ifstream in(std::string(UVDOSE_TEST_DATA) + "/ephem_sun_reference.csv");
  ASSERT_TRUE(in) << "missing test data ephem_sun_reference.csv";
  std::string line;
  std::vector<double> separations;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("time_utc", 0) == 0) continue;
    std::istringstream row(line);
    std::string f[7];
    for (auto& field : f) std::getline(row, field, ',');
    const auto instant = parse_iso8601(f[0]);
    ASSERT_TRUE(instant) << instant.message();
    Observer o;
    o.latitude_deg = std::stod(f[1]);
    o.longitude_deg = std::stod(f[2]);
    o.elevation_m = std::stod(f[3]);
    const auto d = sun_direction(to_unix_seconds(instant->utc), o, TimeScale{std::stod(f[4]), 0.0},
                                 /*refraction=*/false);
    separations.push_back(separation_deg(d.zenith_deg, d.azimuth_deg, std::stod(f[5]), std::stod(f[6])));
  }
  ASSERT_GE(separations.size(), 1000u);
  std::sort(separations.begin(), separations.end());
  const double max_deg = separations.back();
  const double median_deg = separations[separations.size() / 2];
  std::printf("SPA vs PyEphem over %zu instants: max separation %.6f deg, median %.6f deg\n",
              separations.size(), max_deg, median_deg);
  RecordProperty("max_separation_deg", std::to_string(max_deg));
  RecordProperty("median_separation_deg", std::to_string(median_deg));
  EXPECT_LE(max_deg, 0.002);
}

}  // namespace
}  // namespace uvdose::solar
