// The SQLite archive on a real file: schema, one transaction per minute, no double count,
// state round trip, alerts once per day, outbox, retention, backup, read-only failures, a file
// that cannot be written refused at open, another application's file left untouched, readers that
// never create a file, a deleted or replaced file noticed.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "store/store.hpp"

namespace uvdose::store {
namespace {

namespace fs = std::filesystem;

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("uvdose_store_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    path_ = (dir_ / "uvdose.db").string();
  }
  void TearDown() override {
    fs::permissions(dir_, fs::perms::owner_all);
    fs::remove_all(dir_);
  }
  // What a current file looks like to a reader of schema 5: without the daily rows' and alerts'
  // uncertainty (6); the rows stay.
  static void downgrade_to_schema_five(Store& s) {
    s.connection().exec("ALTER TABLE daily_dose DROP COLUMN u_jm2");
    s.connection().exec("ALTER TABLE daily_dose DROP COLUMN U95_jm2");
    s.connection().exec("ALTER TABLE alert DROP COLUMN U95");
    s.connection().exec("PRAGMA user_version = 5");
  }
  // ... of schema 2: without minute.source (3), the quarantine table (4) and the daily ambient
  // (5) either.
  static void downgrade_to_schema_two(Store& s) {
    downgrade_to_schema_five(s);
    s.connection().exec("ALTER TABLE minute DROP COLUMN source");
    s.connection().exec("DROP TABLE quarantine");
    s.connection().exec("ALTER TABLE daily_dose DROP COLUMN ambient_outdoor_jm2");
    s.connection().exec("ALTER TABLE daily_dose DROP COLUMN ambient_day_jm2");
    s.connection().exec("PRAGMA user_version = 2");
  }
  static MinuteCommit minute(std::int64_t t, double dose) {
    MinuteCommit c;
    c.minute.minute_utc_s = t;
    c.minute.status = store::MinuteStatus::measured;
    c.minute.global_wm2 = 0.1;
    c.minute.uvi = 4.0;
    c.minute.e_b_wm2 = 0.05;
    c.minute.zenith_deg = 40;
    c.minute.azimuth_deg = 180;
    c.minute.elevation_deg = 50;
    c.doses.push_back(DoseRow{"gardener", "forehead", "2024-06-21", dose, 0, 0, dose, dose, "Europe/Zurich", std::nullopt, std::nullopt, std::nullopt, std::nullopt});
    c.states.push_back(StateRow{"gardener", "2024-06-21", t, {std::byte{1}, std::byte{2}, std::byte(dose)}, "Europe/Zurich"});
    return c;
  }
  fs::path dir_;
  std::string path_;
};

TEST_F(StoreTest, CreatesSchemaInWalModeWithFullSync) {
  auto s = Store::open(path_);
  ASSERT_TRUE(s) << s.message();
  EXPECT_EQ(s->schema_version(), kSchemaVersion);
  auto mode = s->connection().prepare("PRAGMA journal_mode");
  mode.step();
  EXPECT_EQ(mode.text(0), "wal");
  auto sync = s->connection().prepare("PRAGMA synchronous");
  sync.step();
  EXPECT_EQ(sync.int64(0), 2);  // FULL
}

TEST_F(StoreTest, MinuteIsTheKeyAndNeverCountedTwice) {
  auto s = Store::open(path_);
  ASSERT_TRUE(s);
  s->commit_minute(minute(1718964000, 10));
  EXPECT_THROW(s->commit_minute(minute(1718964000, 20)), SqliteError);
  // The failed second commit changed nothing: dose and state are those of the first.
  auto doses = s->doses("2024-06-21");
  ASSERT_EQ(doses.size(), 1u);
  EXPECT_EQ(doses[0].total_jm2, 10);
  auto states = s->load_states();
  ASSERT_EQ(states.size(), 1u);
  EXPECT_EQ(states[0].blob[2], std::byte(10));
  EXPECT_EQ(s->last_minute_utc_s(), 1718964000);
  s->commit_minute(minute(1718964060, 20));
  EXPECT_EQ(s->doses("2024-06-21")[0].total_jm2, 20);
  auto rows = s->minutes(1718964000, 1718964120);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_DOUBLE_EQ(rows[1].zenith_deg, 40);
}

// `uvdose import --to-database`: archive minutes with their source and sun; a minute the daemon
// (or an earlier import) stored stays as it was, and is not counted.
TEST_F(StoreTest, ImportedMinutesKeepTheirSourceAndNeverReplaceAStoredMinute) {
  auto s = Store::open(path_);
  ASSERT_TRUE(s);
  s->commit_minute(minute(1718964000, 10));
  std::vector<MinuteRow> rows(3);
  for (int i = 0; i < 3; ++i) {
    rows[i].minute_utc_s = 1718964000 + 60 * i;
    rows[i].status = MinuteStatus::measured;
    rows[i].global_wm2 = 0.2 + i;
    rows[i].zenith_deg = 30;
    rows[i].source = "woudc:20240621.csv";
  }
  EXPECT_EQ(s->import_minutes(rows), 2);
  EXPECT_EQ(s->import_minutes(rows), 0);
  const auto stored = s->minutes(1718964000, 1718964000 + 180);
  ASSERT_EQ(stored.size(), 3u);
  EXPECT_EQ(stored[0].source, "");  // the daemon's own
  EXPECT_DOUBLE_EQ(*stored[0].global_wm2, 0.1);
  EXPECT_DOUBLE_EQ(stored[0].zenith_deg, 40);
  EXPECT_EQ(stored[1].source, "woudc:20240621.csv");
  EXPECT_DOUBLE_EQ(*stored[2].global_wm2, 2.2);
  EXPECT_DOUBLE_EQ(stored[2].zenith_deg, 30);
}

// A database of schema 2 gains minute.source (NULL: its minutes are the station's own), then the
// quarantine table.
TEST_F(StoreTest, SchemaTwoMigratesToTheCurrentKeepingItsMinutes) {
  {
    auto s = Store::open(path_);
    ASSERT_TRUE(s);
    s->commit_minute(minute(60, 1));
    downgrade_to_schema_two(*s);
  }
  auto s = Store::open(path_);
  ASSERT_TRUE(s) << s.message();
  EXPECT_EQ(s->schema_version(), kSchemaVersion);
  const auto rows = s->minutes(0, 120);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].source, "");
}

