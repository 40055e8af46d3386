// The zone-dose uncertainty budget against hand-computed cases: each source's sensitivity, the
// combination in quadrature, correlated days adding linearly and independent ones in quadrature.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "engine/dose/uncertainty.hpp"

namespace uvdose::dose {
namespace {

UncertaintySettings round_settings() {
  UncertaintySettings s;
  s.calibration_pct = 5;
  s.cosine_error_pct = 2;
  s.diffuse_measured_pct = 10;
  s.diffuse_modelled_pct = 30;
  s.albedo_uncertainty = 0.05;
  s.view_factor_pct = 0.5;
  s.body_resolution_pct = 4;
  return s;
}

// One minute of 60 s: ambient E_b cos z = 2, E_d = 1, E_r = 0.1 W/m2 -> 120, 60, 6 J/m2.
BudgetMinute round_minute() {
  return {.direct_horizontal_wm2 = 2, .diffuse_wm2 = 1, .reflected_wm2 = 0.1, .zenith_deg = 30,
          .diffuse_modelled = false, .reflected_modelled = true, .albedo = 0.05, .random_bearings = 16};
}

TEST(DoseUncertainty, EachSourceOfOneMinuteMatchesItsHandComputedSensitivity) {
  DayBudget day(round_settings());
  day.add_minute(round_minute(), 60);
  // The zone: direct 100, diffuse 90, reflected 3 J/m2 (193 in all).
  const ZoneUncertainty u = day.zone({100, 90, 3});
  EXPECT_NEAR(u.of(UncertaintySource::calibration), 0.05 * 193, 1e-12);
  // cosine: 2 % of the ambient direct (2.4 J/m2) times the zone's 100/120 per unit of it.
  EXPECT_NEAR(u.of(UncertaintySource::cosine), 2.4 * 100.0 / 120.0, 1e-12);
  // split: 10 % of 60 J/m2 of diffuse moved to direct: 6 x (90/60 - 100/120).
  EXPECT_NEAR(u.of(UncertaintySource::split), 6.0 * (1.5 - 100.0 / 120.0), 1e-12);
  EXPECT_NEAR(u.of(UncertaintySource::view_factors), 0.005 * 193, 1e-12);
  EXPECT_NEAR(u.of(UncertaintySource::body_resolution), 0.04 * 193, 1e-12);
  // bearings: K = 16 gives 0.02 % of the direct.
  EXPECT_NEAR(u.of(UncertaintySource::bearings), 0.0002 * 120 * 100.0 / 120.0, 1e-12);
  // albedo: 0.05 x the global (180 J/m2) = 9 J/m2 of ambient reflected, times the zone's 3/6.
  EXPECT_NEAR(u.of(UncertaintySource::albedo), 9.0 * 3.0 / 6.0, 1e-12);
  double squares = 0;
  for (double x : u.u_jm2_by_source) squares += x * x;
  EXPECT_NEAR(u.u_jm2(), std::sqrt(squares), 1e-12);
  EXPECT_DOUBLE_EQ(u.U95_jm2(), 2 * u.u_jm2());
}

TEST(DoseUncertainty, MeasuredReflectedHasNoAlbedoTermAndModelledDiffuseTheWiderSplit) {
  DayBudget day(round_settings());
  BudgetMinute m = round_minute();
  m.reflected_modelled = false;
  m.diffuse_modelled = true;
  day.add_minute(m, 60);
  const ZoneUncertainty u = day.zone({100, 90, 3});
  EXPECT_EQ(u.of(UncertaintySource::albedo), 0.0);
  EXPECT_NEAR(u.of(UncertaintySource::split), 0.30 * 60 * (1.5 - 100.0 / 120.0), 1e-12);
}

TEST(DoseUncertainty, MinutesOfADayAddLinearlyWithTheirOwnZenithsCosineError) {
  // A zone at a constant exposure ratio (0.5 of each component) over two minutes at zeniths whose
  // table errors differ: the cosine term is the correlated sum of the two minutes' errors.
  UncertaintySettings s = round_settings();
  s.cosine_table = {{0, 1}, {60, 3}, {80, 7}};
  DayBudget day(s);
  BudgetMinute a = round_minute(), b = round_minute();
  a.zenith_deg = 30;  // 2 %
  b.zenith_deg = 70;  // 5 %
  b.direct_horizontal_wm2 = 1;
  day.add_minute(a, 60);
  day.add_minute(b, 60);
  const ZoneUncertainty u = day.zone({0.5 * 180, 0.5 * 120, 0.5 * 12});
  EXPECT_NEAR(u.of(UncertaintySource::cosine), 0.5 * (0.02 * 120 + 0.05 * 60), 1e-12);
}

TEST(DoseUncertainty, CorrelatedDaysAddLinearlyAndIndependentDaysInQuadrature) {
  ZoneUncertainty d1, d2;
  d1.u_jm2_by_source[static_cast<int>(UncertaintySource::calibration)] = 8;
  d2.u_jm2_by_source[static_cast<int>(UncertaintySource::calibration)] = 4;
  d1.u_jm2_by_source[static_cast<int>(UncertaintySource::split)] = 3;
  d2.u_jm2_by_source[static_cast<int>(UncertaintySource::split)] = 4;
  d1.u_jm2_by_source[static_cast<int>(UncertaintySource::bearings)] = 0.6;
  d2.u_jm2_by_source[static_cast<int>(UncertaintySource::bearings)] = 0.8;
  UncertaintySum sum;
  sum.add(d1);
  sum.add(d2);
  const ZoneUncertainty t = sum.total();
  EXPECT_DOUBLE_EQ(t.of(UncertaintySource::calibration), 12.0);  // 8 + 4
  EXPECT_DOUBLE_EQ(t.of(UncertaintySource::split), 5.0);         // sqrt(9 + 16)
  EXPECT_DOUBLE_EQ(t.of(UncertaintySource::bearings), 1.0);      // sqrt(0.36 + 0.64)
  EXPECT_NEAR(t.u_jm2(), std::sqrt(144.0 + 25.0 + 1.0), 1e-12);
  EXPECT_EQ(day_to_day_correlation(UncertaintySource::calibration), Correlation::full);
  EXPECT_EQ(day_to_day_correlation(UncertaintySource::bearings), Correlation::independent);
  sum.reset();
  EXPECT_EQ(sum.total().u_jm2(), 0.0);
}

TEST(DoseUncertainty, ResetStartsANewDayWithTheSameSettings) {
  DayBudget day(round_settings());
  day.add_minute(round_minute(), 60);
  day.reset();
  EXPECT_EQ(day.zone({100, 90, 3}).of(UncertaintySource::cosine), 0.0);
  day.add_minute(round_minute(), 60);
  EXPECT_NEAR(day.zone({100, 90, 3}).of(UncertaintySource::cosine), 2.0, 1e-12);
}

TEST(DoseUncertainty, CosineTableInterpolatesAndIsFlatBeyondItsEnds) {
  UncertaintySettings s;
  s.cosine_table = {{0, 1}, {60, 3}, {80, 7}};
  EXPECT_DOUBLE_EQ(cosine_error_pct_at(s, 0), 1);
  EXPECT_DOUBLE_EQ(cosine_error_pct_at(s, 30), 2);
  EXPECT_DOUBLE_EQ(cosine_error_pct_at(s, 70), 5);
  EXPECT_DOUBLE_EQ(cosine_error_pct_at(s, 89), 7);
  s.cosine_table.clear();
  s.cosine_error_pct = 2.5;
  EXPECT_DOUBLE_EQ(cosine_error_pct_at(s, 70), 2.5);
}

TEST(DoseUncertainty, MeasuredFiguresOfResolutionDirectionsAndBearings) {
  EXPECT_DOUBLE_EQ(body_resolution_pct("coarse"), 7.52);
  EXPECT_DOUBLE_EQ(body_resolution_pct("medium"), 3.49);
  EXPECT_DOUBLE_EQ(body_resolution_pct("full"), 2.0);
  EXPECT_DOUBLE_EQ(body_resolution_pct("9000"), 3.49);
  EXPECT_DOUBLE_EQ(body_resolution_pct("20000"), 2.0);
  EXPECT_DOUBLE_EQ(body_resolution_pct("2000"), 7.52);
  // The MakeHuman body's Monte Carlo over view-factor seeds: 0.809 % at 32, 0.174 % at 256.
  EXPECT_NEAR(view_factor_sampling_pct(32), 0.809, 0.03);
  EXPECT_NEAR(view_factor_sampling_pct(256), 0.174, 0.002);
  EXPECT_GT(view_factor_sampling_pct(128), 12.3 / 128);  // never below the parametric body's 1/N law
  EXPECT_EQ(view_factor_sampling_pct(0), 100.0);
  // A ground side on all directions is the measured law; on fewer it adds the ground's extra
  // variance weighted by albedo / 0.55: grass at N/8 about +3 %, snow at N/8 about 3 times.
  EXPECT_DOUBLE_EQ(view_factor_sampling_pct(256, 256, 0.03), view_factor_sampling_pct(256));
  EXPECT_DOUBLE_EQ(view_factor_sampling_pct(256, 0, 0.8), view_factor_sampling_pct(256));
  EXPECT_NEAR(view_factor_sampling_pct(512, 64, 0.03) / view_factor_sampling_pct(512), 1.032, 0.003);
  EXPECT_GT(view_factor_sampling_pct(512, 64, 0.8) / view_factor_sampling_pct(512), 2.5);
  EXPECT_EQ(view_factor_sampling_pct(0, 16, 0.03), 100.0);
  EXPECT_DOUBLE_EQ(bearing_sampling_pct(16), 0.020);
  EXPECT_DOUBLE_EQ(bearing_sampling_pct(4), 0.040);
  EXPECT_EQ(bearing_sampling_pct(0), 0.0);
}

TEST(DoseUncertainty, NonFiniteNegativeAndDisorderedInputsAreRefusedByName) {
  UncertaintySettings s;
  EXPECT_TRUE(validate(s, "uvdosed.toml"));
  s.calibration_pct = std::numeric_limits<double>::quiet_NaN();
  auto st = validate(s, "uvdosed.toml");
  ASSERT_FALSE(st);
  EXPECT_NE(st.message().find("uvdosed.toml"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("calibration_uncertainty_pct = nan"), std::string::npos) << st.message();
  s = {};
  s.albedo_uncertainty = -0.01;
  st = validate(s, "f.toml");
  ASSERT_FALSE(st);
  EXPECT_NE(st.message().find("albedo_uncertainty = -0.01"), std::string::npos) << st.message();
  s = {};
  s.cosine_error_pct = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(validate(s, "f"));
  s = {};
  s.cosine_table = {{10, 1}, {10, 2}};
  st = validate(s, "f");
  ASSERT_FALSE(st);
  EXPECT_NE(st.message().find("cosine_error_table[1]"), std::string::npos) << st.message();
}

}  // namespace
}  // namespace uvdose::dose
