// AlertRules on a real SQLite archive: a dose rule fires once per local day of the profile (its
// own zone), again on its next day; the stored alert and its outbox rows name the day's zone; a
// UVI rule fires on the station's day with hysteresis; a restart finds the day's alert and stays
// quiet; an alert the database refuses is logged once with its profile and zone, then stored later.
#include "daemon/alerts/alert_rules.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <sstream>

namespace uvdose::alerts {
namespace {

namespace fs = std::filesystem;

class AlertRulesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("uvdose_rules_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    open();
  }
  void TearDown() override {
    store_.reset();
    fs::remove_all(dir_);
  }
  void open() {
    store_.reset();
    auto s = store::Store::open((dir_ / "uvdose.db").string());
    ASSERT_TRUE(s) << s.message();
    store_ = std::make_unique<store::Store>(std::move(*s));
  }
  static config::AlertRule dose_rule() {
    config::AlertRule r;
    r.name = "forehead-1sed";
    r.profile = "*";
    r.zone = "forehead";
    r.threshold = 1;
    r.unit = config::DoseUnit::sed;
    r.actions = {"log", "webhook:ops"};
    return r;
  }
  static config::AlertRule uvi_rule() {
    config::AlertRule r;
    r.name = "uvi-6";
    r.kind = config::AlertKind::uvi;
    r.threshold = 6;
    r.clear_below = 5;
    r.actions = {"log"};
    return r;
  }
  std::int64_t count(const std::string& sql) {
    auto s = store_->connection().prepare(sql);
    s.step();
    return s.int64(0);
  }
  static store::MinuteRow minute(std::int64_t t, std::optional<double> uvi = std::nullopt) {
    store::MinuteRow r;
    r.minute_utc_s = t;
    r.uvi = uvi;
    return r;
  }