// A schema 4 file (the release before the ambient dose) migrates to 5 without loss: every daily
// row keeps its values and has no ambient (NULL, not 0: its ratio is unknown); minutes, states and
// alerts stay; new rows carry their ambient.
TEST_F(StoreTest, SchemaFourMigratesToFiveKeepingEveryDailyRowWithoutAnAmbient) {
  {
    auto s = Store::open(path_);
    ASSERT_TRUE(s);
    downgrade_to_schema_five(*s);
    s->connection().exec("ALTER TABLE daily_dose DROP COLUMN ambient_outdoor_jm2");
    s->connection().exec("ALTER TABLE daily_dose DROP COLUMN ambient_day_jm2");
    s->connection().exec("PRAGMA user_version = 4");
  }
  {
    // Rows as uvdosed of schema 4 wrote them, through its own column list.
    auto c = Connection::open(path_, Connection::Mode::read_write);
    ASSERT_TRUE(c);
    for (int day = 1; day <= 30; ++day)
      for (const char* zone : {"forehead", "shoulders"})
        c->prepare("INSERT INTO daily_dose (profile, zone, local_day, direct_jm2, diffuse_jm2, reflected_jm2, total_jm2, "
                   "max_total_jm2, timezone) VALUES ('gardener', ?, ?, ?, 2, 0.5, ?, ?, 'Europe/Zurich')")
            .bind(1, std::string(zone)).bind(2, fmt::format("2024-06-{:02d}", day)).bind(3, double(day))
            .bind(4, day + 2.5).bind(5, 2.0 * day).run();
    c->exec("INSERT INTO minute (minute_utc, status, e_b_wm2, e_d_wm2, e_r_wm2, e_g_wm2, flags, sample_count) "
            "VALUES (60, 'measured', 0.1, 0.05, 0.01, 0.12, 0, 6)");
  }
  auto s = Store::open(path_);
  ASSERT_TRUE(s) << s.message();
  EXPECT_EQ(s->schema_version(), kSchemaVersion);
  const auto rows = s->doses_range("2024-06-01", "2024-06-30");
  ASSERT_EQ(rows.size(), 60u);
  for (const auto& r : rows) {
    const int day = std::stoi(r.local_day.substr(8));
    EXPECT_EQ(r.profile, "gardener");
    EXPECT_DOUBLE_EQ(r.direct_jm2, day);
    EXPECT_DOUBLE_EQ(r.total_jm2, day + 2.5);
    EXPECT_DOUBLE_EQ(r.max_total_jm2, 2.0 * day);
    EXPECT_EQ(r.timezone, "Europe/Zurich");
    EXPECT_FALSE(r.ambient_outdoor_jm2.has_value()) << r.local_day;
    EXPECT_FALSE(r.ambient_day_jm2.has_value()) << r.local_day;
  }
  EXPECT_TRUE(s->has_minute(60));
  // The migrated file takes rows with an ambient, and an update of an old row gains one.
  auto c = minute(120, 7);
  c.doses[0].local_day = "2024-06-05";
  c.doses[0].ambient_outdoor_jm2 = 14;
  c.doses[0].ambient_day_jm2 = 30;
  c.states[0].local_day = "2024-06-05";
  s->commit_minute(c);
  const auto day5 = s->doses("2024-06-05");
  ASSERT_EQ(day5.size(), 2u);
  EXPECT_EQ(day5[0].zone, "forehead");
  EXPECT_DOUBLE_EQ(day5[0].total_jm2, 7);
  EXPECT_DOUBLE_EQ(day5[0].ambient_outdoor_jm2.value(), 14);
  EXPECT_DOUBLE_EQ(day5[0].ambient_day_jm2.value(), 30);
  EXPECT_FALSE(day5[1].ambient_outdoor_jm2.has_value());  // shoulders: still the old row
  // Opening again migrates nothing more.
  auto again = Store::open(path_);
  ASSERT_TRUE(again) << again.message();
  EXPECT_EQ(again->doses_range("2024-06-01", "2024-06-30").size(), 60u);
}

