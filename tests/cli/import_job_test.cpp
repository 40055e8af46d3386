// `uvdose import` and the archive paths of `uvdose expose`: WOUDC days to uvdose's CSV and back,
// the summary's counts, --to-database (measured minutes with their source and sun; a second
// import stores nothing twice; --doses stores the profiles' zone doses of each imported day), and
// expose over --format woudc and over --database giving the doses of expose over the same minutes
// as CSV.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/time.hpp"
#include "expose/expose_job.hpp"
#include "cli/import_job.hpp"
#include "station/daemon_config.hpp"
#include "store/day_replay.hpp"
#include "engine/exposure/mannequin_provider.hpp"
#include "store/store.hpp"
#include "tests/expose/expose_test_support.hpp"

namespace uvdose::cli {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono;

using testing::analytic_provider;

// A Broad-band day at Payerne: 30-minute global and diffuse means from 05:00 to 19:30 UTC, one
// value missing.
std::string woudc_day(const std::string& date) {
  std::string s =
      "#CONTENT\nClass,Category,Level,Form\nWOUDC,Broad-band,1.0,2\n\n"
      "#LOCATION\nLatitude,Longitude,Height\n46.8123,6.9422,491\n\n"
      "#TIMESTAMP\nUTCOffset,Date,Time\n+00:00:00," + date + ",\n\n#GLOBAL\nTime,Irradiance\n";
  std::string diffuse = "\n#DIFFUSE\nTime,Irradiance\n";
  for (int k = 0; k < 30; ++k) {
    const int minute = 5 * 60 + 30 * k;
    char t[32];  // room for any int, so GCC sees no truncation
    std::snprintf(t, sizeof t, "%02d:%02d:00", minute / 60, minute % 60);
    const double x = std::sin(3.14159265 * (k + 0.5) / 30);
    s += std::string(t) + "," + (k == 7 ? "" : std::to_string(0.25 * x)) + "\n";
    diffuse += std::string(t) + "," + std::to_string(0.1 * x) + "\n";
  }
  return s + diffuse;
}

class ImportJob : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("uvdose_import_test_" + std::to_string(getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "woudc");
    testing::write_payerne_station(dir_);
    write(dir_ / "profile.toml",
          "name = \"test walker\"\ntimezone = \"Europe/Zurich\"\nskin_type = 2\n"
          "[[period]]\nstart = \"10:00\"\nend = \"15:00\"\nposture = \"standing\"\n"
          "orientation = { mode = \"random\", bearings = 4 }\n");
    write(dir_ / "woudc" / "20240621.csv", woudc_day("2024-06-21"));
    write(dir_ / "woudc" / "20240622.csv", woudc_day("2024-06-22"));
  }
  void TearDown() override {
    if (!std::getenv("UVDOSE_KEEP_TEST_DIR")) fs::remove_all(dir_);
  }
  static void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }
  static std::string read(const fs::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  ImportOptions import_options() const {
    ImportOptions o;
    o.inputs = {(dir_ / "woudc").string()};
    o.reader.format = archive::Format::woudc;
    return o;
  }
  ExposeOptions expose_options(const std::string& out) const {
    ExposeOptions o;
    o.profile_path = (dir_ / "profile.toml").string();
    o.station_path = (dir_ / "station.toml").string();
    o.out_dir = (dir_ / out).string();
    return o;
  }
  fs::path dir_;
};

TEST_F(ImportJob, WoudcDaysBecomeMinuteCsvWithASummaryOfWhatWasSkipped) {
  auto o = import_options();
  o.out_csv = (dir_ / "minutes.csv").string();
  o.summary_json = (dir_ / "summary.json").string();
  std::ostringstream out, err;
  ASSERT_EQ(run_import(o, out, err), 0) << err.str();
  const std::string csv = read(dir_ / "minutes.csv");
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "time,global,diffuse,direct_normal,reflected");
  std::getline(lines, line);
  EXPECT_EQ(line.rfind("2024-06-21T05:00:00Z,", 0), 0u) << line;
  long rows = 1;
  while (std::getline(lines, line)) ++rows;
  EXPECT_EQ(rows, 2 * 30 * 30);  // every minute of every record: the missing global keeps its diffuse
  const auto j = nlohmann::json::parse(read(dir_ / "summary.json"));
  EXPECT_EQ(j["records"], 60);
  EXPECT_EQ(j["minutes"], 1800);
  EXPECT_EQ(j["missing_fields"], 2);  // the empty global of each day
  EXPECT_EQ(j["gaps"]["count"], 1);   // the night between the days
  EXPECT_EQ(j["skipped"]["no_value"]["count"], 0);
  EXPECT_NE(out.str().find("Files: 2  records read: 60  minutes out: 1800"), std::string::npos) << out.str();
}

