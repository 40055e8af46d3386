// The minute loop in process, on a stepped clock, with the simulated instrument over loopback
// Modbus TCP and a real SQLite file: a database that refuses writes (read-only, then full) keeps
// the loop going with minutes in the spill journal (fsync'd, beside the database or in the spill
// directory; memory only when no journal takes them), written once it accepts writes again or at
// the next start; a deleted database file is put back; a shutdown with minutes not kept is an error;
// short gaps are interpolated and flagged; a reload keeps the doses, a refused one too; a
// profile's day turns at its own midnight; rows ahead of the clock never block the present minute,
// a tampered journal is refused record by record, a deleted -wal or -shm loses nothing.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "station/daemon_config.hpp"
#include "store/day_replay.hpp"
#include "daemon/loop/minute_loop.hpp"
#include "store/minute_journal.hpp"
#include "tests/daemon/loop/loop_test_support.hpp"

namespace uvdose::daemon {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono;

constexpr const char* kProfile = R"(name = "Walker"
timezone = "Europe/Zurich"
skin_type = 2
[[period]]
name = "out"
start = "06:00"
end = "20:00"
postures = [ { posture = "standing", weight = 1.0 } ]
orientation = { mode = "random", bearings = 4 }
)";

std::string config_text(const std::string& faults, int max_gap_min, const std::string& extra = "") {
  return std::string(R"([station]
name = "Loop test"
latitude_deg = 46.8123
longitude_deg = 6.9422
elevation_m = 491
timezone = "Europe/Zurich"
[[instrument]]
name = "sim"
driver = "simulated"
poll_interval_s = 60
timeout_ms = 300
reconnect_min_ms = 100
reconnect_max_ms = 200
[instrument.simulation]
seed = 3
update_interval_s = 60
)") + (faults.empty() ? "" : "faults = \"" + faults + "\"\n") +
         "[loop]\nmax_interpolation_gap_min = " + std::to_string(max_gap_min) + R"(
[engine]
resolution = "coarse"
directions = 32
[[profile]]
name = "walker"
file = "walker.toml"
[storage]
database = "uvdose.db"
)" + extra;
}

class MinuteLoopTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("uvdose_loop_" + std::to_string(::getpid()) + "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    std::ofstream(dir_ / "walker.toml") << kProfile;
  }
  void TearDown() override { fs::remove_all(dir_); }

  void start(const std::string& faults = "", int max_gap_min = 0, const std::string& extra = "") {
    loop_.reset();  // a restart: the previous loop and its database connection go first
    store_.reset();
    const std::string file = (dir_ / "uvdosed.toml").string();
    std::ofstream(file) << config_text(faults, max_gap_min, extra);
    auto cfg = config::load_daemon_config(file);
    ASSERT_TRUE(cfg) << cfg.message();
    config_ = *cfg;
    auto store = store::Store::open(config_.storage.database);
    ASSERT_TRUE(store) << store.message();
    store_ = std::make_unique<store::Store>(std::move(*store));
    auto provider = testing::small_body_provider(dir_ / "cache");
    ASSERT_TRUE(provider) << provider.message();
    provider_ = *provider;
    loop_ = std::make_unique<MinuteLoop>(config_, clock_, *store_, provider_, snapshots_, nullptr);
    ASSERT_TRUE(loop_->initialize());
    ASSERT_TRUE(loop_->start_polling());
  }
  // One minute: the clock passes the middle of the minute (the poll), then its end.
  void minute() {
    clock_.advance(seconds(31));
    loop_->wait_for_samples(seconds(10));
    clock_.advance(seconds(31));
    loop_->process_next_minute();
    clock_.set(floor<minutes>(clock_.now()));
  }
  std::int64_t count(const std::string& sql) {
    auto s = store_->connection().prepare(sql);
    s.step();
    return s.int64(0);
  }
  // The stored day the replay tests read back: two measured minutes (`early` after them), a
  // restart and three dead minutes, a reload of the configuration with `reload_extra`, three more
  // measured minutes (the gap of four interpolated; `late` after them).
  void restart_and_reload_day(const std::string& reload_extra, std::shared_ptr<const Snapshot>& early,
                              std::shared_ptr<const Snapshot>& late) {
    start("", 5);
    minute();
    minute();
    early = snapshots_.load();
    start("no_response:1.0", 5);
    for (int i = 0; i < 3; ++i) minute();
    auto next = config::parse_daemon_config(toml::parse(config_text("", 5, reload_extra)), (dir_ / "uvdosed.toml").string());
    ASSERT_TRUE(next) << next.message();
    loop_->request_reload(*next);
    for (int i = 0; i < 3; ++i) minute();
    late = snapshots_.load();
    ASSERT_EQ(count("SELECT count(*) FROM minute WHERE status = 'interpolated'"), 4);
  }

  fs::path dir_;
  config::DaemonConfig config_;
  drivers::ManualClock clock_{UtcMillis(seconds(1718964000))};  // 2024-06-21T10:00:00Z, midday
  std::unique_ptr<store::Store> store_;
  exposure::BodyProvider provider_;
  SnapshotBox snapshots_;
  std::unique_ptr<MinuteLoop> loop_;
};