// A schema 5 file (the release before the stored uncertainty) migrates to 6 without loss, backed
// up first: every daily row keeps its values (its ambient too) and has no u or U95 (NULL, not 0:
// unknown), an old alert has no U95; new rows and an update of an old day carry theirs.
TEST_F(StoreTest, SchemaFiveMigratesToSixKeepingEveryRowWithoutAnUncertainty) {
  {
    auto s = Store::open(path_);
    ASSERT_TRUE(s);
    downgrade_to_schema_five(*s);
  }
  {
    // Rows as uvdosed of schema 5 wrote them, through its own column lists.
    auto c = Connection::open(path_, Connection::Mode::read_write);
    ASSERT_TRUE(c);
    for (int day = 1; day <= 10; ++day)
      for (const char* zone : {"forehead", "shoulders"})
        c->prepare("INSERT INTO daily_dose (profile, zone, local_day, direct_jm2, diffuse_jm2, reflected_jm2, total_jm2, "
                   "max_total_jm2, timezone, ambient_outdoor_jm2, ambient_day_jm2) "
                   "VALUES ('gardener', ?, ?, ?, 2, 0.5, ?, ?, 'Europe/Zurich', ?, 300)")
            .bind(1, std::string(zone)).bind(2, fmt::format("2024-06-{:02d}", day)).bind(3, double(day))
            .bind(4, day + 2.5).bind(5, 2.0 * day).bind(6, 10.0 * day).run();
    c->exec("INSERT INTO alert (time_utc, rule, profile, zone, local_day, kind, value, threshold, message, timezone) "
            "VALUES (60, 'r', 'gardener', 'forehead', '2024-06-01', 'dose', 120, 100, 'old', 'Europe/Zurich')");
  }
  auto s = Store::open(path_);
  ASSERT_TRUE(s) << s.message();
  EXPECT_EQ(s->schema_version(), 6);
  {
    auto backup = Connection::open(path_ + ".schema-5.bak", Connection::Mode::read_only);
    ASSERT_TRUE(backup) << backup.message();
    auto v = backup->prepare("PRAGMA user_version");
    ASSERT_TRUE(v.step());
    EXPECT_EQ(v.int64(0), 5);
  }
  const auto rows = s->doses_range("2024-06-01", "2024-06-30");
  ASSERT_EQ(rows.size(), 20u);
  for (const auto& r : rows) {
    const int day = std::stoi(r.local_day.substr(8));
    EXPECT_DOUBLE_EQ(r.total_jm2, day + 2.5);
    EXPECT_DOUBLE_EQ(r.ambient_outdoor_jm2.value(), 10.0 * day);
    EXPECT_FALSE(r.u_jm2.has_value()) << r.local_day;
    EXPECT_FALSE(r.U95_jm2.has_value()) << r.local_day;
  }
  const auto old_alerts = s->alerts(10, false);
  ASSERT_EQ(old_alerts.size(), 1u);
  EXPECT_FALSE(old_alerts[0].U95.has_value());
  // New rows carry theirs; an update of an old day's row gains them.
  auto c = minute(120, 7);
  c.doses[0].local_day = "2024-06-05";
  c.doses[0].u_jm2 = 0.4;
  c.doses[0].U95_jm2 = 0.8;
  c.states[0].local_day = "2024-06-05";
  s->commit_minute(c);
  const auto day5 = s->doses("2024-06-05");
  ASSERT_EQ(day5.size(), 2u);
  EXPECT_DOUBLE_EQ(day5[0].u_jm2.value(), 0.4);
  EXPECT_DOUBLE_EQ(day5[0].U95_jm2.value(), 0.8);
  EXPECT_FALSE(day5[1].U95_jm2.has_value());  // shoulders: still the old row
  AlertRow a{0, 180, "r", "gardener", "forehead", "2024-06-05", "dose", "new", 130, 100, false, "Europe/Zurich", std::nullopt, false};
  a.U95 = 12.5;
  ASSERT_TRUE(s->insert_alert(a));
  const auto alerts = s->alerts(10, false);
  ASSERT_EQ(alerts.size(), 2u);
  EXPECT_DOUBLE_EQ(alerts[0].U95.value(), 12.5);  // newest first
  EXPECT_FALSE(alerts[1].U95.has_value());
}

