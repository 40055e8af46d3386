// Calibration (linear, bilinear zenith x ozone table, temperature band) and the channel checks
// that follow it (saturation, range, staleness).
#include <gtest/gtest.h>

#include <cmath>

#include "drivers/channel.hpp"

namespace uvdose::drivers {
namespace {

ZenithOzoneTable table() {
  ZenithOzoneTable t;
  t.zenith_deg = {0, 60};
  t.ozone_du = {250, 350};
  t.factor = {{1.0, 1.2}, {2.0, 3.0}};
  return t;
}

TEST(Calibration, LinearConvertsVoltsToMedPerHour) {
  ChannelCalibration c;
  c.factor = 1.8;
  c.offset = -0.01;
  EXPECT_DOUBLE_EQ(c.apply(2.0, std::nullopt, 300), 3.59);
}

TEST(Calibration, BilinearTableAtNodesMidpointsAndBeyondTheEdges) {
  ZenithOzoneTable t = table();
  ASSERT_TRUE(t.validate());
  EXPECT_DOUBLE_EQ(t.lookup(0, 250), 1.0);
  EXPECT_DOUBLE_EQ(t.lookup(60, 350), 3.0);
  EXPECT_DOUBLE_EQ(t.lookup(30, 300), (1.0 + 1.2 + 2.0 + 3.0) / 4);
  EXPECT_DOUBLE_EQ(t.lookup(15, 250), 1.25);
  EXPECT_DOUBLE_EQ(t.lookup(89, 500), 3.0);   // clamped, not extrapolated
  EXPECT_DOUBLE_EQ(t.lookup(-5, 100), 1.0);
  ChannelCalibration c;
  c.factor = 2;
  c.table = t;
  EXPECT_DOUBLE_EQ(c.apply(1.0, 30.0, 300), 2 * 1.8);
  EXPECT_THROW(c.apply(1.0, std::nullopt, 300), std::logic_error);
}

TEST(Calibration, TableValidationNamesTheProblem) {
  ZenithOzoneTable t = table();
  t.factor[1].pop_back();
  EXPECT_NE(t.validate().message().find("row 2"), std::string::npos);
  t = table();
  t.zenith_deg = {60, 0};
  EXPECT_NE(t.validate().message().find("increasing"), std::string::npos);
  t = table();
  t.factor[0][0] = -1;
  EXPECT_FALSE(t.validate());
}

TEST(Calibration, TemperatureBandAroundTheSetPoint) {
  TemperatureBand b;  // 25 +- 2 C
  EXPECT_FALSE(b.out_of_band(25.0));
  EXPECT_FALSE(b.out_of_band(27.0));
  EXPECT_TRUE(b.out_of_band(27.01));
  EXPECT_TRUE(b.out_of_band(22.5));
  EXPECT_TRUE(b.out_of_band(std::nan("")));
}

// A detector temperature of 1e300 (a checksum-valid line) is no temperature: not recorded, and
// the minute is flagged as out of band.
TEST(Calibration, AnImpossibleDetectorTemperatureIsNotRecorded) {
  TemperatureBand b;
  for (double t : {1e300, -273.0, 150.0}) {
    Reading r;
    ChannelReading c;
    c.value = t;
    file_source(r, c, /*is_temperature=*/true, b);
    EXPECT_FALSE(r.detector_temperature_c) << t;
    EXPECT_TRUE(r.temperature_out_of_band) << t;
  }
  Reading r;
  ChannelReading c;
  c.value = 25.5;
  file_source(r, c, true, b);
  ASSERT_TRUE(r.detector_temperature_c);
  EXPECT_EQ(*r.detector_temperature_c, 25.5);
  EXPECT_FALSE(r.temperature_out_of_band);
}

UtcMillis at(int s) { return UtcMillis(std::chrono::seconds(1718964000 + s)); }

TEST(ChannelEvaluator, ScaleCalibrateAndRangeCheck) {
  ChannelSpec spec;
  spec.name = "g";
  spec.scale = 0.001;
  spec.calibration.factor = 2;
  spec.calibration.unit = ChannelUnit::med_per_hour;
  spec.valid_min = -0.1;
  spec.valid_max = 10;
  ChannelEvaluator e(spec);
  auto r = e.evaluate(1500, "a", at(0), std::nullopt, 300);
  EXPECT_EQ(r.status, ChannelStatus::ok);
  EXPECT_DOUBLE_EQ(r.value, 3.0);
  EXPECT_EQ(r.unit, ChannelUnit::med_per_hour);
  EXPECT_EQ(e.evaluate(6000, "b", at(1), std::nullopt, 300).status, ChannelStatus::out_of_range);
  EXPECT_EQ(e.evaluate(-100, "c", at(2), std::nullopt, 300).status, ChannelStatus::out_of_range);
  EXPECT_EQ(e.evaluate(std::nan(""), "d", at(3), std::nullopt, 300).status, ChannelStatus::parse_error);
}

TEST(ChannelEvaluator, SaturationComesBeforeRange) {
  ChannelSpec spec;
  spec.saturation_raw = 65535;
  spec.valid_max = 100;
  ChannelEvaluator e(spec);
  EXPECT_EQ(e.evaluate(65535, "x", at(0), std::nullopt, 300).status, ChannelStatus::saturated);
  EXPECT_EQ(e.evaluate(65534, "y", at(1), std::nullopt, 300).status, ChannelStatus::out_of_range);
}

TEST(ChannelEvaluator, StaleAfterTheSameBytesForStaleAfterSeconds) {
  ChannelSpec spec;
  spec.stale_after_s = 120;
  ChannelEvaluator e(spec);
  EXPECT_EQ(e.evaluate(1, "same", at(0), std::nullopt, 300).status, ChannelStatus::ok);
  EXPECT_EQ(e.evaluate(1, "same", at(119), std::nullopt, 300).status, ChannelStatus::ok);
  EXPECT_EQ(e.evaluate(1, "same", at(120), std::nullopt, 300).status, ChannelStatus::stale);
  EXPECT_EQ(e.evaluate(1, "new", at(121), std::nullopt, 300).status, ChannelStatus::ok);
  ChannelSpec never;
  ChannelEvaluator n(never);
  EXPECT_EQ(n.evaluate(1, "same", at(0), std::nullopt, 300).status, ChannelStatus::ok);
  EXPECT_EQ(n.evaluate(1, "same", at(100000), std::nullopt, 300).status, ChannelStatus::ok);
}

TEST(ReconnectBackoff, DoublesUpToTheMaximumAndResetsOnSuccess) {
  ReconnectBackoff b(std::chrono::milliseconds(1000), std::chrono::milliseconds(4000));
  EXPECT_TRUE(b.due(at(0)));
  b.failed(at(0));
  EXPECT_FALSE(b.due(at(0)));
  EXPECT_TRUE(b.due(at(1)));
  b.failed(at(1));  // waits 2 s
  EXPECT_FALSE(b.due(at(2)));
  EXPECT_TRUE(b.due(at(3)));
  b.failed(at(3));  // 4 s
  b.failed(at(7));  // 4 s (capped)
  EXPECT_FALSE(b.due(at(10)));
  EXPECT_TRUE(b.due(at(11)));
  b.succeeded();
  EXPECT_TRUE(b.due(at(0)));
  EXPECT_EQ(b.current_wait(), std::chrono::milliseconds(1000));
}

TEST(Names, EnumsRoundTripThroughText) {
  for (auto s : {ChannelStatus::ok, ChannelStatus::timeout, ChannelStatus::crc_error, ChannelStatus::parse_error,
                 ChannelStatus::modbus_exception, ChannelStatus::out_of_range, ChannelStatus::saturated,
                 ChannelStatus::stale, ChannelStatus::disconnected})
    EXPECT_EQ(channel_status_from_string(to_string(s)), s);
  for (auto u : {ChannelUnit::med_per_hour, ChannelUnit::uvi, ChannelUnit::wm2, ChannelUnit::mwm2, ChannelUnit::volt})
    EXPECT_EQ(channel_unit_from_string(to_string(u)), u);
  for (auto r : {ChannelRole::global, ChannelRole::diffuse, ChannelRole::direct_normal, ChannelRole::reflected,
                 ChannelRole::other})
    EXPECT_EQ(channel_role_from_string(to_string(r)), r);
  EXPECT_FALSE(channel_status_from_string("fine"));
}

// Without bounds of its own, an irradiance channel still has the physical range of erythemal UV:
// a checksum-valid 1e300 on a serial line or a float register's 6.8e38 is out_of_range, never a
// measured minute. A channel's own bounds narrow it; channels of role `other` keep any value.
TEST(ChannelEvaluator, IrradianceRolesHaveAPhysicalRangeByDefault) {
  ChannelSpec spec;
  spec.name = "g";
  spec.role = ChannelRole::global;
  spec.unit = ChannelUnit::wm2;
  ChannelEvaluator e(spec);
  int t = 0;
  for (double bad : {1e300, 6.8e38, 200.0, 1.6, -0.5}) {
    const auto r = e.evaluate(bad, std::to_string(t), at(t), std::nullopt, 300);
    ++t;
    EXPECT_EQ(r.status, ChannelStatus::out_of_range) << bad;
    EXPECT_NE(r.detail.find("physical range"), std::string::npos) << r.detail;
  }
  for (double good : {-0.0003, 0.0, 0.25, 1.45}) {
    EXPECT_EQ(e.evaluate(good, std::to_string(t), at(t), std::nullopt, 300).status, ChannelStatus::ok) << good;
    ++t;
  }
  spec.unit = ChannelUnit::mwm2;
  ChannelEvaluator mw(spec);
  EXPECT_EQ(mw.evaluate(250, "a", at(0), std::nullopt, 300).status, ChannelStatus::ok);
  EXPECT_EQ(mw.evaluate(2000, "b", at(1), std::nullopt, 300).status, ChannelStatus::out_of_range);
  spec.unit = ChannelUnit::med_per_hour;
  ChannelEvaluator med(spec);
  EXPECT_EQ(med.evaluate(20, "a", at(0), std::nullopt, 300).status, ChannelStatus::ok);   // 1.17 W/m2
  EXPECT_EQ(med.evaluate(30, "b", at(1), std::nullopt, 300).status, ChannelStatus::out_of_range);
  spec.role = ChannelRole::other;
  spec.unit = ChannelUnit::wm2;
  ChannelEvaluator other(spec);
  EXPECT_EQ(other.evaluate(1e300, "a", at(0), std::nullopt, 300).status, ChannelStatus::ok);
}

}  // namespace
}  // namespace uvdose::drivers