TEST_F(MinuteLoopTest, ReadOnlyThenFullDatabaseKeepsMinutesInTheJournalAndWritesThemLater) {
  start();
  for (int i = 0; i < 3; ++i) minute();
  EXPECT_EQ(count("SELECT count(*) FROM minute"), 3);
  const double dose_3 = snapshots_.load()->profiles.at(0).zones.at(0).total_jm2;

  store_->connection().exec("PRAGMA query_only = 1");  // refuses writes, as a read-only file does
  for (int i = 0; i < 3; ++i) minute();
  auto snap = snapshots_.load();
  EXPECT_FALSE(snap->database_error.empty());
  EXPECT_EQ(snap->pending_commits, 0u);
  EXPECT_EQ(snap->journal_minutes, 3u);
  EXPECT_EQ(store::journal_record_count((dir_ / "uvdose.db.journal").string()), 3u);
  ASSERT_FALSE(snap->active_alerts.empty());
  EXPECT_EQ(snap->active_alerts.front().kind, "storage");  // the operator sees it as an alert
  EXPECT_GT(snap->profiles.at(0).zones.at(0).total_jm2, dose_3);  // doses go on
  store_->connection().exec("PRAGMA query_only = 0");
  minute();  // writable again: the journal's minutes go first, then this one
  EXPECT_TRUE(snapshots_.load()->database_error.empty()) << snapshots_.load()->database_error;
  EXPECT_EQ(snapshots_.load()->pending_commits, 0u);
  EXPECT_EQ(snapshots_.load()->journal_minutes, 0u);
  EXPECT_FALSE(fs::exists(dir_ / "uvdose.db.journal"));
  EXPECT_TRUE(snapshots_.load()->active_alerts.empty() || snapshots_.load()->active_alerts.front().kind != "storage");
  EXPECT_EQ(count("SELECT count(*) FROM minute"), 7);

  // Full: no page may be added beyond what the file has now.
  const auto pages = count("PRAGMA page_count");
  store_->connection().exec("PRAGMA max_page_count = " + std::to_string(pages));
  for (int i = 0; i < 20 && snapshots_.load()->database_error.empty(); ++i) minute();
  EXPECT_FALSE(snapshots_.load()->database_error.empty());
  EXPECT_NE(snapshots_.load()->database_error.find("full"), std::string::npos) << snapshots_.load()->database_error;
  store_->connection().exec("PRAGMA max_page_count = 1073741823");
  minute();
  snap = snapshots_.load();
  EXPECT_TRUE(snap->database_error.empty()) << snap->database_error;
  EXPECT_EQ(snap->pending_commits, 0u);
  EXPECT_EQ(snap->journal_minutes, 0u);
  EXPECT_TRUE(loop_->finish_storage());
  const auto processed = static_cast<std::int64_t>(snap->minutes_processed);
  EXPECT_EQ(count("SELECT count(*) FROM minute"), processed);
  EXPECT_EQ(count("SELECT count(DISTINCT minute_utc) FROM minute"), processed);
  EXPECT_EQ(count("SELECT max(minute_utc) - min(minute_utc) FROM minute"), (processed - 1) * 60);
  // The stored daily dose is the in-memory one.
  auto s = store_->connection().prepare("SELECT total_jm2 FROM daily_dose WHERE zone = ?");
  s.bind(1, snap->profiles.at(0).zones.at(0).zone);
  ASSERT_TRUE(s.step());
  EXPECT_DOUBLE_EQ(s.real(0), snap->profiles.at(0).zones.at(0).total_jm2);
}

// Stopped while the database refuses writes: the journal keeps the minutes (it once exited 0 with
// them in memory, and they were gone); the next start writes them before anything new.
TEST_F(MinuteLoopTest, MinutesJournaledAtShutdownAreImportedAtTheNextStart) {
  start();
  for (int i = 0; i < 2; ++i) minute();
  store_->connection().exec("PRAGMA query_only = 1");
  for (int i = 0; i < 5; ++i) minute();
  const double dose = snapshots_.load()->profiles.at(0).zones.at(0).total_jm2;
  EXPECT_TRUE(loop_->finish_storage());  // kept (in the journal): not an error
  EXPECT_EQ(count("SELECT count(*) FROM minute"), 2);
  start();  // imports the journal, then resumes after its last minute
  EXPECT_EQ(count("SELECT count(*) FROM minute"), 7);
  EXPECT_FALSE(fs::exists(dir_ / "uvdose.db.journal"));
  minute();
  EXPECT_EQ(count("SELECT count(*) FROM minute"), 8);
  EXPECT_EQ(count("SELECT max(minute_utc) - min(minute_utc) FROM minute"), 7 * 60);
  EXPECT_GT(snapshots_.load()->profiles.at(0).zones.at(0).total_jm2, dose);  // the day goes on from the journaled doses
}