// Before a migration the old archive is copied (VACUUM INTO) beside it, on a real SQLite file:
// the copy keeps the old schema version and the old rows; a second upgrade from the same version
// writes a second copy and leaves the first as it was.
TEST_F(StoreTest, MigrationBacksUpTheOldDatabaseFirst) {
  const auto make_schema_two = [&](int minutes) {
    auto s = Store::open(path_);
    ASSERT_TRUE(s) << s.message();
    for (int i = 1; i <= minutes; ++i)
      if (!s->has_minute(60 * i)) s->commit_minute(minute(60 * i, i));
    downgrade_to_schema_two(*s);
  };
  const auto backup_holds = [](const std::string& path, std::int64_t want_minutes) {
    auto c = Connection::open(path, Connection::Mode::read_only);
    ASSERT_TRUE(c) << c.message();
    auto v = c->prepare("PRAGMA user_version");
    ASSERT_TRUE(v.step());
    EXPECT_EQ(v.int64(0), 2) << path;
    auto n = c->prepare("SELECT count(*), sum(global_wm2) FROM minute");
    ASSERT_TRUE(n.step());
    EXPECT_EQ(n.int64(0), want_minutes) << path;
    EXPECT_DOUBLE_EQ(n.real(1), 0.1 * want_minutes) << path;
    auto q = c->prepare("SELECT count(*) FROM sqlite_master WHERE name = 'quarantine'");
    ASSERT_TRUE(q.step());
    EXPECT_EQ(q.int64(0), 0) << path << ": the copy is of the old schema";
  };
  {
    auto fresh = Store::open(path_);
    ASSERT_TRUE(fresh);
  }
  EXPECT_FALSE(fs::exists(Store::schema_backup_path(path_, 0))) << "a new file has nothing to back up";
  make_schema_two(2);
  const std::string first = path_ + ".schema-2.bak";
  ASSERT_EQ(Store::schema_backup_path(path_, 2), first);
  {
    auto s = Store::open(path_);
    ASSERT_TRUE(s) << s.message();
    EXPECT_EQ(s->schema_version(), kSchemaVersion);
  }
  ASSERT_TRUE(fs::exists(first));
  backup_holds(first, 2);
  EXPECT_FALSE(fs::exists(first + ".partial"));
  make_schema_two(3);
  EXPECT_EQ(Store::schema_backup_path(path_, 2), path_ + ".schema-2.2.bak");
  {
    auto s = Store::open(path_);
    ASSERT_TRUE(s) << s.message();
    EXPECT_EQ(s->minutes(0, 600).size(), 3u);
  }
  backup_holds(first, 2);
  backup_holds(path_ + ".schema-2.2.bak", 3);
  // A current database is opened again without another copy.
  {
    auto s = Store::open(path_);
    ASSERT_TRUE(s);
  }
  EXPECT_FALSE(fs::exists(path_ + ".schema-2.3.bak"));
  EXPECT_FALSE(fs::exists(path_ + ".schema-4.bak"));
}

