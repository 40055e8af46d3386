// The direct-beam tables' once-initialisation of a node across threads, and the TableWarmer: its
// plan follows the sun path in the loop's order, a warmed day's minutes fill no node, it stops
// within one bearing when destroyed mid-fill, and the doses are the same bits with and without it
// (on the Embree mannequin, whose loop fills use TBB's workers and the warmer's its own thread).
#include "engine/pipeline/table_warmer.hpp"

#include <gtest/gtest.h>

#include <date/date.h>

#include <atomic>
#include <cstring>
#include <latch>
#include <mutex>
#include <set>
#include <thread>

#include "engine/exposure/mannequin_provider.hpp"
#include "tests/engine/exposure/analytic_body.hpp"
#include "tests/engine/exposure/coarse_body.hpp"

namespace uvdose::pipeline {
namespace {

using namespace std::chrono;
using exposure::DirectTable;
using exposure::ProfileExposure;

const solar::Observer kPayerne{46.8123, 6.9422, 491, 955, 9};
const sys_seconds kJuly1 = date::sys_days{date::year{2024} / 7 / 1};

// The analytic patches behind a lock (their counters are plain), counting calls atomically and
// taking `delay` per call, so that two threads really do meet in one node.
class CountingBody final : public exposure::PosedBody {
 public:
  explicit CountingBody(milliseconds delay = {}) : delay_(delay), inner_(testing::standing_patches()) {}
  const geometry::Mesh& mesh() const override { return inner_.mesh(); }
  std::span<const float> f_sky() const override { return inner_.f_sky(); }
  std::span<const float> f_gnd() const override { return inner_.f_gnd(); }
  std::span<const float> sky_zenith_moment() const override { return inner_.sky_zenith_moment(); }
  std::span<const std::uint8_t> in_contact() const override { return inner_.in_contact(); }
  using exposure::PosedBody::irradiance;
  void irradiance(const exposure::SunGeometry& sun, double bearing_deg, const sky::Components& c, const sky::DiffuseSky& d,
                  const std::vector<std::uint8_t>* mask, dose::VertexIrradiance& out) const override {
    ++calls;
    if (delay_ > milliseconds{0}) std::this_thread::sleep_for(delay_);
    std::lock_guard lock(mutex_);
    inner_.irradiance(sun, bearing_deg, c, d, mask, out);
  }
  mutable std::atomic<long> calls{0};