// The journal beside the database cannot be written (here: its name is taken by a directory, as
// when that disk is the full one): the spill directory takes the minutes. When no journal takes
// them, memory holds them and the shutdown names what is lost.
TEST_F(MinuteLoopTest, SpillDirectoryTakesOverAndAShutdownWithMinutesOnlyInMemoryIsAnError) {
  const fs::path spill = dir_ / "spill";
  start("", 0, "spill_dir = \"spill\"\n");
  minute();
  fs::create_directories(dir_ / "uvdose.db.journal");  // not a file: appends fail
  store_->connection().exec("PRAGMA query_only = 1");
  for (int i = 0; i < 3; ++i) minute();
  auto snap = snapshots_.load();
  EXPECT_EQ(snap->journal_minutes, 3u);
  ASSERT_EQ(snap->journal_files.size(), 1u);
  EXPECT_EQ(fs::path(snap->journal_files[0]), spill / "uvdose.db.journal");
  EXPECT_EQ(store::journal_record_count((spill / "uvdose.db.journal").string()), 3u);

  // Now the spill directory fails too (its journal's name taken by a directory): memory only.
  fs::rename(spill / "uvdose.db.journal", dir_ / "kept.journal");
  fs::create_directories(spill / "uvdose.db.journal");
  minute();
  minute();
  snap = snapshots_.load();
  EXPECT_EQ(snap->pending_commits, 2u);
  EXPECT_FALSE(snap->journal_error.empty());
  const Status kept = loop_->finish_storage();
  ASSERT_FALSE(kept);
  EXPECT_NE(kept.message().find("2 minute(s) from 2024-06-21T10:04:00Z to 2024-06-21T10:05:00Z could not be kept"),
            std::string::npos) << kept.message();
}

// `rm uvdose.db*` under the running loop: it notices at the next minute (the file's device and
// inode), never writes to the deleted file, puts the open database back at its path and goes on.
TEST_F(MinuteLoopTest, ADeletedDatabaseFileIsNoticedAndPutBackWithNothingLost) {
  start();
  for (int i = 0; i < 3; ++i) minute();
  for (const char* f : {"uvdose.db", "uvdose.db-wal", "uvdose.db-shm"}) fs::remove(dir_ / f);
  minute();
  ASSERT_TRUE(fs::exists(dir_ / "uvdose.db"));
  minute();
  EXPECT_TRUE(snapshots_.load()->database_error.empty()) << snapshots_.load()->database_error;
  // A fresh connection to the file at the path sees every minute, those before the deletion too.
  auto fresh = store::Store::open_read_only((dir_ / "uvdose.db").string());
  ASSERT_TRUE(fresh) << fresh.message();
  auto s = fresh->connection().prepare("SELECT count(*), count(DISTINCT minute_utc) FROM minute");
  ASSERT_TRUE(s.step());
  EXPECT_EQ(s.int64(0), 5);
  EXPECT_EQ(s.int64(1), 5);
  EXPECT_TRUE(loop_->finish_storage());
}

// Replaced by another file: not ours to touch; the minutes go to the journal, loudly.
TEST_F(MinuteLoopTest, AReplacedDatabaseFileIsNotWrittenAndMinutesGoToTheJournal) {
  start();
  minute();
  fs::rename(dir_ / "uvdose.db", dir_ / "moved.db");
  std::ofstream(dir_ / "uvdose.db") << "someone else's file";
  minute();
  minute();
  const auto snap = snapshots_.load();
  EXPECT_NE(snap->database_error.find("replaced"), std::string::npos) << snap->database_error;
  EXPECT_EQ(snap->journal_minutes, 2u);
  std::ifstream in(dir_ / "uvdose.db");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "someone else's file");
}

TEST_F(MinuteLoopTest, DeadInstrumentMinutesAreMissingAndShortGapsInterpolated) {
  start("", 5);
  minute();
  minute();
  // The instrument stops answering for three minutes, then comes back.
  start("no_response:1.0", 5);
  for (int i = 0; i < 3; ++i) minute();
  EXPECT_EQ(count("SELECT count(*) FROM minute WHERE status = 'missing'"), 3);
  EXPECT_GT(count("SELECT count(*) FROM minute WHERE status = 'missing' AND (flags & 64) != 0"), 0);
  const double dose_before = snapshots_.load()->profiles.at(0).zones.at(0).total_jm2;

  auto next = config::parse_daemon_config(toml::parse(config_text("", 5)), (dir_ / "uvdosed.toml").string());
  ASSERT_TRUE(next) << next.message();
  loop_->request_reload(*next);  // the instrument is healthy again; doses must survive the reload
  minute();                      // still the old, dead instrument: applied after this minute
  EXPECT_EQ(count("SELECT count(*) FROM minute WHERE status = 'missing'"), 4);
  minute();                      // the healthy one: the gap of four closes
  auto snap = snapshots_.load();
  EXPECT_EQ(count("SELECT count(*) FROM minute WHERE status = 'missing'"), 0);
  EXPECT_EQ(count("SELECT count(*) FROM minute WHERE status = 'interpolated' AND (flags & 1048576) != 0"), 4);
  EXPECT_EQ(count("SELECT count(*) FROM minute WHERE status = 'measured'"), 3);
  // Four interpolated minutes and one measured added to the dose kept across the reload.
  EXPECT_GT(snap->profiles.at(0).zones.at(0).total_jm2, dose_before);
}