// No copy, no migration: the open fails and the file stays at its old schema with its rows.
TEST_F(StoreTest, MigrationIsRefusedWhenTheBackupCannotBeWritten) {
  {
    auto s = Store::open(path_);
    ASSERT_TRUE(s);
    s->commit_minute(minute(60, 1));
    downgrade_to_schema_two(*s);
  }
  // VACUUM INTO cannot write where a non-empty directory stands.
  fs::create_directories(path_ + ".schema-2.bak.partial/blocker");
  auto s = Store::open(path_);
  ASSERT_FALSE(s);
  EXPECT_NE(s.message().find("schema-2.bak"), std::string::npos) << s.message();
  auto c = Connection::open(path_, Connection::Mode::read_only);
  ASSERT_TRUE(c);
  auto v = c->prepare("PRAGMA user_version");
  ASSERT_TRUE(v.step());
  EXPECT_EQ(v.int64(0), 2);
  EXPECT_FALSE(fs::exists(path_ + ".schema-2.bak"));
}

TEST_F(StoreTest, ReopenMigratesNothingAndKeepsData) {
  {
    auto s = Store::open(path_);
    s->commit_minute(minute(60, 1));
  }
  auto s = Store::open(path_);
  ASSERT_TRUE(s) << s.message();
  EXPECT_TRUE(s->has_minute(60));
}

TEST_F(StoreTest, NewerSchemaIsRefused) {
  {
    auto s = Store::open(path_);
    s->connection().exec("PRAGMA user_version = 99");
  }
  auto s = Store::open(path_);
  ASSERT_FALSE(s);
  EXPECT_NE(s.message().find("newer"), std::string::npos);
}

TEST_F(StoreTest, AlertFiresOncePerRuleProfileZoneAndDay) {
  auto s = Store::open(path_);
  AlertRow a{0, 100, "forehead-1sed", "gardener", "forehead", "2024-06-21", "dose", "1 SED reached", 100, 100, false, "Europe/Zurich", std::nullopt, false};
  auto first = s->insert_alert(a);
  ASSERT_TRUE(first.has_value());
  EXPECT_FALSE(s->insert_alert(a).has_value());
  a.local_day = "2024-06-22";
  EXPECT_TRUE(s->insert_alert(a).has_value());
  EXPECT_TRUE(s->acknowledge_alert(*first));
  EXPECT_EQ(s->alerts(10, true).size(), 1u);
}

TEST_F(StoreTest, OutboxIdempotencyAndBackoff) {
  auto s = Store::open(path_);
  auto id = s->insert_alert(AlertRow{0, 1, "r", "p", "z", "d", "dose", "m", 1, 1, false, "UTC", std::nullopt, false});
  OutboxRow r;
  r.alert_id = *id;
  r.target = "webhook:ops";
  r.payload = "{}";
  r.idempotency_key = "k1";
  r.next_attempt_utc_ms = 1000;
  s->enqueue_notification(r);
  s->enqueue_notification(r);  // same key: ignored
  EXPECT_EQ(s->pending_notifications(), 1);
  EXPECT_TRUE(s->due_notifications(999).empty());
  auto due = s->due_notifications(1000);
  ASSERT_EQ(due.size(), 1u);
  s->mark_failed(due[0].id, 1, 5000, "down");
  EXPECT_TRUE(s->due_notifications(4999).empty());
  s->mark_delivered(due[0].id, 6000);
  EXPECT_EQ(s->pending_notifications(), 0);
}