TEST_F(ImportJob, ToDatabaseStoresMeasuredMinutesWithSourceAndSunOnce) {
  auto o = import_options();
  o.database_path = (dir_ / "uvdose.db").string();
  std::ostringstream out, err;
  ASSERT_EQ(run_import(o, out, err), 0) << err.str();
  EXPECT_NE(out.str().find("Stored 1800 minute(s)"), std::string::npos) << out.str();
  {
    auto db = store::Store::open(o.database_path);
    ASSERT_TRUE(db) << db.message();
    const auto from = to_unix_whole_seconds(date::sys_days(date::year{2024} / 6 / 21));
    const auto rows = db->minutes(from, from + 3 * 86400);
    ASSERT_EQ(rows.size(), 1800u);
    EXPECT_EQ(rows.front().source, "woudc:20240621.csv");
    EXPECT_EQ(rows.back().source, "woudc:20240622.csv");
    EXPECT_EQ(rows[300].status, store::MinuteStatus::measured);
    EXPECT_GT(rows[300].e_b_wm2, 0);
    EXPECT_GT(rows[300].elevation_deg, 0);  // the sun was computed and stored
    EXPECT_TRUE(rows[300].uvi);
  }
  std::ostringstream out2, err2;
  ASSERT_EQ(run_import(o, out2, err2), 0) << err2.str();
  EXPECT_NE(out2.str().find("Stored 0 minute(s)"), std::string::npos) << out2.str();
  EXPECT_NE(out2.str().find("already_stored        1800"), std::string::npos) << out2.str();
}

TEST_F(ImportJob, ExposeOverWoudcFilesAndOverTheDatabaseGivesTheDosesOfTheImportedCsv) {
  auto o = import_options();
  o.out_csv = (dir_ / "minutes.csv").string();
  o.database_path = (dir_ / "uvdose.db").string();
  o.station_path = (dir_ / "station.toml").string();
  std::ostringstream out, err;
  ASSERT_EQ(run_import(o, out, err), 0) << err.str();

  auto from_csv = expose_options("csv");
  from_csv.irradiance_path = o.out_csv;
  ASSERT_EQ(run_expose(from_csv, {analytic_provider(), {}}, out, err), 0) << err.str();
  auto from_woudc = expose_options("woudc");
  from_woudc.inputs = o.inputs;
  from_woudc.reader.format = archive::Format::woudc;
  ASSERT_EQ(run_expose(from_woudc, {analytic_provider(), {}}, out, err), 0) << err.str();
  auto from_db = expose_options("db");
  from_db.station_path.clear();  // the stored sun
  from_db.database_path = o.database_path;
  ASSERT_EQ(run_expose(from_db, {analytic_provider(), {}}, out, err), 0) << err.str();

  const std::string expected = read(dir_ / "csv" / "daily_zone_doses.csv");
  EXPECT_GT(std::count(expected.begin(), expected.end(), '\n'), 2);
  EXPECT_EQ(read(dir_ / "woudc" / "daily_zone_doses.csv"), expected);
  EXPECT_EQ(read(dir_ / "db" / "daily_zone_doses.csv"), expected);
  EXPECT_EQ(read(dir_ / "db" / "total_zone_doses.csv"), read(dir_ / "csv" / "total_zone_doses.csv"));
  // --from/--to on the database: the second day only.
  auto day2 = expose_options("db2");
  day2.station_path.clear();
  day2.database_path = o.database_path;
  day2.period.from = date::sys_days(date::year{2024} / 6 / 22);
  ASSERT_EQ(run_expose(day2, {analytic_provider(), {}}, out, err), 0) << err.str();
  const auto j = nlohmann::json::parse(read(dir_ / "db2" / "daily_zone_doses.json"));
  ASSERT_EQ(j["days"].size(), 1u);
  EXPECT_EQ(j["days"][0]["date"], "2024-06-22");
}

