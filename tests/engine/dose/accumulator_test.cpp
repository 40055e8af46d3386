// Dose accumulation: a decade of minutes against an exact integer sum, bit-exact state round
// trips and resumption, damaged states rejected, zone means, maxima and areas, reporting units.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>

#include "engine/dose/accumulator.hpp"

namespace uvdose::dose {
namespace {

DoseLayout three_zone_layout() {
  return DoseLayout{{0.01, 0.03, 0.02, 0.04, 0.005}, {0, 0, 1, 1, 2}, {"nose", "chest", "feet"}};
}

// A deterministic pseudo-random stream in [0, 1) (splitmix64): reproducible across platforms.
struct Stream {
  std::uint64_t state;
  double next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  }
};

// A plausible minute of erythemal irradiance: a diurnal arc with cloud noise, zero at night.
void fill_minute(long minute, Stream& noise, dose::VertexIrradiance& e) {
  const double day_phase = std::fmod(minute, 1440.0) / 1440.0;
  const double season = 0.6 + 0.4 * std::cos(2 * std::numbers::pi * (minute / 525960.0 - 0.47));
  const double arc = std::sin(std::numbers::pi * (day_phase - 0.25) * 2);  // > 0 from 06:00 to 18:00
  for (std::size_t v = 0; v < e.direct_wm2.size(); ++v) {
    const double base = arc > 0 ? 0.25 * season * arc * (0.5 + noise.next()) * (1.0 + 0.3 * v) : 0.0;
    // Terms below 2^-30 would not be exact in the 2^-82 fixed-point reference: such minutes are night.
    e.direct_wm2[v] = base > 1e-6 ? base * 0.6 : 0.0;
    e.diffuse_wm2[v] = base > 1e-6 ? base * 0.3 + 1e-3 * noise.next() : 0.0;
    e.reflected_wm2[v] = base > 1e-6 ? base * 0.03 : 0.0;
  }
}

// Exact sum of doubles that are all integer multiples of 2^-82 and below 2^40.
struct ExactFixedSum {
  __int128 units = 0;
  void add(double x) {
    const double scaled = std::ldexp(x, 82);
    ASSERT_EQ(scaled, std::floor(scaled)) << "term not representable in the reference: " << x;
    units += static_cast<__int128>(scaled);
  }
  long double value() const { return std::ldexp(static_cast<long double>(units), -82); }
};

TEST(DoseAccumulator, DecadeOfMinutesMatchesAnExactSumToTwoUlp) {
  auto acc = DoseAccumulator::create(three_zone_layout());
  ASSERT_TRUE(acc) << acc.message();
  const std::size_t n = acc->vertex_count();
  const long minutes = 10L * 525960;  // ten years of 365.25 days
  dose::VertexIrradiance e;
  e.resize(n);
  std::vector<ExactFixedSum> exact(n * 3);
  Stream noise{42};
  for (long m = 0; m < minutes; ++m) {
    fill_minute(m, noise, e);
    acc->add(e, 60.0);
    for (std::size_t v = 0; v < n; ++v) {
      // The accumulator sums exactly these products; the reference adds them without rounding.
      exact[3 * v + 0].add(e.direct_wm2[v] * 60.0);
      exact[3 * v + 1].add(e.diffuse_wm2[v] * 60.0);
      exact[3 * v + 2].add(e.reflected_wm2[v] * 60.0);
    }
  }
  EXPECT_EQ(acc->additions(), static_cast<std::uint64_t>(minutes));
  EXPECT_EQ(acc->exposure_s(), minutes * 60.0);
  for (std::size_t v = 0; v < n; ++v) {
    for (int c = 0; c < 3; ++c) {
      const long double reference = exact[3 * v + c].value();
      ASSERT_GT(reference, 1e4L);  // a decade of UV: tens of kJ/m2 at least
      const long double got = acc->vertex_dose_jm2(v, static_cast<Component>(c));
      const double rel = static_cast<double>(std::fabs(got - reference) / reference);
      EXPECT_LT(rel, 1e-12) << "vertex " << v << " component " << c;
      // Neumaier's bound: about 2 eps of the total, whatever the number of terms.
      EXPECT_LE(rel, 2.5e-16) << "vertex " << v << " component " << c;
    }
  }
}

TEST(DoseAccumulator, StateRoundTripIsBitExactAndResumingGivesTheSameFinalDose) {
  auto whole = DoseAccumulator::create(three_zone_layout()).value();
  auto first_half = DoseAccumulator::create(three_zone_layout()).value();
  dose::VertexIrradiance e;
  e.resize(whole.vertex_count());
  Stream a{7}, b{7};
  const long minutes = 20000, cut = 12345;
  for (long m = 0; m < cut; ++m) {
    fill_minute(m, a, e);
    whole.add(e, 60.0);
    fill_minute(m, b, e);
    first_half.add(e, 60.0);
  }
  const auto blob = first_half.serialize();
  auto restored = DoseAccumulator::deserialize(blob);
  ASSERT_TRUE(restored) << restored.message();
  EXPECT_EQ(restored->serialize(), blob);  // every bit, compensations included
  for (std::size_t v = 0; v < whole.vertex_count(); ++v)
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(std::bit_cast<std::uint64_t>(restored->vertex_dose_jm2(v, Component(c))),
                std::bit_cast<std::uint64_t>(first_half.vertex_dose_jm2(v, Component(c))));
  EXPECT_EQ(restored->layout().zone_names, first_half.layout().zone_names);
  for (long m = cut; m < minutes; ++m) {
    fill_minute(m, a, e);
    whole.add(e, 60.0);
    fill_minute(m, b, e);
    restored->add(e, 60.0);
  }
  EXPECT_EQ(restored->serialize(), whole.serialize());
  EXPECT_EQ(restored->additions(), static_cast<std::uint64_t>(minutes));
}

TEST(DoseAccumulator, DamagedStatesAreRejectedWithAReason) {
  auto acc = DoseAccumulator::create(three_zone_layout()).value();
  dose::VertexIrradiance e;
  e.resize(acc.vertex_count());
  Stream s{1};
  fill_minute(720, s, e);
  acc.add(e, 60.0);
  const auto blob = acc.serialize();
  auto expect_error = [](std::span<const std::byte> bytes, const char* needle) {
    auto r = DoseAccumulator::deserialize(bytes);
    ASSERT_FALSE(r) << needle;
    EXPECT_NE(r.message().find(needle), std::string::npos) << r.message();
  };
  expect_error({}, "truncated");
  expect_error(std::span(blob).first(blob.size() - 1), "checksum");
  auto flipped = blob;
  flipped[blob.size() / 2] ^= std::byte{0x10};
  expect_error(flipped, "checksum");
  auto magic = blob;
  magic[0] = std::byte{'X'};
  expect_error(magic, "bad magic");
  auto version = blob;
  version[8] = std::byte{99};
  expect_error(version, "version 99");
}

TEST(DoseAccumulator, ZoneMeanIsAreaWeightedAndMaxIsTheHottestVertex) {
  auto acc = DoseAccumulator::create(three_zone_layout()).value();
  dose::VertexIrradiance e;
  e.resize(5);
  e.direct_wm2 = {0.1, 0.2, 0.0, 0.0, 0.0};
  e.diffuse_wm2 = {0.05, 0.05, 0.1, 0.3, 0.0};
  e.reflected_wm2 = {0.0, 0.01, 0.0, 0.0, 0.02};
  acc.add(e, 60.0);
  acc.add(e, 60.0);
  const ZoneDose nose = acc.zone_dose(0);
  EXPECT_DOUBLE_EQ(nose.area_m2, 0.04);
  EXPECT_EQ(nose.vertex_count, 2u);
  EXPECT_NEAR(nose.mean.direct_jm2, 120 * (0.01 * 0.1 + 0.03 * 0.2) / 0.04, 1e-12);
  EXPECT_NEAR(nose.mean.diffuse_jm2, 120 * 0.05, 1e-12);
  EXPECT_NEAR(nose.mean.reflected_jm2, 120 * 0.03 * 0.01 / 0.04, 1e-12);
  EXPECT_EQ(nose.max_vertex, 1u);
  EXPECT_NEAR(nose.max_total_jm2, 120 * 0.26, 1e-12);
  const ZoneDose chest = acc.zone_dose(1);
  EXPECT_NEAR(chest.mean.total_jm2(), 120 * (0.02 * 0.1 + 0.04 * 0.3) / 0.06, 1e-12);
  EXPECT_EQ(chest.max_vertex, 3u);
  // The three components add up to the total, vertex by vertex.
  for (std::size_t v = 0; v < 5; ++v) {
    const ComponentDoses d = acc.vertex_doses(v);
    EXPECT_DOUBLE_EQ(d.total_jm2(), 120 * (e.direct_wm2[v] + e.diffuse_wm2[v] + e.reflected_wm2[v]));
  }
  // Zone areas add up to the body area.
  double zones_m2 = 0;
  for (const auto& z : acc.all_zone_doses()) zones_m2 += z.area_m2;
  EXPECT_NEAR(zones_m2, acc.total_area_m2(), 1e-15);
  EXPECT_NEAR(acc.total_area_m2(), 0.105, 1e-15);
  // Only the zones asked for, in that order; an unknown one is an error.
  const std::vector<std::string> wanted = {"feet", "nose"};
  auto some = acc.zone_doses(wanted);
  ASSERT_TRUE(some);
  ASSERT_EQ(some->size(), 2u);
  EXPECT_EQ((*some)[0].zone, "feet");
  EXPECT_EQ((*some)[1].zone, "nose");
  const std::vector<std::string> bad = {"tail"};
  EXPECT_FALSE(acc.zone_doses(bad));
}

TEST(DoseAccumulator, MaskedVerticesReceiveNothingAndResetZeroes) {
  auto acc = DoseAccumulator::create(three_zone_layout()).value();
  dose::VertexIrradiance e;
  e.resize(5);
  e.diffuse_wm2 = {1, 1, 1, 1, 1};
  const std::vector<std::uint8_t> mask = {1, 0, 1, 0, 1};
  acc.add(e, 60.0, &mask);
  EXPECT_EQ(acc.vertex_dose_jm2(0, Component::diffuse), 60.0);
  EXPECT_EQ(acc.vertex_dose_jm2(1, Component::diffuse), 0.0);
  EXPECT_EQ(acc.vertex_dose_jm2(3, Component::diffuse), 0.0);
  acc.reset();
  EXPECT_EQ(acc.vertex_dose_jm2(0, Component::diffuse), 0.0);
  EXPECT_EQ(acc.additions(), 0u);
  dose::VertexIrradiance wrong;
  wrong.resize(4);
  EXPECT_THROW(acc.add(wrong, 60.0), std::invalid_argument);
}

TEST(DoseAccumulator, InvalidLayoutsAreRejected) {
  EXPECT_FALSE(DoseAccumulator::create(DoseLayout{{0.1, 0.1}, {0}, {"a"}}));
  EXPECT_FALSE(DoseAccumulator::create(DoseLayout{{0.1}, {1}, {"a"}}));
  EXPECT_FALSE(DoseAccumulator::create(DoseLayout{{-0.1}, {0}, {"a"}}));
  EXPECT_FALSE(DoseAccumulator::create(DoseLayout{{std::numeric_limits<double>::quiet_NaN()}, {0}, {"a"}}));
}

TEST(DoseUnits, SedAndPercentOfMedBySkinType) {
  EXPECT_DOUBLE_EQ(jm2_to_sed(250), 2.5);
  EXPECT_DOUBLE_EQ(percent_of_med(250, 2), 100.0);
  EXPECT_DOUBLE_EQ(percent_of_med(250, 6), 25.0);
  EXPECT_DOUBLE_EQ(percent_of_med(100, 1), 50.0);
  EXPECT_DOUBLE_EQ(skin_type_med_jm2(4), 450.0);
  EXPECT_THROW(skin_type_med_jm2(0), std::out_of_range);
  EXPECT_THROW(skin_type_med_jm2(7), std::out_of_range);
}

}  // namespace
}  // namespace uvdose::dose