TEST_F(StoreTest, RetentionDropsOldRawSamplesOnly) {
  auto s = Store::open(path_);
  auto c = minute(1000, 1);
  c.raw.push_back(RawSampleRow{1000 * 1000, "uv", "global", "global", "wm2", "ok", "", 0.1, std::nullopt});
  s->commit_minute(c);
  s->apply_retention(RetentionPolicy{1, 0, 1}, 1000 + 2 * 86400);
  auto n = s->connection().prepare("SELECT count(*) FROM raw_sample");
  n.step();
  EXPECT_EQ(n.int64(0), 0);
  EXPECT_TRUE(s->has_minute(1000));
}

TEST_F(StoreTest, BackupIsAConsistentCopy) {
  auto s = Store::open(path_);
  s->commit_minute(minute(60, 7));
  const std::string backup = (dir_ / "backup.db").string();
  s->backup_to(backup);
  auto b = Store::open(backup);
  ASSERT_TRUE(b) << b.message();
  EXPECT_EQ(b->doses("2024-06-21")[0].total_jm2, 7);
  EXPECT_THROW(s->backup_to(backup), SqliteError);  // never overwrites
}

// Issue 25, item 11: a backup that fails half way (a full disk) leaves no target behind, so the
// retry is not refused with "already exists". The failure here: the temporary name is taken by a
// directory that is not empty, which neither SQLite nor the clean-up can replace.
TEST_F(StoreTest, AFailedBackupLeavesNoTargetAndTheRetryWorks) {
  auto s = Store::open(path_);
  s->commit_minute(minute(60, 7));
  const std::string backup = (dir_ / "retry.db").string();
  fs::create_directories(backup + ".partial/blocker");
  EXPECT_THROW(s->backup_to(backup), SqliteError);
  EXPECT_FALSE(fs::exists(backup));
  fs::remove_all(backup + ".partial");
  s->backup_to(backup);
  auto b = Store::open(backup);
  ASSERT_TRUE(b) << b.message();
  EXPECT_EQ(b->doses("2024-06-21")[0].total_jm2, 7);
  EXPECT_FALSE(fs::exists(backup + ".partial"));
}

TEST_F(StoreTest, ReadOnlyDatabaseFailsTransientlyAndKeepsStoredData) {
  // PRAGMA query_only makes SQLite refuse writes as a read-only file would, for root too.
  auto s = Store::open(path_);
  s->commit_minute(minute(60, 1));
  s->connection().exec("PRAGMA query_only = 1");
  try {
    s->commit_minute(minute(120, 2));
    FAIL() << "write succeeded on a query-only connection";
  } catch (const SqliteError& e) {
    EXPECT_TRUE(e.is_transient_write_failure()) << e.what() << " code " << e.code();
  }
  s->connection().exec("PRAGMA query_only = 0");
  s->commit_minute(minute(120, 2));
  EXPECT_TRUE(s->has_minute(60));
  EXPECT_TRUE(s->has_minute(120));
}