  fs::path dir_;
  std::unique_ptr<store::Store> store_;
};

TEST_F(AlertRulesTest, ADoseRuleFiresOncePerLocalDayOfTheProfile) {
  AlertRules rules(*store_, nullptr);
  rules.configure("Payerne", "Europe/Zurich", {dose_rule()});
  int announced = 0;
  rules.on_alert = [&](const store::AlertRow& a) {
    ++announced;
    EXPECT_EQ(a.timezone, "Pacific/Auckland");
  };
  std::map<std::string, double> totals{{"forehead", 50}, {"nose", 500}};
  ProfileDoses p{"night", 2, "2025-04-05", "Pacific/Auckland", &totals, 0, nullptr};
  rules.evaluate(minute(1000), "2025-04-05", {&p, 1});
  EXPECT_EQ(announced, 0);  // 50 J/m2 < 1 SED; the nose has no rule
  totals["forehead"] = 120;
  for (int i = 0; i < 3; ++i) rules.evaluate(minute(1060 + 60 * i), "2025-04-05", {&p, 1});
  EXPECT_EQ(announced, 1);
  ASSERT_EQ(rules.active().size(), 1u);
  EXPECT_EQ(rules.active()[0].local_day, "2025-04-05");
  // The profile's next day (the station's day has not changed): the alert ends, and fires again.
  p.local_day = "2025-04-06";
  totals["forehead"] = 10;
  rules.evaluate(minute(2000), "2025-04-05", {&p, 1});
  EXPECT_TRUE(rules.active().empty());
  totals["forehead"] = 101;
  rules.evaluate(minute(2060), "2025-04-05", {&p, 1});
  EXPECT_EQ(announced, 2);
  EXPECT_EQ(rules.fired_total(), 2u);
  EXPECT_EQ(count("SELECT count(*) FROM alert WHERE timezone = 'Pacific/Auckland'"), 2);
  EXPECT_EQ(count("SELECT count(*) FROM outbox WHERE target = 'webhook:ops' AND payload LIKE '%Pacific/Auckland%'"), 2);
  EXPECT_EQ(count("SELECT count(*) FROM outbox WHERE idempotency_key LIKE '%:2025-04-06:webhook:ops'"), 1);
}

// unit = "ratio": fires when a zone's dose reaches the threshold times the ambient outdoor dose of
// the profile's day; never without an ambient (the dose alone cannot make a ratio); the alert
// carries the ratio reached and the ratio asked for.
TEST_F(AlertRulesTest, ARatioRuleFiresOnTheZonesExposureRatio) {
  config::AlertRule r = dose_rule();
  r.name = "shoulders-0.8";
  r.zone = "*";
  r.unit = config::DoseUnit::ratio;
  r.threshold = 0.8;
  AlertRules rules(*store_, nullptr);
  rules.configure("Payerne", "Europe/Zurich", {r});
  std::vector<store::AlertRow> fired;
  rules.on_alert = [&](const store::AlertRow& a) { fired.push_back(a); };
  std::map<std::string, double> totals{{"shoulder_top_left", 500}, {"forehead", 300}};
  ProfileDoses p{"walker", 2, "2025-06-21", "Europe/Zurich", &totals, 0, nullptr};
  rules.evaluate(minute(1000), "2025-06-21", {&p, 1});
  EXPECT_TRUE(fired.empty());  // no ambient outdoors yet: no ratio, whatever the dose
  p.ambient_outdoor_jm2 = 1000;  // shoulder 0.5, forehead 0.3
  rules.evaluate(minute(1060), "2025-06-21", {&p, 1});
  EXPECT_TRUE(fired.empty());
  totals["shoulder_top_left"] = 850;  // 0.85
  rules.evaluate(minute(1120), "2025-06-21", {&p, 1});
  ASSERT_EQ(fired.size(), 1u);
  EXPECT_EQ(fired[0].zone, "shoulder_top_left");
  EXPECT_DOUBLE_EQ(fired[0].value, 0.85);
  EXPECT_DOUBLE_EQ(fired[0].threshold, 0.8);
  EXPECT_NE(fired[0].message.find("exposure ratio 0.85"), std::string::npos) << fired[0].message;
  // The ambient grows faster than the zone's dose: the ratio falls below, no second alert that day.
  p.ambient_outdoor_jm2 = 2000;
  rules.evaluate(minute(1180), "2025-06-21", {&p, 1});
  EXPECT_EQ(fired.size(), 1u);
}

TEST_F(AlertRulesTest, ARestartFindsTheDaysAlertAndDoesNotFireAgain) {
  std::map<std::string, double> totals{{"forehead", 150}};
  ProfileDoses p{"walker", 2, "2024-06-21", "Europe/Zurich", &totals, 0, nullptr};
  {
    AlertRules rules(*store_, nullptr);
    rules.configure("Payerne", "Europe/Zurich", {dose_rule()});
    rules.evaluate(minute(1000), "2024-06-21", {&p, 1});
    EXPECT_EQ(rules.fired_total(), 1u);
  }
  open();
  AlertRules again(*store_, nullptr);
  again.configure("Payerne", "Europe/Zurich", {dose_rule()});
  int announced = 0;
  again.on_alert = [&](const store::AlertRow&) { ++announced; };
  again.evaluate(minute(1060), "2024-06-21", {&p, 1});
  EXPECT_EQ(announced, 0);
  EXPECT_EQ(again.active().size(), 1u);  // known, listed, not repeated
  EXPECT_EQ(count("SELECT count(*) FROM alert"), 1);
}

TEST_F(AlertRulesTest, UviRuleHasHysteresisAndFollowsTheStationsDay) {
  AlertRules rules(*store_, nullptr);
  rules.configure("Payerne", "Europe/Zurich", {uvi_rule()});
  const std::span<const ProfileDoses> none;
  rules.evaluate(minute(0, 6.2), "2024-06-21", none);
  rules.evaluate(minute(60, 5.5), "2024-06-21", none);  // between clear_below and threshold: still high
  rules.evaluate(minute(120, 6.5), "2024-06-21", none);
  EXPECT_EQ(rules.fired_total(), 1u);
  ASSERT_EQ(rules.active().size(), 1u);
  EXPECT_EQ(rules.active()[0].timezone, "Europe/Zurich");
  rules.evaluate(minute(180, 4.9), "2024-06-21", none);  // cleared
  EXPECT_TRUE(rules.active().empty());
  rules.evaluate(minute(240, 7.0), "2024-06-21", none);  // high again, but once per station day
  EXPECT_EQ(rules.fired_total(), 1u);
  rules.evaluate(minute(300, 4.0), "2024-06-22", none);
  rules.evaluate(minute(360, 7.0), "2024-06-22", none);  // the station's next day
  EXPECT_EQ(rules.fired_total(), 2u);
  EXPECT_EQ(count("SELECT count(DISTINCT local_day) FROM alert WHERE kind = 'uvi'"), 2);
}

// It was logged every minute, naming neither profile nor zone.
TEST_F(AlertRulesTest, AnAlertTheDatabaseRefusesIsLoggedOnceWithProfileAndZoneAndStoredLater) {
  std::ostringstream out;
  auto previous = spdlog::default_logger();
  spdlog::set_default_logger(std::make_shared<spdlog::logger>("capture", std::make_shared<spdlog::sinks::ostream_sink_mt>(out)));
  AlertRules rules(*store_, nullptr);
  rules.configure("Payerne", "Europe/Zurich", {dose_rule()});
  std::map<std::string, double> totals{{"forehead", 150}};
  ProfileDoses p{"gardener", 2, "2024-06-21", "Europe/Zurich", &totals, 0, nullptr};
  store_->connection().exec("PRAGMA query_only = 1");
  for (int i = 0; i < 5; ++i) rules.evaluate(minute(1718964000 + 60 * i), "2024-06-21", {&p, 1});
  store_->connection().exec("PRAGMA query_only = 0");
  rules.evaluate(minute(1718964300), "2024-06-21", {&p, 1});
  spdlog::set_default_logger(previous);
  const std::string log = out.str();
  std::size_t lines = 0;
  for (std::size_t at = log.find("not stored yet"); at != std::string::npos; at = log.find("not stored yet", at + 1)) ++lines;
  EXPECT_EQ(lines, 1u) << log;
  EXPECT_NE(log.find("profile 'gardener', zone 'forehead'"), std::string::npos) << log;
  EXPECT_EQ(count("SELECT count(*) FROM alert"), 1);
  EXPECT_EQ(rules.fired_total(), 1u);
}

}  // namespace
}  // namespace uvdose::alerts