 private:
  milliseconds delay_;
  mutable std::mutex mutex_;
  testing::AnalyticPatchesBody inner_;
};

std::vector<double> k_bearings(int k) {
  std::vector<double> out;
  for (int i = 0; i < k; ++i) out.push_back(i * 360.0 / k);
  return out;
}

std::vector<double> read(DirectTable& table, double zenith_deg) {
  std::vector<double> out(testing::standing_patches().size(), 0.0);
  table.add(zenith_deg, 1.0, out);
  return out;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

TEST(DirectTableOnceInit, TwoThreadsFillingOneNodeFillItOnceWithTheSameBits) {
  auto body = std::make_shared<const CountingBody>(milliseconds{5});
  DirectTable table(body, k_bearings(4), 90.0, 0.5, {});
  std::latch start(2);
  int calls[2] = {-1, -1};
  auto filler = [&](int t) {
    start.arrive_and_wait();
    calls[t] = table.fill_node(80);
  };
  std::thread a(filler, 0), b(filler, 1);
  a.join();
  b.join();
  EXPECT_EQ(body->calls.load(), 4);  // one fill: K = 4 bearings
  EXPECT_EQ(calls[0] + calls[1], 4);
  EXPECT_TRUE(calls[0] == 0 || calls[1] == 0);
  EXPECT_TRUE(table.node_ready(80));
  EXPECT_EQ(table.nodes_filled(), 1u);
  // The same node filled by `add` on this thread alone: the same bits.
  DirectTable alone(std::make_shared<const CountingBody>(), k_bearings(4), 90.0, 0.5, {});
  table.fill_node(81);
  EXPECT_TRUE(same_bits(read(table, 40.2), read(alone, 40.2)));
}

TEST(DirectTableOnceInit, AFillGivenUpLeavesTheNodeEmptyForTheNextCaller) {
  auto body = std::make_shared<const CountingBody>();
  DirectTable table(body, k_bearings(4), 90.0, 0.5, {});
  const std::atomic<bool> cancel{true};
  EXPECT_EQ(table.fill_node(10, &cancel), 0);
  EXPECT_FALSE(table.node_ready(10));
  EXPECT_EQ(table.fill_node(10), 4);
  EXPECT_TRUE(table.node_ready(10));
  EXPECT_EQ(table.fill_node(10), 0);
}

profile::Profile one_period(const std::string& period) {
  auto p = profile::parse_profile("name = \"t\"\ntimezone = \"UTC\"\nskin_type = 2\n[[period]]\nname = \"day\"\n"
                                  "start = \"04:00\"\nend = \"20:00\"\n" + period, "test.toml");
  EXPECT_TRUE(p) << p.message();
  return std::move(p).value();
}

const std::string kRandom4 = "posture = \"standing\"\norientation = { mode = \"random\", bearings = 4 }\n";

exposure::BodyProvider provider_of(std::shared_ptr<const exposure::PosedBody> body) {
  return [body](const std::string&, const std::vector<exposure::Occluder>&) -> Result<std::shared_ptr<const exposure::PosedBody>> {
    return body;
  };
}

TableWarmer::DayEnd utc_midnight() {
  return [](sys_seconds t) { return sys_seconds{floor<days>(t) + days{1}}; };
}

// A sunny minute as the loop gives it: the pipeline's sun, a beam, sky and ground.
exposure::MinuteInput sunny(const MinutePipeline& pipeline, sys_seconds t) {
  const auto sun = pipeline.sun_at(t);
  return {t, {.direct_normal_wm2 = 0.2, .diffuse_wm2 = 0.1, .reflected_wm2 = 0.01, .global_wm2 = 0.25}, {sun.zenith_deg, sun.azimuth_deg}};
}

TEST(TableWarmer, PlansEachNodeOnceInTheOrderTheMinutesReadIt) {
  const MinutePipeline pipeline(kPayerne, {});
  auto pe = ProfileExposure::create(one_period(kRandom4), provider_of(std::make_shared<const CountingBody>()),
                                    {.direct_table_step_deg = 0.5});
  ASSERT_TRUE(pe) << pe.message();
  const ProfileExposure* profiles[] = {&*pe};
  const auto plan = warm_plan(pipeline, profiles, kJuly1 + hours{10}, kJuly1 + days{1});
  ASSERT_FALSE(plan.empty());
  EXPECT_EQ(plan.front().minute, kJuly1 + hours{10});  // the next minute first
  std::set<std::size_t> nodes;
  for (std::size_t i = 0; i < plan.size(); ++i) {
    if (i > 0) {
      EXPECT_LE(plan[i - 1].minute, plan[i].minute);
    }
    EXPECT_LT(plan[i].minute, kJuly1 + hours{20});  // the period ends at 20:00
    EXPECT_TRUE(nodes.insert(plan[i].node).second) << "node " << plan[i].node << " twice";
  }
  // Noon's zenith at Payerne on July 1 is about 23.7 deg: no node below it is planned.
  EXPECT_GE(*nodes.begin(), 46u);
}

TEST(TableWarmer, AfterItFinishesADaysMinutesFillNoNode) {
  const MinutePipeline pipeline(kPayerne, {});
  auto body = std::make_shared<const CountingBody>();
  auto pe = ProfileExposure::create(one_period(kRandom4), provider_of(body), {.direct_table_step_deg = 0.5});
  ASSERT_TRUE(pe) << pe.message();
  TableWarmer::Counts counts;
  {
    TableWarmer warmer(pipeline, {&*pe}, utc_midnight(), kJuly1, {.low_priority = false});
    ASSERT_TRUE(warmer.wait_idle(seconds{30}));
    counts = warmer.counts();
  }
  EXPECT_GT(counts.filled, 100u);  // the sun from the horizon to zenith 23.7 deg, in 0.5 deg nodes
  EXPECT_EQ(counts.irradiance_calls, static_cast<int>(4 * counts.filled));
  auto acc = pe->new_accumulator();
  int lookups = 0;
  for (sys_seconds t = kJuly1; t < kJuly1 + days{1}; t += minutes{1}) {
    const auto minute = sunny(pipeline, t);
    if (minute.sun.zenith_deg >= 90) continue;  // night: no table is read
    const auto outcome = pe->add_minute(minute, acc);
    lookups += outcome.table_lookups;
    // One sky evaluation per posture, no table fill.
    EXPECT_EQ(outcome.irradiance_calls, outcome.table_lookups) << date::format("%F %R", t);
  }
  EXPECT_GT(lookups, 800);
}

TEST(TableWarmer, DestroyedMidFillReturnsWithinOneBearing) {
  const MinutePipeline pipeline(kPayerne, {});
  auto body = std::make_shared<const CountingBody>(milliseconds{50});
  auto pe = ProfileExposure::create(one_period("posture = \"standing\"\norientation = { mode = \"random\", bearings = 16 }\n"),
                                    provider_of(body), {.direct_table_step_deg = 0.5});
  ASSERT_TRUE(pe) << pe.message();
  auto warmer = std::make_unique<TableWarmer>(pipeline, std::vector<const ProfileExposure*>{&*pe}, utc_midnight(),
                                              kJuly1 + hours{10}, TableWarmer::Options{.low_priority = false});
  while (body->calls.load() == 0) std::this_thread::yield();  // the first node's first bearing
  warmer.reset();
  // A node takes 16 casts: the warmer gave its first node up after the cast in flight (or one more).
  EXPECT_LT(body->calls.load(), 16);
  EXPECT_EQ(pe->direct_table_bytes(), 0u);
}

TEST(TableWarmer, DosesAreTheSameBitsWithAndWithoutIt) {
  const exposure::BodyProvider provider = testing::coarse_body_provider();
  ASSERT_TRUE(provider);
  const MinutePipeline pipeline(kPayerne, {});
  auto cold = ProfileExposure::create(one_period(kRandom4), provider, {.direct_table_step_deg = 0.5});
  auto warmed = ProfileExposure::create(one_period(kRandom4), provider, {.direct_table_step_deg = 0.5});
  ASSERT_TRUE(cold) << cold.message();
  ASSERT_TRUE(warmed) << warmed.message();
  // An hour of a July morning, every 2 minutes (about 20 nodes of 4 bearings).
  const sys_seconds from = kJuly1 + hours{6};
  const auto day_end = [from](sys_seconds) { return from + hours{1}; };
  {
    TableWarmer warmer(pipeline, {&*warmed}, day_end, from, {.low_priority = false});
    ASSERT_TRUE(warmer.wait_idle(seconds{60}));
    EXPECT_GT(warmer.counts().filled, 10u);
  }
  auto acc_cold = cold->new_accumulator();
  auto acc_warmed = warmed->new_accumulator();
  int cold_fills = 0, warmed_fills = 0;
  for (sys_seconds t = from; t < from + hours{1}; t += minutes{2}) {
    const auto c = cold->add_minute(sunny(pipeline, t), acc_cold);
    const auto w = warmed->add_minute(sunny(pipeline, t), acc_warmed);
    cold_fills += c.irradiance_calls - c.table_lookups;
    warmed_fills += w.irradiance_calls - w.table_lookups;
  }
  EXPECT_GT(cold_fills, 0);
  EXPECT_EQ(warmed_fills, 0);
  EXPECT_EQ(acc_warmed.serialize(), acc_cold.serialize());
}

}  // namespace
}  // namespace uvdose::pipeline