// An immutable file (chattr +i: refused to root too, like a read-only mount) is found at open,
// not at the first minute's write.
TEST_F(StoreTest, AFileThatCannotBeWrittenIsRefusedAtOpen) {
  { ASSERT_TRUE(Store::open(path_)); }
  fs::remove(path_ + "-wal");
  fs::remove(path_ + "-shm");
  if (std::system(("chattr +i " + path_ + " 2>/dev/null").c_str()) != 0) GTEST_SKIP() << "chattr +i unsupported here";
  auto s = Store::open(path_);
  std::system(("chattr -i " + path_).c_str());
  ASSERT_FALSE(s);
  EXPECT_NE(s.message().find("read-only"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find(path_), std::string::npos) << s.message();
}

// Another application's SQLite file: refused, and not switched to WAL (which would change it).
TEST_F(StoreTest, AnotherApplicationsDatabaseIsRefusedAndLeftUntouched) {
  {
    auto c = Connection::open(path_, Connection::Mode::read_write_create);
    ASSERT_TRUE(c);
    c->exec("CREATE TABLE invoices (id INTEGER PRIMARY KEY)");
  }
  auto s = Store::open(path_);
  ASSERT_FALSE(s);
  EXPECT_NE(s.message().find("not a uvdose database"), std::string::npos) << s.message();
  auto c = Connection::open(path_, Connection::Mode::read_only);
  ASSERT_TRUE(c);
  auto mode = c->prepare("PRAGMA journal_mode");
  ASSERT_TRUE(mode.step());
  EXPECT_EQ(mode.text(0), "delete");
  auto v = c->prepare("PRAGMA user_version");
  ASSERT_TRUE(v.step());
  EXPECT_EQ(v.int64(0), 0);
}

// The HTTP side (acknowledge) and the outbox attach: a missing file stays missing.
TEST_F(StoreTest, AttachNeverCreatesADatabase) {
  auto s = Store::attach(path_);
  EXPECT_FALSE(s);
  EXPECT_FALSE(fs::exists(path_));
  auto r = Store::open_read_only(path_);
  EXPECT_FALSE(r);
  EXPECT_FALSE(fs::exists(path_));
}

// A damaged file is refused at open (quick_check, or SQLite's own "malformed"), naming the file.
TEST_F(StoreTest, ACorruptFileIsRefusedAtOpen) {
  {
    auto s = Store::open(path_);
    ASSERT_TRUE(s);
    for (int i = 0; i < 200; ++i) s->commit_minute(minute(60 * (i + 1), i));
    s->connection().exec("PRAGMA wal_checkpoint(TRUNCATE)");
  }
  {
    std::fstream f(path_, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(4096);
    const std::string junk(8192, '\xab');
    f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
  }
  auto s = Store::open(path_);
  ASSERT_FALSE(s);
  EXPECT_NE(s.message().find(path_), std::string::npos) << s.message();
}

TEST_F(StoreTest, ADeletedOrReplacedFileIsNoticed) {
  auto s = Store::open(path_);
  ASSERT_TRUE(s);
  EXPECT_TRUE(s->check_file());
  fs::rename(path_, path_ + ".moved");
  const Status gone = s->check_file();
  ASSERT_FALSE(gone);
  EXPECT_NE(gone.message().find("deleted"), std::string::npos) << gone.message();
  std::ofstream(path_) << "x";
  const Status replaced = s->check_file();
  ASSERT_FALSE(replaced);
  EXPECT_NE(replaced.message().find("replaced"), std::string::npos) << replaced.message();
}

// Issue 25, item 1: the way out for rows a clock that ran ahead stored. Everything from a time on
// goes to the quarantine table with its reason, in one transaction: minutes with their sun, raw
// samples, checkpoints, alerts with their notifications, and doses of days not begun by then (in
// their own zone); what came before stays.
TEST_F(StoreTest, QuarantineFromMovesWhatIsAheadWithItsReasonAndKeepsThePast) {
  auto s = Store::open(path_);
  ASSERT_TRUE(s) << s.message();
  const std::int64_t today = 1718964000;  // 2024-06-21T10:00:00Z
  const std::int64_t tomorrow = today + 86400;
  for (std::int64_t t : {today, today + 60, tomorrow, tomorrow + 60}) {
    MinuteCommit c = minute(t, 1.0);
    c.raw.push_back(RawSampleRow{t * 1000 + 30000, "sim", "global", "global", "wm2", "ok", "", 0.1, std::nullopt});
    if (t >= tomorrow) {
      c.doses[0].local_day = "2024-06-22";
      c.states[0].local_day = "2024-06-22";
    }
    s->commit_minute(c);
  }
  AlertRow a;
  a.time_utc_s = tomorrow;
  a.rule = "sunburn";
  a.profile = "gardener";
  a.zone = "forehead";
  a.local_day = "2024-06-22";
  a.kind = "dose";
  a.timezone = "Europe/Zurich";
  const auto id = s->insert_alert(a);
  ASSERT_TRUE(id);
  s->enqueue_notification(OutboxRow{0, *id, "webhook:ops", "{}", "key-1", 0, 0, std::nullopt, ""});
  const MinuteSpan ahead = s->minutes_from(today + 120);
  EXPECT_EQ(ahead.minutes, 2);
  EXPECT_EQ(ahead.first_utc_s, tomorrow);
  EXPECT_EQ(ahead.last_utc_s, tomorrow + 60);
  EXPECT_EQ(s->last_minute_before(today + 120), today + 60);

  const QuarantineCounts n = s->quarantine_from(today + 120, "a clock ran ahead", 42);
  EXPECT_EQ(n.minutes, 2);
  EXPECT_EQ(n.raw_samples, 2);
  EXPECT_EQ(n.daily_doses, 1);  // 2024-06-22 starts after; 2024-06-21 had begun
  EXPECT_EQ(n.states, 1);       // the checkpoint of tomorrow's minute
  EXPECT_EQ(n.alerts, 1);
  EXPECT_EQ(n.notifications, 1);
  EXPECT_EQ(s->quarantined_rows(), n.total());
  EXPECT_EQ(s->last_minute_utc_s(), today + 60);
  EXPECT_EQ(s->minutes(0, tomorrow + 120).size(), 2u);
  EXPECT_EQ(s->doses("2024-06-21").size(), 1u);
  EXPECT_TRUE(s->doses("2024-06-22").empty());
  EXPECT_TRUE(s->alerts().empty());
  EXPECT_EQ(s->pending_notifications(), 0);
  auto q = s->connection().prepare(
      "SELECT count(*) FROM quarantine WHERE reason = 'a clock ran ahead' AND quarantined_utc = 42 AND source_table = 'minute' "
      "AND json_extract(row, '$.zenith_deg') = 40");
  ASSERT_TRUE(q.step());
  EXPECT_EQ(q.int64(0), 2);
  // The alert can fire again on its day: the real one is no longer blocked by the future's.
  EXPECT_TRUE(s->insert_alert(a));
}

// The live minute reaching a key a row from the future holds takes it; that row is kept.
TEST_F(StoreTest, SupersedeMinuteKeepsTheRowFromTheFutureInQuarantine) {
  auto s = Store::open(path_);
  ASSERT_TRUE(s) << s.message();
  MinuteCommit future = minute(600, 9.0);
  future.minute.sample_count = 999;
  s->commit_minute(future);
  EXPECT_THROW(s->commit_minute(minute(600, 1.0)), SqliteError);  // the key is taken
  s->supersede_minute(minute(600, 1.0), "ahead of the clock", 7);
  const auto rows = s->minutes(600, 660);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].sample_count, 0);
  EXPECT_EQ(s->quarantined_rows(), 1);
}