namespace uvdose::alerts {
namespace {

TEST_F(AlertRulesTest, AnUpperBoundRuleFiresWhenValuePlusU95ReachesTheThresholdAndCarriesBoth) {
  config::AlertRule upper = dose_rule();
  upper.name = "forehead-upper";
  upper.on = config::AlertRule::On::upper;
  AlertRules rules(*store_, nullptr);
  rules.configure("Payerne", "Europe/Zurich", {dose_rule(), upper});
  std::vector<store::AlertRow> fired;
  rules.on_alert = [&](const store::AlertRow& a) { fired.push_back(a); };
  std::map<std::string, double> totals{{"forehead", 85}}, U95{{"forehead", 10}};
  ProfileDoses p{"walker", 2, "2024-06-21", "Europe/Zurich", &totals, 0, &U95};
  rules.evaluate(minute(1000), "2024-06-21", {&p, 1});
  EXPECT_TRUE(fired.empty());  // 85 + 10 < 100 J/m2
  totals["forehead"] = 92;     // 92 + 10 >= 100: the band reaches 1 SED, the value does not
  rules.evaluate(minute(1060), "2024-06-21", {&p, 1});
  ASSERT_EQ(fired.size(), 1u);
  EXPECT_EQ(fired[0].rule, "forehead-upper");
  EXPECT_DOUBLE_EQ(fired[0].value, 92);
  EXPECT_DOUBLE_EQ(fired[0].U95.value(), 10);
  EXPECT_NE(fired[0].message.find("upper bound"), std::string::npos) << fired[0].message;
  EXPECT_EQ(count("SELECT count(*) FROM outbox WHERE payload LIKE '%\"U95\":10.0%' AND payload LIKE '%\"on\":\"upper\"%'"), 1);
  totals["forehead"] = 100;  // now the value itself: the default rule fires, carrying the U95 too
  rules.evaluate(minute(1120), "2024-06-21", {&p, 1});
  ASSERT_EQ(fired.size(), 2u);
  EXPECT_EQ(fired[1].rule, "forehead-1sed");
  EXPECT_DOUBLE_EQ(fired[1].U95.value(), 10);
  EXPECT_EQ(fired[1].message.find("upper bound"), std::string::npos) << fired[1].message;
  // Both are stored with their U95 (schema 6), and read back with it.
  EXPECT_EQ(count("SELECT count(*) FROM alert WHERE U95 = 10"), 2);
  for (const auto& a : store_->alerts(10, false)) EXPECT_DOUBLE_EQ(a.U95.value(), 10) << a.rule;
}

}  // namespace
}  // namespace uvdose::alerts