// --doses: the configuration's profiles replay each imported day (the daemon's own pipeline) and
// its zone doses are stored as the daemon stores a day's; a day that has doses already is kept.
TEST_F(ImportJob, DosesOfImportedDaysAreStoredAndADayWithDosesIsKept) {
  write(dir_ / "uvdosed.toml",
        read(dir_ / "station.toml") +
            "[engine]\nresolution = \"coarse\"\ndirections = 32\nthreads = 1\n"
            "[[profile]]\nname = \"walker\"\nfile = \"profile.toml\"\n[storage]\ndatabase = \"uvdose.db\"\n");
  auto o = import_options();
  o.database_path = (dir_ / "uvdose.db").string();
  o.doses = true;
  std::ostringstream out, err;
  // Without a configuration there are no profiles to run.
  EXPECT_EQ(run_import(o, out, err), 1);
  EXPECT_NE(err.str().find("--doses needs --to-database and --station"), std::string::npos) << err.str();
  o.station_path = (dir_ / "uvdose.db").string() + ".missing.toml";
  std::ostringstream err_missing;
  EXPECT_EQ(run_import(o, out, err_missing), 1);
  EXPECT_NE(err_missing.str().find(".missing.toml"), std::string::npos) << err_missing.str();

  {  // The daemon's own doses of 22 June, stored before the import.
    auto db = store::Store::open(o.database_path);
    ASSERT_TRUE(db) << db.message();
    ASSERT_EQ(db->import_doses({{"walker", "head", "2024-06-22", 1, 2, 3, 6, 7, "Europe/Zurich", std::nullopt, std::nullopt, std::nullopt, std::nullopt}}), 1);
  }
  o.station_path = (dir_ / "uvdosed.toml").string();
  o.summary_json = (dir_ / "summary.json").string();
  std::ostringstream out2, err2;
  ASSERT_EQ(run_import(o, out2, err2), 0) << err2.str();
  EXPECT_NE(out2.str().find("Profile walker: zone doses of 1 day(s) stored, 1 day(s) already had theirs (kept)"),
            std::string::npos) << out2.str();
  const auto j = nlohmann::json::parse(read(dir_ / "summary.json"));
  EXPECT_EQ(j["doses"]["days_written"], 1);
  EXPECT_EQ(j["doses"]["days_kept"], 1);

  auto db = store::Store::open(o.database_path);
  ASSERT_TRUE(db) << db.message();
  const auto kept = db->doses("2024-06-22");
  ASSERT_EQ(kept.size(), 1u);  // left as the daemon stored it
  EXPECT_EQ(kept[0].total_jm2, 6);
  const auto day = db->doses("2024-06-21");
  ASSERT_GT(day.size(), 10u);  // every zone of the body
  // What the replay of the whole day gives, to the bit.
  auto cfg = config::load_daemon_config(o.station_path);
  ASSERT_TRUE(cfg) << cfg.message();
  auto provider = exposure::mannequin_body_provider(config::body_settings(*cfg));
  ASSERT_TRUE(provider) << provider.message();
  auto replay = daemon::DayReplay::create(cfg->profiles.at(0).profile, *provider, cfg->engine.direct_table_step_deg,
                                          cfg->sky.model, pipeline::BudgetInputs{config::budget_settings(*cfg), cfg->sky.albedo});
  ASSERT_TRUE(replay) << replay.message();
  const date::local_days june21{date::year{2024} / 6 / 21};
  (*replay)->advance_to(*db, june21, daemon::local_day_span(cfg->profiles.at(0).profile, june21).end_utc_s);
  double most = 0;
  for (const auto& row : day) {
    EXPECT_EQ(row.timezone, "Europe/Zurich");
    const auto z = (*replay)->doses().zone_index(row.zone);
    ASSERT_TRUE(z) << row.zone;
    const auto want = (*replay)->doses().zone_dose(*z);
    EXPECT_EQ(row.total_jm2, want.mean.total_jm2()) << row.zone;
    EXPECT_EQ(row.direct_jm2, want.mean.direct_jm2) << row.zone;
    EXPECT_EQ(row.max_total_jm2, want.max_total_jm2) << row.zone;
    // The day's ambient, from the same replay: the ratio /api/v1/daily serves.
    ASSERT_TRUE(row.ambient_outdoor_jm2) << row.zone;
    EXPECT_EQ(*row.ambient_outdoor_jm2, (*replay)->ambient().outdoor_jm2()) << row.zone;
    EXPECT_EQ(row.ambient_day_jm2, (*replay)->ambient().all_day_jm2()) << row.zone;
    EXPECT_GT(*row.ambient_outdoor_jm2, 0) << row.zone;
    // And its uncertainty, the loop's budget over the same minutes (schema 6).
    ASSERT_TRUE(row.U95_jm2) << row.zone;
    EXPECT_EQ(*row.U95_jm2, (*replay)->budget()->zone(want.mean).U95_jm2()) << row.zone;
    EXPECT_EQ(row.u_jm2, (*replay)->budget()->zone(want.mean).u_jm2()) << row.zone;
    most = std::max(most, row.total_jm2);
  }
  EXPECT_GT(most, 100);  // five hours out in June at midday: hundreds of J/m2 on the most exposed zone
}

TEST_F(ImportJob, ErrorsNameTheFileAndLine) {
  write(dir_ / "woudc" / "20240623.csv", woudc_day("2024-06-23") + "\n#GLOBAL\nTime,Irradiance\n12:00:00,x\n");
  auto o = import_options();
  o.out_csv = (dir_ / "minutes.csv").string();
  std::ostringstream out, err;
  EXPECT_EQ(run_import(o, out, err), 1);
  EXPECT_NE(err.str().find("20240623.csv:"), std::string::npos) << err.str();
  EXPECT_NE(err.str().find("field 'Irradiance': 'x'"), std::string::npos) << err.str();
  ImportOptions none = import_options();
  EXPECT_EQ(run_import(none, out, err), 1);
  EXPECT_NE(err.str().find("give --out"), std::string::npos);
}

}  // namespace
}  // namespace uvdose::cli