// Issue 25, item 2: `rm uvdose.db-wal` (or -shm) under an open connection is noticed; a
// checkpoint through that connection puts every committed page into the database file, and a
// reopen works with new files at the path.
TEST_F(StoreTest, ALostWalOrShmFileIsNoticedAndACheckpointAndReopenRecoverIt) {
  auto s = Store::open(path_);
  ASSERT_TRUE(s) << s.message();
  for (std::int64_t t = 60; t <= 300; t += 60) s->commit_minute(minute(t, 1.0));
  EXPECT_TRUE(s->check_wal_files());
  fs::remove(path_ + "-wal");
  const Status lost = s->check_wal_files();
  ASSERT_FALSE(lost);
  EXPECT_NE(lost.message().find("-wal file was deleted"), std::string::npos) << lost.message();
  s->checkpoint_into_database_file();
  ASSERT_TRUE(s->reopen(5000));
  EXPECT_TRUE(s->check_wal_files());
  EXPECT_TRUE(fs::exists(path_ + "-wal"));
  {
    // The database file alone (no -wal beside it) holds every minute.
    fs::copy_file(path_, (dir_ / "copy.db").string());
    auto copy = Store::open_read_only((dir_ / "copy.db").string());
    ASSERT_TRUE(copy) << copy.message();
    EXPECT_EQ(copy->minutes(0, 1000).size(), 5u);
  }
  fs::remove(path_ + "-shm");
  EXPECT_FALSE(s->check_wal_files());
  s->checkpoint_into_database_file();
  ASSERT_TRUE(s->reopen(5000));
  EXPECT_TRUE(s->check_wal_files());
  s->commit_minute(minute(360, 1.0));
  EXPECT_EQ(s->minutes(0, 1000).size(), 6u);
}

}  // namespace
}  // namespace uvdose::store