// [engine] warm_direct_tables: the loop starts a table warmer, a reload stops it before the old
// profiles go and starts one over the new profiles, and the key turns it off (at a reload too).
TEST_F(MinuteLoopTest, AReloadReplacesTheTableWarmerAndTheKeyTurnsItOff) {
  start();
  ASSERT_NE(loop_->table_warmer(), nullptr);
  minute();
  auto same = config::parse_daemon_config(toml::parse(config_text("", 0)), (dir_ / "uvdosed.toml").string());
  ASSERT_TRUE(same) << same.message();
  loop_->request_reload(*same);
  minute();  // the reload applies after this minute
  ASSERT_NE(loop_->table_warmer(), nullptr);
  std::string off_text = config_text("", 0);
  off_text.replace(off_text.find("directions = 32\n"), 16, "directions = 32\nwarm_direct_tables = false\n");
  auto off = config::parse_daemon_config(toml::parse(off_text), (dir_ / "uvdosed.toml").string());
  ASSERT_TRUE(off) << off.message();
  EXPECT_FALSE(off->engine.warm_direct_tables);
  loop_->request_reload(*off);
  minute();
  EXPECT_EQ(loop_->table_warmer(), nullptr);
  minute();  // the loop fills its own nodes again
  EXPECT_EQ(count("SELECT count(*) FROM minute"), 4);
}

// What the viewer's time slider shows: the stored day replayed (DayReplay) gives the loop's own
// per-vertex doses to the bit, through a restart, a reload and a gap interpolated after the fact.
TEST_F(MinuteLoopTest, AReplayOfTheStoredDayGivesTheLoopsDosesToTheBit) {
  std::shared_ptr<const Snapshot> early, late;
  restart_and_reload_day("", early, late);
  if (HasFatalFailure()) return;

  const auto& live = late->profiles.at(0);
  ASSERT_TRUE(live.definition);
  auto made = DayReplay::create(*live.definition, provider_, late->direct_table_step_deg);
  ASSERT_TRUE(made) << made.message();
  const auto day = live.definition->local_day(sys_seconds(seconds(late->minute->minute_utc_s)));
  const auto check = [&](const Snapshot& s, std::int64_t expected_minutes) {
    const ReplayPoint p = (*made)->advance_to(*store_, day, s.minute->minute_utc_s + 60);
    EXPECT_EQ(p.minutes_added, expected_minutes);
    const auto& want = *s.profiles.at(0).vertex_total_jm2;
    ASSERT_EQ((*made)->doses().vertex_count(), want.size());
    std::size_t differ = 0;
    for (std::size_t v = 0; v < want.size(); ++v) differ += (*made)->doses().vertex_doses(v).total_jm2() != want[v];
    EXPECT_EQ(differ, 0u) << "of " << want.size() << " vertices";
    for (const auto& z : s.profiles.at(0).zones) {
      const auto i = (*made)->doses().zone_index(z.zone);
      ASSERT_TRUE(i);
      EXPECT_EQ((*made)->doses().zone_dose(*i).mean.total_jm2(), z.total_jm2) << z.zone;
      // The ratio the snapshot serves divides by the loop's ambient, which the replay finds too.
      ASSERT_TRUE(z.exposure_ratio) << z.zone;
      EXPECT_DOUBLE_EQ(*z.exposure_ratio, z.total_jm2 / s.profiles.at(0).ambient_outdoor_jm2) << z.zone;
    }
    EXPECT_GT(s.profiles.at(0).ambient_outdoor_jm2, 0.0);
    EXPECT_NEAR((*made)->ambient().outdoor_jm2(), s.profiles.at(0).ambient_outdoor_jm2, 1e-12 * s.profiles.at(0).ambient_outdoor_jm2);
    EXPECT_NEAR((*made)->ambient().all_day_jm2(), s.profiles.at(0).ambient_day_jm2, 1e-12 * s.profiles.at(0).ambient_day_jm2);
  };
  check(*late, 8);   // 2 measured, 4 interpolated, 2 measured
  check(*early, 2);  // back to the second minute
}

