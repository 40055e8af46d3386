// The checks of a journal record before import (issue 25, item 6): a record as the loop writes it
// passes; each field a tampered journal carried (an irradiance of 1e308, a minute 17 s off, a day
// 1999-13-45, a profile or zone nobody runs, a minute ahead of the clock, a raw sample outside its
// minute, a state that does not read back) refuses it, naming the field.
#include "daemon/loop/journal_checks.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace uvdose::daemon {
namespace {

constexpr std::int64_t kMinute = 1718964000;  // 2024-06-21T10:00:00Z, 12:00 in Zurich

store::MinuteCommit fresh() {
  store::MinuteCommit c;
  c.minute.minute_utc_s = kMinute;
  c.minute.status = store::MinuteStatus::measured;
  c.minute.global_wm2 = 0.2;
  c.minute.uvi = 8.0;
  c.minute.e_b_wm2 = 0.1;
  c.minute.e_d_wm2 = 0.1;
  c.minute.e_g_wm2 = 0.2;
  c.minute.zenith_deg = 30;
  c.minute.azimuth_deg = 180;
  c.minute.elevation_deg = 60;
  c.minute.sample_count = 1;
  c.raw.push_back(store::RawSampleRow{kMinute * 1000 + 30000, "sim", "global", "global", "wm2", "ok", "", 0.2, 20.0});
  c.doses.push_back(store::DoseRow{"walker", "nose", "2024-06-21", 10, 5, 1, 16, 20, "Europe/Zurich", std::nullopt, std::nullopt, std::nullopt, std::nullopt});
  return c;
}

JournalRecordRules rules() {
  JournalRecordRules r;
  r.present_minute_utc_s = kMinute + 3600;
  r.profile_zones["walker"] = {"nose", "forehead"};
  return r;
}

std::string refusal(const store::MinuteCommit& c) {
  const Status s = check_journal_record(c, rules());
  return s ? std::string() : s.message();
}

TEST(JournalChecks, ARecordAsTheLoopWritesItPasses) { EXPECT_EQ(refusal(fresh()), ""); }

TEST(JournalChecks, EachTamperedFieldRefusesTheRecordNamingIt) {
  struct Case {
    const char* expected;
    void (*tamper)(store::MinuteCommit&);
  };
  const Case cases[] = {
      {"global_wm2 1e+308 is outside the physical range", [](store::MinuteCommit& c) { c.minute.global_wm2 = 1e308; }},
      {"e_g_wm2 nan is outside", [](store::MinuteCommit& c) { c.minute.e_g_wm2 = std::numeric_limits<double>::quiet_NaN(); }},
      {"uvi 400 is outside", [](store::MinuteCommit& c) { c.minute.uvi = 400; }},
      {"is not a whole UTC minute (17 s past)", [](store::MinuteCommit& c) { c.minute.minute_utc_s += 17; }},
      {"ahead of the clock", [](store::MinuteCommit& c) { c.minute.minute_utc_s = 4102444800; }},
      {"day '1999-13-45' is not a calendar day", [](store::MinuteCommit& c) { c.doses[0].local_day = "1999-13-45"; }},
      {"is not the local day of minute", [](store::MinuteCommit& c) { c.doses[0].local_day = "2024-06-25"; }},
      {"profile 'nobody'", [](store::MinuteCommit& c) { c.doses[0].profile = "nobody"; }},
      {"has no such zone", [](store::MinuteCommit& c) { c.doses[0].zone = "tail"; }},
      {"unknown time zone", [](store::MinuteCommit& c) { c.doses[0].timezone = "Mars/Olympus"; }},
      {"total_jm2 1e+300 is outside", [](store::MinuteCommit& c) { c.doses[0].total_jm2 = 1e300; }},
      {"outside its minute", [](store::MinuteCommit& c) { c.raw[0].time_ms += 60000; }},
      {"interpolated minute", [](store::MinuteCommit& c) {
         c.replaced.push_back(c.minute);
         c.replaced.back().minute_utc_s = kMinute + 60;
       }},
      {"checkpoint of profile 'walker'", [](store::MinuteCommit& c) {
         c.states.push_back(store::StateRow{"walker", "2024-06-21", kMinute, {std::byte{1}, std::byte{2}}, "Europe/Zurich"});
       }},
  };
  for (const Case& k : cases) {
    store::MinuteCommit c = fresh();
    k.tamper(c);
    const std::string why = refusal(c);
    EXPECT_NE(why.find(k.expected), std::string::npos) << "expected '" << k.expected << "', got '" << why << "'";
  }
}

TEST(JournalChecks, AVirtualClockHasNoPresentToBeAheadOf) {
  store::MinuteCommit c = fresh();
  c.minute.minute_utc_s = kMinute + 86400;
  c.raw.clear();
  c.doses[0].local_day = "2024-06-22";
  JournalRecordRules r = rules();
  EXPECT_FALSE(check_journal_record(c, r));
  r.present_minute_utc_s.reset();
  EXPECT_TRUE(check_journal_record(c, r));
}

}  // namespace
}  // namespace uvdose::daemon
