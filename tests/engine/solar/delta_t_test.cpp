// Delta T (Espenak and Meeus 2006): the polynomials against NASA's table of historical values,
// their constant terms at each segment's epoch, the long-term parabola, and the jumps where one
// polynomial hands over to the next.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "engine/solar/spa.hpp"

namespace uvdose::solar {
namespace {

double before(double year) { return std::nextafter(year, -std::numeric_limits<double>::infinity()); }

TEST(DeltaT, ConstantTermsAtEachSegmentsEpoch) {
  // Each expression is a polynomial in (y - epoch): at the epoch it is its constant term.
  EXPECT_NEAR(delta_t_espenak_meeus(0.0), 10583.6, 1e-9);
  EXPECT_NEAR(delta_t_espenak_meeus(1000.0), 1574.2, 1e-9);
  EXPECT_NEAR(delta_t_espenak_meeus(1600.0), 120.0, 1e-9);
  EXPECT_NEAR(delta_t_espenak_meeus(1700.0), 8.83, 1e-9);
  EXPECT_NEAR(delta_t_espenak_meeus(1800.0), 13.72, 1e-9);
  EXPECT_NEAR(delta_t_espenak_meeus(1860.0), 7.62, 1e-9);
  EXPECT_NEAR(delta_t_espenak_meeus(1900.0), -2.79, 1e-9);
  EXPECT_NEAR(delta_t_espenak_meeus(1920.0), 21.20, 1e-9);
  EXPECT_NEAR(delta_t_espenak_meeus(1950.0), 29.07, 1e-9);
  EXPECT_NEAR(delta_t_espenak_meeus(1975.0), 45.45, 1e-9);
  EXPECT_NEAR(delta_t_espenak_meeus(2000.0), 63.86, 1e-9);
}

struct Tabulated {
  double year, delta_t_s, tolerance_s;
};

TEST(DeltaT, ReproducesNasaHistoricalTable) {
  // NASA Five Millennium Canon, "Historical values of Delta T" (Morrison and Stephenson 2004 up
  // to 1950, observed since). Espenak says the -500..+500 polynomial reproduces the table within
  // 4 s (the -500 value was changed to 17203.7 to meet the parabola) and +500..+1600 within about
  // as much (4.3 s at 800); the later expressions follow the table to a fraction of a second.
  const Tabulated table[] = {
      {-500, 17203.7, 0.1}, {-400, 15530, 4}, {-300, 14080, 4}, {-200, 12790, 4}, {-100, 11640, 4},
      {0, 10580, 4},        {100, 9600, 4},   {200, 8640, 4},   {300, 7680, 4},   {400, 6700, 4},
      {500, 5710, 5},       {600, 4740, 5},   {700, 3810, 5},   {800, 2960, 5},   {900, 2200, 5},
      {1000, 1570, 5},      {1100, 1090, 5},  {1200, 740, 5},   {1300, 490, 5},   {1400, 320, 5},
      {1500, 200, 5},       {1600, 120, 0.5}, {1700, 9, 0.5},   {1750, 13, 0.5},  {1800, 14, 0.5},
      {1850, 7, 0.5},       {1900, -3, 0.3},  {1950, 29.07, 0.01}, {1955, 31.1, 0.15}, {1960, 33.2, 0.15},
      {1965, 35.7, 0.15},   {1970, 40.2, 0.15}, {1975, 45.5, 0.1}, {1980, 50.5, 0.1}, {1985, 54.3, 0.1},
      {1990, 56.9, 0.1},    {1995, 60.8, 0.1}, {2000, 63.8, 0.1}, {2005, 64.69, 0.03},
  };
  for (const auto& t : table) EXPECT_NEAR(delta_t_espenak_meeus(t.year), t.delta_t_s, t.tolerance_s) << t.year;
}

TEST(DeltaT, LongTermParabolaOutsideThePolynomials) {
  // -20 + 32 u^2 with u = (y - 1820) / 100 before -500 and after 2150: exact at whole centuries.
  EXPECT_NEAR(delta_t_espenak_meeus(-1180.0), -20 + 32 * 30.0 * 30.0, 1e-6);
  EXPECT_NEAR(delta_t_espenak_meeus(-1999.0), -20 + 32 * 38.19 * 38.19, 1e-6);
  EXPECT_NEAR(delta_t_espenak_meeus(2820.0), -20 + 32 * 10.0 * 10.0, 1e-6);
  EXPECT_NEAR(delta_t_espenak_meeus(3000.0), -20 + 32 * 11.8 * 11.8, 1e-6);
  // 2050..2150: the parabola less 0.5628 s per year short of 2150.
  EXPECT_NEAR(delta_t_espenak_meeus(2100.0), -20 + 32 * 2.8 * 2.8 - 0.5628 * 50, 1e-9);
}

TEST(DeltaT, SegmentsMeetAtTheirBoundaries) {
  // The published expressions are separate fits and do not join exactly; the largest step is
  // 0.25 s at 1600 (computed from the coefficients), the rest under 0.17 s. A wrong coefficient
  // or a swapped interval shows as a step of seconds or more.
  const double boundaries[] = {-500, 500, 1600, 1700, 1800, 1860, 1900, 1920, 1941, 1961, 1986, 2005, 2050, 2150};
  for (double y : boundaries)
    EXPECT_NEAR(delta_t_espenak_meeus(y), delta_t_espenak_meeus(before(y)), 0.26) << y;
  // Four of them join to within 10 ms (2150 exactly: the 2050..2150 correction vanishes there).
  for (double y : {1941.0, 1986.0, 2050.0, 2150.0})
    EXPECT_NEAR(delta_t_espenak_meeus(y), delta_t_espenak_meeus(before(y)), 0.011) << y;
}

TEST(DeltaT, NoStepsInsideSegments) {
  // Sampled monthly from -1999 to 3000, successive values differ by less than the steepest slope
  // of the curve (the parabola at -1999: 0.64 u s per year, 24.5 s per year) times a month, plus
  // the largest boundary step: a typo in one power would break this somewhere.
  double prev = delta_t_espenak_meeus(-1999.0);
  for (int month = 1; month <= 5000 * 12; ++month) {
    const double y = -1999.0 + month / 12.0;
    const double v = delta_t_espenak_meeus(y);
    ASSERT_TRUE(std::isfinite(v)) << y;
    ASSERT_LT(std::abs(v - prev), 24.5 / 12 + 0.26) << y;
    prev = v;
  }
}

}  // namespace
}  // namespace uvdose::solar