// The U95 beside the replayed doses: DayReplay, given the loop's budget inputs, sums the day's
// budget through the loop's own step, so each zone's U95 is the loop's to the bit: through a
// restart (the loop rebuilds the budget from the stored minutes), a reload that changes the
// budget's inputs (rebuilt again, with the new ones) and a gap interpolated after the fact.
TEST_F(MinuteLoopTest, AReplayOfTheStoredDayGivesTheLoopsU95ToTheBit) {
  std::shared_ptr<const Snapshot> early, late;
  restart_and_reload_day("[sky]\nalbedo_uncertainty = 0.05\n", early, late);
  if (HasFatalFailure()) return;
  ASSERT_FALSE(early->budget_inputs == late->budget_inputs);  // the reload changed them

  const auto check = [&](const Snapshot& s, std::int64_t expected_minutes) {
    const auto& live = s.profiles.at(0);
    ASSERT_TRUE(live.definition);
    auto made = DayReplay::create(*live.definition, provider_, s.direct_table_step_deg, s.sky_model, s.budget_inputs);
    ASSERT_TRUE(made) << made.message();
    const auto day = live.definition->local_day(sys_seconds(seconds(s.minute->minute_utc_s)));
    const ReplayPoint p = (*made)->advance_to(*store_, day, s.minute->minute_utc_s + 60);
    EXPECT_EQ(p.minutes_added, expected_minutes);
    ASSERT_NE((*made)->budget(), nullptr);
    int lit = 0;
    for (const auto& z : live.zones) {
      const auto i = (*made)->doses().zone_index(z.zone);
      ASSERT_TRUE(i);
      const dose::ZoneUncertainty u = (*made)->budget()->zone((*made)->doses().zone_dose(*i).mean);
      EXPECT_EQ(u.U95_jm2(), z.U95_jm2) << z.zone;
      lit += z.U95_jm2 > 0;
    }
    EXPECT_GT(lit, 0);
  };
  check(*late, 8);   // 2 measured, 4 interpolated, 2 measured; the new inputs
  check(*early, 2);  // the second minute, with the inputs of then
  // The day's rows store the same U95 (schema 6), and u = U95 / 2.
  std::map<std::string, std::pair<double, double>> stored;
  auto q = store_->connection().prepare("SELECT zone, u_jm2, U95_jm2 FROM daily_dose WHERE profile = 'walker'");
  while (q.step()) stored[q.text(0)] = {q.real(1), q.real(2)};
  ASSERT_EQ(stored.size(), late->profiles.at(0).zones.size());
  for (const auto& z : late->profiles.at(0).zones) {
    EXPECT_EQ(stored.at(z.zone).second, z.U95_jm2) << z.zone;
    EXPECT_EQ(2 * stored.at(z.zone).first, z.U95_jm2) << z.zone;
  }
}

TEST_F(MinuteLoopTest, StateIsCheckpointedEveryTenMinutesAndARestartReplaysTheRestToTheBit) {
  const auto doses = [this] {
    std::map<std::string, double> out;
    auto s = store_->connection().prepare(
        "SELECT zone, total_jm2, direct_jm2, ambient_outdoor_jm2, ambient_day_jm2 FROM daily_dose ORDER BY zone");
    while (s.step()) {
      out[s.text(0) + ".total"] = s.real(1);
      out[s.text(0) + ".direct"] = s.real(2);
      // The ambient is not in the checkpoint: a restart recomputes the day's from its stored minutes.
      out[s.text(0) + ".ambient_outdoor"] = s.is_null(3) ? -1 : s.real(3);
      out[s.text(0) + ".ambient_day"] = s.is_null(4) ? -1 : s.real(4);
    }
    return out;
  };
  start();
  for (int i = 0; i < 23; ++i) minute();
  // Dosed minutes 10:00 .. 10:22: checkpoints at 10:00, 10:10 and 10:20 only (state_checkpoint_min = 10).
  EXPECT_EQ(count("SELECT last_minute_utc FROM engine_state"), 1718964000 + 20 * 60);
  start();  // a restart: the checkpoint of 10:20, then 10:21 and 10:22 replayed from their stored rows
  minute();
  minute();
  const auto resumed = doses();
  ASSERT_FALSE(resumed.empty());

  // The same 25 minutes without a restart, on a fresh database.
  loop_.reset();
  store_.reset();
  for (const char* f : {"uvdose.db", "uvdose.db-wal", "uvdose.db-shm"}) fs::remove(dir_ / f);
  clock_.set(UtcMillis(seconds(1718964000)));
  start();
  for (int i = 0; i < 25; ++i) minute();
  EXPECT_EQ(doses(), resumed);
  int ambients = 0;  // every row has its ambient, and a sunny 10:00 gives it a value
  for (const auto& [key, value] : resumed)
    if (key.ends_with(".ambient_outdoor")) {
      EXPECT_GT(value, 0.0) << key;
      ++ambients;
    }
  EXPECT_GT(ambients, 0);
}

