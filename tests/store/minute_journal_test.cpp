// The spill journal on real files: a record round-trips to the bit, appends are durable and
// leave nothing half-written when the disk is full (/dev/full), a crash's torn last line is
// ignored, an unreadable line is kept aside, and an import resumes after an interruption.
#include "store/minute_journal.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace uvdose::store {
namespace {

namespace fs = std::filesystem;

MinuteCommit record(std::int64_t t) {
  MinuteCommit c;
  c.minute.minute_utc_s = t;
  c.minute.status = MinuteStatus::measured;
  c.minute.global_wm2 = 0.1 + 1e-17 * static_cast<double>(t);  // bits beyond 15 digits must survive
  c.minute.diffuse_wm2 = std::nextafter(0.05, 1.0);
  c.minute.uvi = 4.0;
  c.minute.e_b_wm2 = 0.123456789012345678;
  c.minute.flags = 0x800022u;
  c.minute.sample_count = 60;
  c.minute.zenith_deg = 40.000000000000007;
  c.replaced.push_back(c.minute);
  c.replaced.back().minute_utc_s = t - 60;
  c.replaced.back().status = MinuteStatus::interpolated;
  c.raw.push_back(RawSampleRow{t * 1000, "sim", "global", "global", "wm2", "ok", "bad \xff byte", 0.1, std::nullopt});
  c.doses.push_back(DoseRow{"walker", "nose", "2024-06-21", 1.0 / 3.0, 2, 3, 5.0 + 1.0 / 3.0, 7, "Europe/Zurich", 0.1 + 1.0 / 3.0, std::nullopt, std::nullopt, std::nullopt});
  c.states.push_back(StateRow{"walker", "2024-06-21", t, {std::byte{0}, std::byte{0xff}, std::byte{0x7f}}, "Europe/Zurich"});
  return c;
}

class JournalTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("uvdose_journal_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    path_ = (dir_ / "uvdose.db.journal").string();
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  std::string path_;
};

TEST_F(JournalTest, ARecordRoundTripsToTheBit) {
  const MinuteCommit c = record(1718964000);
  auto back = decode_journal_record(encode_journal_record(c));
  ASSERT_TRUE(back) << back.message();
  EXPECT_EQ(back->minute.minute_utc_s, c.minute.minute_utc_s);
  EXPECT_EQ(back->minute.global_wm2, c.minute.global_wm2);
  EXPECT_EQ(back->minute.diffuse_wm2, c.minute.diffuse_wm2);
  EXPECT_FALSE(back->minute.direct_normal_wm2);
  EXPECT_EQ(back->minute.e_b_wm2, c.minute.e_b_wm2);
  EXPECT_EQ(back->minute.zenith_deg, c.minute.zenith_deg);
  EXPECT_EQ(back->minute.flags, c.minute.flags);
  ASSERT_EQ(back->replaced.size(), 1u);
  EXPECT_EQ(back->replaced[0].status, MinuteStatus::interpolated);
  ASSERT_EQ(back->raw.size(), 1u);
  EXPECT_EQ(back->raw[0].detail, "bad \xef\xbf\xbd byte");  // replaced, not thrown on
  EXPECT_FALSE(back->raw[0].temperature_c);
  ASSERT_EQ(back->doses.size(), 1u);
  EXPECT_EQ(back->doses[0].direct_jm2, 1.0 / 3.0);
  EXPECT_EQ(back->doses[0].total_jm2, 5.0 + 1.0 / 3.0);
  EXPECT_EQ(back->doses[0].ambient_outdoor_jm2, 0.1 + 1.0 / 3.0);
  EXPECT_FALSE(back->doses[0].ambient_day_jm2.has_value());
  ASSERT_EQ(back->states.size(), 1u);
  EXPECT_EQ(back->states[0].blob, c.states[0].blob);
  EXPECT_FALSE(decode_journal_record("{\"minute\": 3}"));
}

// Issue 25, item 4 (fuzz_minute_journal's regress-* seeds): a field of the wrong JSON type or out of
// its integer's range is refused naming it. "t": 1e308 was converted to int64 out of range
// (undefined behaviour, and a decoded record); "t": 1e18 overflowed in milliseconds later.
TEST(JournalRecord, FieldsOfTheWrongTypeOrOutOfRangeAreRefusedNamingThem) {
  const std::string line = encode_journal_record(record(1718964000));
  nlohmann::json valid = nlohmann::json::parse(line);
  ASSERT_TRUE(decode_journal_record(valid.dump()));
  struct Case {
    const char* expected;
    void (*tamper)(nlohmann::json&);
  };
  const Case cases[] = {
      {"t: expected an integer", [](nlohmann::json& j) { j["minute"]["t"] = 1e308; }},
      {"t: 1000000000000000000 is outside", [](nlohmann::json& j) { j["minute"]["t"] = 1000000000000000000; }},
      {"t: -9223372036854775807 is outside", [](nlohmann::json& j) { j["minute"]["t"] = -9223372036854775807; }},
      {"t: expected an integer", [](nlohmann::json& j) { j["raw"][0]["t"] = -9.3e18; }},
      {"t: 400000000000 is outside", [](nlohmann::json& j) { j["states"][0]["t"] = 400000000000; }},
      {"flags: -1 is outside", [](nlohmann::json& j) { j["minute"]["flags"] = -1; }},
      {"flags: 4294967296 is outside", [](nlohmann::json& j) { j["minute"]["flags"] = 4294967296; }},
      {"samples: expected an integer", [](nlohmann::json& j) { j["minute"]["samples"] = 1.5; }},
      {"eb: expected a number", [](nlohmann::json& j) { j["minute"]["eb"] = "0.1"; }},
      {"p: expected a string", [](nlohmann::json& j) { j["doses"][0]["p"] = 7; }},
      {"doses: expected an array", [](nlohmann::json& j) { j["doses"] = nlohmann::json::object(); }},
      {"aout: expected a number", [](nlohmann::json& j) { j["doses"][0]["aout"] = "12"; }},
  };
  for (const Case& k : cases) {
    nlohmann::json j = valid;
    k.tamper(j);
    auto r = decode_journal_record(j.dump());
    ASSERT_FALSE(r) << k.expected << ": decoded " << j.dump();
    EXPECT_NE(r.message().find(k.expected), std::string::npos) << "expected '" << k.expected << "', got '" << r.message() << "'";
  }
}

// A journal spilled by a uvdosed of schema 4 has dose rows without the ambient: they import, with
// no ambient (not a refused record, and not a zero).
TEST(JournalRecord, ADoseRowWithoutTheAmbientOfANewerWriterIsRead) {
  nlohmann::json j = nlohmann::json::parse(encode_journal_record(record(1718964000)));
  j["doses"][0].erase("aout");
  j["doses"][0].erase("aday");
  auto r = decode_journal_record(j.dump());
  ASSERT_TRUE(r) << r.message();
  ASSERT_EQ(r->doses.size(), 1u);
  EXPECT_EQ(r->doses[0].total_jm2, 5.0 + 1.0 / 3.0);
  EXPECT_FALSE(r->doses[0].ambient_outdoor_jm2.has_value());
  EXPECT_FALSE(r->doses[0].ambient_day_jm2.has_value());
}

TEST_F(JournalTest, AppendOnAFullDiskFailsWithoutPartialRecords) {
  const MinuteCommit c = record(60);
  const Status s = append_journal("/dev/full", {&c});
  ASSERT_FALSE(s);
  EXPECT_NE(s.message().find("No space left"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("/dev/full"), std::string::npos) << s.message();
}

TEST_F(JournalTest, ImportWritesInOrderSkipsWhatIsStoredAndRemovesTheFile) {
  const MinuteCommit a = record(60), b = record(120), c = record(180);
  ASSERT_TRUE(append_journal(path_, {&a, &b}));
  ASSERT_TRUE(append_journal(path_, {&c}));
  EXPECT_EQ(journal_record_count(path_), 3u);
  // The database fails at the second record: the file stays whole for the next try.
  std::vector<std::int64_t> written;
  auto r = import_journal(path_, [&](const MinuteCommit& m) {
    if (m.minute.minute_utc_s == 120) throw SqliteError("disk full", SQLITE_FULL);
    written.push_back(m.minute.minute_utc_s);
  });
  EXPECT_FALSE(r.complete);
  EXPECT_EQ(r.imported, 1u);
  EXPECT_NE(r.database_error.find("disk full"), std::string::npos);
  EXPECT_EQ(journal_record_count(path_), 3u);
  // The next try: the first is stored already (a constraint), the rest go in, in order.
  r = import_journal(path_, [&](const MinuteCommit& m) {
    if (m.minute.minute_utc_s == 60) throw SqliteError("UNIQUE constraint failed", SQLITE_CONSTRAINT_PRIMARYKEY);
    written.push_back(m.minute.minute_utc_s);
  });
  EXPECT_TRUE(r.complete);
  EXPECT_EQ(r.imported, 2u);
  EXPECT_EQ(r.already_stored, 1u);
  EXPECT_EQ(written, (std::vector<std::int64_t>{60, 120, 180}));
  EXPECT_FALSE(fs::exists(path_));
}

TEST_F(JournalTest, ATornLastLineIsIgnoredAndABadLineIsKeptAside) {
  const MinuteCommit a = record(60), b = record(120);
  ASSERT_TRUE(append_journal(path_, {&a}));
  { std::ofstream(path_, std::ios::app) << "{not json\n"; }
  ASSERT_TRUE(append_journal(path_, {&b}));
  { std::ofstream(path_, std::ios::app) << encode_journal_record(record(180)).substr(0, 40); }  // a crash mid-append
  EXPECT_EQ(journal_record_count(path_), 3u);
  std::vector<std::int64_t> written;
  auto r = import_journal(path_, [&](const MinuteCommit& m) { written.push_back(m.minute.minute_utc_s); });
  EXPECT_TRUE(r.complete);
  EXPECT_TRUE(r.torn_tail);
  ASSERT_EQ(r.bad_lines.size(), 1u);
  EXPECT_NE(r.bad_lines[0].find("uvdose.db.journal:2:"), std::string::npos) << r.bad_lines[0];
  EXPECT_EQ(written, (std::vector<std::int64_t>{60, 120}));
  EXPECT_FALSE(fs::exists(path_));
  bool aside = false;
  for (const auto& e : fs::directory_iterator(dir_)) aside = aside || e.path().filename().string().starts_with("uvdose.db.journal.rejected-");
  EXPECT_TRUE(aside);
}

TEST_F(JournalTest, LocationsAreBesideTheDatabaseThenTheSpillDirectory) {
  EXPECT_EQ(journal_locations("/var/lib/uvdose/uvdose.db", ""), (std::vector<std::string>{"/var/lib/uvdose/uvdose.db.journal"}));
  EXPECT_EQ(journal_locations("/var/lib/uvdose/uvdose.db", "/spill"),
            (std::vector<std::string>{"/var/lib/uvdose/uvdose.db.journal", "/spill/uvdose.db.journal"}));
}

// Issue 25, item 6: a record the caller's check refuses is not written; it goes, with its reason
// and its original text, to <journal>.rejected-<time>, and the journal is removed once the rest
// is stored.
TEST_F(JournalTest, RecordsTheCheckRefusesGoAsideWithTheirReason) {
  const MinuteCommit a = record(60), b = record(120), c = record(180);
  ASSERT_TRUE(append_journal(path_, {&a, &b, &c}));
  std::vector<std::int64_t> written;
  auto r = import_journal(
      path_, [&](const MinuteCommit& m) { written.push_back(m.minute.minute_utc_s); },
      [](const MinuteCommit& m) -> Status {
        if (m.minute.minute_utc_s == 120) return make_error("minute 120 is ahead of the clock");
        return Ok{};
      });
  EXPECT_TRUE(r.complete);
  EXPECT_EQ(r.imported, 2u);
  EXPECT_EQ(written, (std::vector<std::int64_t>{60, 180}));
  ASSERT_EQ(r.bad_lines.size(), 1u);
  EXPECT_NE(r.bad_lines[0].find("uvdose.db.journal:2: minute 120 is ahead of the clock"), std::string::npos) << r.bad_lines[0];
  EXPECT_FALSE(fs::exists(path_));
  ASSERT_FALSE(r.rejected_file.empty());
  std::ifstream in(r.rejected_file);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_NE(line.find("\"line\":2"), std::string::npos) << line;
  EXPECT_NE(line.find("\"reason\":\"minute 120 is ahead of the clock\""), std::string::npos) << line;
  auto kept = decode_journal_record(nlohmann::json::parse(line).at("record").get<std::string>());
  ASSERT_TRUE(kept) << kept.message();  // the original record, whole
  EXPECT_EQ(kept->minute.minute_utc_s, 120);
  EXPECT_FALSE(std::getline(in, line));
}

}  // namespace
}  // namespace uvdose::store