// A reload whose alert names a zone the body lacks is refused; the loop keeps the running
// configuration and its doses (it once lost the accumulators and crashed at the next minute).
TEST_F(MinuteLoopTest, ARefusedReloadKeepsTheDosesAndTheLoopRunning) {
  start();
  for (int i = 0; i < 3; ++i) minute();
  const double before = snapshots_.load()->profiles.at(0).zones.at(0).total_jm2;
  ASSERT_GT(before, 0);
  const std::string bad = (dir_ / "bad.toml").string();
  std::ofstream(bad) << config_text("", 0, "[[alert]]\nname = \"x\"\nprofile = \"walker\"\nzone = \"nose\"\nthreshold = 1\n");
  auto cfg = config::load_daemon_config(bad);
  ASSERT_TRUE(cfg) << cfg.message();
  // The parse refuses an unknown zone now (one validation for --check-config, start and reload);
  // the loop's own check stays as the last line, and it must give the doses back when it refuses.
  cfg->alerts.at(0).zone = "no_such_zone";
  loop_->request_reload(*cfg);
  minute();  // the reload is tried (and refused) after this minute
  minute();
  minute();
  const auto snap = snapshots_.load();
  ASSERT_EQ(snap->profiles.size(), 1u);
  EXPECT_GT(snap->profiles.at(0).zones.at(0).total_jm2, before);
  EXPECT_EQ(count("SELECT count(*) FROM minute"), 6);
}

// A profile in Pacific/Auckland next to the Zurich station: its daily dose turns at Auckland's
// midnight (12:00Z in June, NZST), not at the station's, and its rows say which zone's day they are.
TEST_F(MinuteLoopTest, AProfilesDayTurnsAtItsOwnMidnight) {
  std::ofstream(dir_ / "auckland.toml") << R"(name = "Auckland"
timezone = "Pacific/Auckland"
skin_type = 2
[[period]]
name = "all day"
start = "00:00"
end = "24:00"
posture = "standing"
orientation = { mode = "fixed", bearing_deg = 0 }
)";
  clock_.set(UtcMillis(seconds(1718964000 + 118 * 60)));  // 2024-06-21T11:58Z: 23:58 in Auckland
  start("", 0, "[[profile]]\nname = \"auckland\"\nfile = \"auckland.toml\"\n");
  for (int i = 0; i < 4; ++i) minute();
  const auto total = [this](const std::string& day) {
    auto s = store_->connection().prepare(
        "SELECT max(total_jm2), count(*), min(timezone), max(timezone) FROM daily_dose WHERE profile = 'auckland' AND local_day = ?");
    s.bind(1, day);
    s.step();
    EXPECT_EQ(s.text(2), "Pacific/Auckland");
    EXPECT_EQ(s.text(3), "Pacific/Auckland");
    return s.real(0);
  };
  const double d21 = total("2024-06-21"), d22 = total("2024-06-22");
  EXPECT_GT(d21, 0);  // 11:58 and 11:59Z
  EXPECT_GT(d22, 0);  // 12:00 and 12:01Z, from zero
  EXPECT_LT(d22, 1.5 * d21);
  // The walker (Zurich) stays on the station's day.
  EXPECT_EQ(count("SELECT count(DISTINCT local_day) FROM daily_dose WHERE profile = 'walker'"), 1);
  const auto snap = snapshots_.load();
  EXPECT_EQ(snap->profiles.at(1).local_day, "2024-06-22");
  EXPECT_EQ(snap->profiles.at(1).timezone, "Pacific/Auckland");
  EXPECT_EQ(snap->profiles.at(0).local_day, "2024-06-21");
}

// The rate (and so the time to a threshold) after a restart is a minute's increment: once it was
// the whole day's total restored from the checkpoint, as if received in one minute.
TEST_F(MinuteLoopTest, RateAfterARestartIsTheMinutesIncrementNotTheDaysTotal) {
  start();
  for (int i = 0; i < 12; ++i) minute();
  const auto before = snapshots_.load()->profiles.at(0).zones.at(0);
  ASSERT_GT(before.rate_jm2_per_min, 0);
  ASSERT_GT(before.total_jm2, 10 * before.rate_jm2_per_min * 0.5);
  start();
  minute();
  const auto after = snapshots_.load()->profiles.at(0).zones.at(0);
  EXPECT_GT(after.total_jm2, before.total_jm2);
  EXPECT_GT(after.rate_jm2_per_min, 0);
  EXPECT_LT(after.rate_jm2_per_min, 2 * before.rate_jm2_per_min) << "total " << after.total_jm2;
  EXPECT_NEAR(after.rate_jm2_per_min, after.total_jm2 - before.total_jm2, 1e-9 * after.total_jm2);
}

}  // namespace
}  // namespace uvdose::daemon

namespace uvdose::daemon {
namespace {

// Minute rows as a clock that ran ahead leaves them (a simulated run into tomorrow, a clock
// corrected back): marked by their sample count, which no live minute here has.
constexpr int kFromTheFuture = 999;
void store_from_the_future(store::Store& db, std::int64_t minute_utc_s) {
  store::MinuteCommit c;
  c.minute.minute_utc_s = minute_utc_s;
  c.minute.status = store::MinuteStatus::measured;
  c.minute.global_wm2 = 0.1;
  c.minute.e_g_wm2 = 0.1;
  c.minute.sample_count = kFromTheFuture;
  db.commit_minute(c);
}

// Issue 25, item 1: stored minutes ahead of the clock once held the loop back (it resumed after
// them, recording nothing until the clock passed them). Now the present minute is recorded, and
// the live minute takes the key of each stored one the clock reaches: that row goes to the
// quarantine table with its reason, never counted twice, never dropped.
TEST_F(MinuteLoopTest, MinutesStoredAheadOfTheClockNeverBlockThePresentMinute) {
  start();
  for (int i = 0; i < 2; ++i) minute();
  const std::int64_t present = to_unix_whole_seconds(floor<minutes>(clock_.now()));  // 10:02
  for (std::int64_t t : {present + 180, present + 240, present + 86400}) store_from_the_future(*store_, t);
  start();  // a restart on that database, with the clock at the present
  EXPECT_EQ(to_unix_whole_seconds(loop_->resume_minute()), present);
  minute();
  EXPECT_EQ(count("SELECT count(*) FROM minute WHERE minute_utc = " + std::to_string(present)), 1);
  for (int i = 0; i < 5; ++i) minute();  // 10:03 .. 10:07: through both rows of 10:05 and 10:06
  const std::string before_tomorrow = "minute_utc < " + std::to_string(present + 86400);
  EXPECT_EQ(count("SELECT count(*) FROM minute WHERE " + before_tomorrow), 8);
  EXPECT_EQ(count("SELECT max(minute_utc) - min(minute_utc) FROM minute WHERE " + before_tomorrow), 7 * 60);
  EXPECT_EQ(count("SELECT count(*) FROM minute WHERE sample_count = 999 AND " + before_tomorrow), 0);
  EXPECT_EQ(count("SELECT count(*) FROM minute WHERE sample_count = 999"), 1);  // tomorrow's waits
  EXPECT_EQ(count("SELECT count(*) FROM quarantine WHERE source_table = 'minute' AND reason LIKE '%ahead of the clock%'"), 2);
  EXPECT_EQ(count("SELECT count(*) FROM quarantine WHERE json_extract(row, '$.sample_count') = 999"), 2);
  // Reported while it lasts: status, metrics and the storage alert read these.
  auto snap = snapshots_.load();
  EXPECT_EQ(snap->ahead_of_clock_minutes, 1u);
  EXPECT_EQ(snap->ahead_of_clock_first_utc_s, present + 86400);
  EXPECT_EQ(snap->minutes_superseded, 2u);
  ASSERT_FALSE(snap->active_alerts.empty());
  EXPECT_EQ(snap->active_alerts.front().kind, "storage");
  EXPECT_NE(snap->active_alerts.front().message.find("ahead of the clock"), std::string::npos) << snap->active_alerts.front().message;
  EXPECT_TRUE(snap->database_error.empty());
  // The way out: moved aside, and the report clears at the next minute.
  const auto moved = store_->quarantine_from(to_unix_whole_seconds(floor<minutes>(clock_.now())), "test", 0);
  EXPECT_EQ(moved.minutes, 1);
  minute();
  EXPECT_EQ(snapshots_.load()->ahead_of_clock_minutes, 0u);
  EXPECT_TRUE(loop_->finish_storage());
}

// Issue 25, item 6: a journal is a file on disk, and its import once trusted it (g = 1e308 became
// a measured minute, a minute 17 s off, a day 1999-13-45, a profile nobody runs, a minute in
// 2100 that made the loop jump there). Every record now passes the checks of a fresh minute;
// refused ones go to <journal>.rejected-<time> with their reason, the rest is imported.
TEST_F(MinuteLoopTest, TamperedJournalRecordsAreRefusedWithTheirReasonAndTheRestImported) {
  start();
  for (int i = 0; i < 2; ++i) minute();
  store_->connection().exec("PRAGMA query_only = 1");
  for (int i = 0; i < 3; ++i) minute();  // 10:02 .. 10:04 in the journal
  EXPECT_TRUE(loop_->finish_storage());
  store_->connection().exec("PRAGMA query_only = 0");
  const fs::path journal = dir_ / "uvdose.db.journal";
  std::vector<std::string> lines;
  {
    std::ifstream in(journal);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
  }
  ASSERT_EQ(lines.size(), 3u);
  auto model = store::decode_journal_record(lines.back());
  ASSERT_TRUE(model) << model.message();
  ASSERT_FALSE(model->doses.empty());
  const std::int64_t last = model->minute.minute_utc_s;  // 10:04
  // Copies of the last record at later minutes (their own raw samples and checkpoints left out).
  auto at = [&](std::int64_t t) {
    store::MinuteCommit c = *model;
    c.minute.minute_utc_s = t;
    c.raw.clear();
    c.states.clear();
    c.replaced.clear();
    return c;
  };
  store::MinuteCommit huge = at(last + 60), off = at(last + 120 + 17), bad_day = at(last + 180), nobody = at(last + 240),
                      future = at(4102444800), fine = at(last + 300);  // 2100-01-01T00:00:00Z
  huge.minute.global_wm2 = 1e308;
  bad_day.doses[0].local_day = "1999-13-45";
  nobody.doses[0].profile = "nobody";
  ASSERT_TRUE(store::append_journal(journal.string(), {&huge, &off, &bad_day, &nobody, &future, &fine}));
  clock_.advance(minutes(10));  // the restart comes later: only the 2100 record is ahead of the clock
  const std::int64_t present = to_unix_whole_seconds(floor<minutes>(clock_.now()));
  start();
  EXPECT_EQ(to_unix_whole_seconds(loop_->resume_minute()), present);  // not 2100
  EXPECT_FALSE(fs::exists(journal));
  EXPECT_EQ(count("SELECT count(*) FROM minute WHERE minute_utc <= " + std::to_string(last)), 5);  // the three journaled
  EXPECT_EQ(count("SELECT count(*) FROM minute WHERE minute_utc = " + std::to_string(last + 300) + " AND status = 'measured'"), 1);
  EXPECT_EQ(count("SELECT count(*) FROM minute WHERE minute_utc > " + std::to_string(last) + " AND minute_utc < " +
                  std::to_string(last + 300)),
            0);
  EXPECT_EQ(count("SELECT count(*) FROM minute WHERE minute_utc >= " + std::to_string(present)), 0);
  EXPECT_EQ(count("SELECT count(*) FROM minute WHERE global_wm2 > 2"), 0);
  EXPECT_EQ(count("SELECT count(*) FROM daily_dose WHERE local_day = '1999-13-45' OR profile = 'nobody'"), 0);
  std::vector<std::string> rejected;
  for (const auto& e : fs::directory_iterator(dir_)) {
    if (!e.path().filename().string().starts_with("uvdose.db.journal.rejected-")) continue;
    std::ifstream in(e.path());
    for (std::string line; std::getline(in, line);) rejected.push_back(line);
  }
  ASSERT_EQ(rejected.size(), 5u);
  const char* reasons[] = {"outside the physical range", "not a whole UTC minute", "not a calendar day",
                           "no such profile is configured", "ahead of the clock"};
  for (std::size_t i = 0; i < 5; ++i) EXPECT_NE(rejected[i].find(reasons[i]), std::string::npos) << rejected[i];
  minute();
  EXPECT_EQ(count("SELECT count(*) FROM minute WHERE minute_utc = " + std::to_string(present)), 1);
}

// Issue 25, item 2: `rm uvdose.db-wal` under the loop once went unnoticed: it went on committing
// into the deleted WAL, and a crash lost every minute since the last checkpoint. Now the -wal and
// -shm are watched like the database file: the orphan is checkpointed into the database file
// through the open connection, the connection reopened, and the files at the path alone (what a
// kill -9 leaves) hold every minute.
TEST_F(MinuteLoopTest, ADeletedWalOrShmFileIsCheckpointedAndReopenedWithNothingLost) {
  start();
  for (int i = 0; i < 3; ++i) minute();
  // What a kill -9 now would leave: the files at the path, copied aside and opened.
  auto minutes_after_a_crash = [&](const std::string& name) -> std::int64_t {
    const fs::path copy = dir_ / name;
    fs::create_directories(copy);
    fs::copy_file(dir_ / "uvdose.db", copy / "uvdose.db");
    if (fs::exists(dir_ / "uvdose.db-wal")) fs::copy_file(dir_ / "uvdose.db-wal", copy / "uvdose.db-wal");
    auto c = store::Connection::open((copy / "uvdose.db").string(), store::Connection::Mode::read_write);
    if (!c) return -1;
    auto s = c->prepare("SELECT count(*) FROM minute");
    s.step();
    return s.int64(0);
  };
  fs::remove(dir_ / "uvdose.db-wal");
  minute();
  EXPECT_TRUE(fs::exists(dir_ / "uvdose.db-wal"));
  EXPECT_TRUE(snapshots_.load()->database_error.empty()) << snapshots_.load()->database_error;
  EXPECT_EQ(minutes_after_a_crash("crash1"), 4);
  fs::remove(dir_ / "uvdose.db-shm");
  minute();
  EXPECT_TRUE(fs::exists(dir_ / "uvdose.db-shm"));
  EXPECT_TRUE(snapshots_.load()->database_error.empty()) << snapshots_.load()->database_error;
  EXPECT_EQ(minutes_after_a_crash("crash2"), 5);
  minute();
  EXPECT_EQ(minutes_after_a_crash("crash3"), 6);
  EXPECT_EQ(count("SELECT count(DISTINCT minute_utc) FROM minute"), 6);
  EXPECT_TRUE(loop_->finish_storage());
}

}  // namespace
}  // namespace uvdose::daemon
