// Schema, forward migrations and the queries of the station archive.
#include "store/store.hpp"

#include <date/date.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <limits>

#include "common/atomic_file.hpp"
#include "common/time.hpp"
#include "common/time_zone.hpp"

namespace uvdose::store {
namespace {

// Forward migrations: entry k takes user_version k to k + 1. Never edit a shipped entry;
// append a new one and bump kSchemaVersion.
const char* const kMigrations[] = {
    R"sql(
CREATE TABLE raw_sample (
  time_ms INTEGER NOT NULL, instrument TEXT NOT NULL, channel TEXT NOT NULL,
  role TEXT NOT NULL, unit TEXT NOT NULL, value REAL, status TEXT NOT NULL, detail TEXT NOT NULL,
  temperature_c REAL,
  PRIMARY KEY (time_ms, instrument, channel)) WITHOUT ROWID;
CREATE TABLE minute (
  minute_utc INTEGER PRIMARY KEY,
  status TEXT NOT NULL CHECK (status IN ('measured', 'interpolated', 'missing')),
  global_wm2 REAL, diffuse_wm2 REAL, direct_normal_wm2 REAL, reflected_wm2 REAL, uvi REAL,
  e_b_wm2 REAL NOT NULL, e_d_wm2 REAL NOT NULL, e_r_wm2 REAL NOT NULL, e_g_wm2 REAL NOT NULL,
  flags INTEGER NOT NULL, sample_count INTEGER NOT NULL);
CREATE TABLE sun (
  minute_utc INTEGER PRIMARY KEY REFERENCES minute(minute_utc) ON DELETE CASCADE,
  zenith_deg REAL NOT NULL, azimuth_deg REAL NOT NULL, elevation_deg REAL NOT NULL);
CREATE TABLE daily_dose (
  profile TEXT NOT NULL, zone TEXT NOT NULL, local_day TEXT NOT NULL,
  direct_jm2 REAL NOT NULL, diffuse_jm2 REAL NOT NULL, reflected_jm2 REAL NOT NULL,
  total_jm2 REAL NOT NULL, max_total_jm2 REAL NOT NULL,
  PRIMARY KEY (profile, zone, local_day)) WITHOUT ROWID;
CREATE TABLE engine_state (
  profile TEXT PRIMARY KEY, local_day TEXT NOT NULL, last_minute_utc INTEGER NOT NULL, state BLOB NOT NULL);
CREATE TABLE alert (
  id INTEGER PRIMARY KEY, time_utc INTEGER NOT NULL, rule TEXT NOT NULL, profile TEXT NOT NULL,
  zone TEXT NOT NULL, local_day TEXT NOT NULL, kind TEXT NOT NULL, value REAL NOT NULL,
  threshold REAL NOT NULL, message TEXT NOT NULL, acknowledged INTEGER NOT NULL DEFAULT 0,
  UNIQUE (rule, profile, zone, local_day));
CREATE TABLE outbox (
  id INTEGER PRIMARY KEY, alert_id INTEGER NOT NULL REFERENCES alert(id),
  target TEXT NOT NULL, payload TEXT NOT NULL, idempotency_key TEXT NOT NULL UNIQUE,
  attempts INTEGER NOT NULL DEFAULT 0, next_attempt_utc_ms INTEGER NOT NULL,
  delivered_utc_ms INTEGER, last_error TEXT NOT NULL DEFAULT '');
CREATE INDEX outbox_due ON outbox (delivered_utc_ms, next_attempt_utc_ms);
)sql",
    // 2: daily doses, checkpoints and alerts follow the profile's own local day. Which zone a
    // row's local_day is in is now stored with it; rows of schema 1 (NULL here) were filed by
    // the station's day, and Store::label_legacy_days names that zone. Nothing is dropped.
    R"sql(
ALTER TABLE daily_dose ADD COLUMN timezone TEXT;
ALTER TABLE engine_state ADD COLUMN timezone TEXT;
ALTER TABLE alert ADD COLUMN timezone TEXT;
)sql",
    // 3: minutes loaded from station archives (`uvdose import --to-database`) say where they came
    // from; NULL is the station's own instruments.
    R"sql(
ALTER TABLE minute ADD COLUMN source TEXT;
)sql",
    // 4: rows taken out of the archive, never deleted silently: minutes a clock that ran ahead
    // stored (`uvdose quarantine-future`, or a live minute that reached their key). `row` is the
    // original row as JSON; `source_table` names where it came from.
    R"sql(
CREATE TABLE quarantine (
  id INTEGER PRIMARY KEY, quarantined_utc INTEGER NOT NULL, reason TEXT NOT NULL,
  source_table TEXT NOT NULL, minute_utc INTEGER, row TEXT NOT NULL);
)sql",
    // 5: a day's ambient beside its zone doses (horizontal global erythemal dose over the
    // profile's outdoor minutes, and over all minutes): the exposure ratio's denominator. Rows of
    // earlier schemas keep every value and have NULL here (their ratio is unknown, not zero).
    R"sql(
ALTER TABLE daily_dose ADD COLUMN ambient_outdoor_jm2 REAL;
ALTER TABLE daily_dose ADD COLUMN ambient_day_jm2 REAL;
)sql",
    // 6: a day's zone dose carries its uncertainty (the day budget's u at k = 1 and U95 at k = 2,
    // engine/dose/uncertainty.hpp), and an alert the U95 of its value. Rows of earlier schemas
    // keep every value and have NULL here: their uncertainty is unknown, not zero.
    R"sql(
ALTER TABLE daily_dose ADD COLUMN u_jm2 REAL;
ALTER TABLE daily_dose ADD COLUMN U95_jm2 REAL;
ALTER TABLE alert ADD COLUMN U95 REAL;
)sql",
};
static_assert(std::size(kMigrations) == kSchemaVersion);

MinuteRow read_minute(const Statement& s) {
  MinuteRow m;
  m.minute_utc_s = s.int64(0);
  const std::string status = s.text(1);
  const auto parsed = parse_minute_status(status);
  if (!parsed) throw SqliteError("minute " + std::to_string(m.minute_utc_s) + ": unknown status '" + status + "'", SQLITE_CORRUPT);
  m.status = *parsed;
  m.global_wm2 = s.optional_real(2);
  m.diffuse_wm2 = s.optional_real(3);
  m.direct_normal_wm2 = s.optional_real(4);
  m.reflected_wm2 = s.optional_real(5);
  m.uvi = s.optional_real(6);
  m.e_b_wm2 = s.real(7);
  m.e_d_wm2 = s.real(8);
  m.e_r_wm2 = s.real(9);
  m.e_g_wm2 = s.real(10);
  m.flags = static_cast<std::uint32_t>(s.int64(11));
  m.sample_count = static_cast<int>(s.int64(12));
  m.zenith_deg = s.is_null(13) ? 0 : s.real(13);
  m.azimuth_deg = s.is_null(14) ? 0 : s.real(14);
  m.elevation_deg = s.is_null(15) ? 0 : s.real(15);
  m.source = s.is_null(16) ? std::string() : s.text(16);
  return m;
}

DoseRow read_dose(const Statement& s) {
  return DoseRow{s.text(0), s.text(1), s.text(2), s.real(3), s.real(4), s.real(5), s.real(6), s.real(7),
                 s.is_null(8) ? std::string() : s.text(8), s.optional_real(9), s.optional_real(10),
                 s.optional_real(11), s.optional_real(12)};
}

constexpr const char* kMinuteColumns =
    "m.minute_utc, m.status, m.global_wm2, m.diffuse_wm2, m.direct_normal_wm2, m.reflected_wm2, m.uvi, "
    "m.e_b_wm2, m.e_d_wm2, m.e_r_wm2, m.e_g_wm2, m.flags, m.sample_count, s.zenith_deg, s.azimuth_deg, s.elevation_deg, m.source";

}  // namespace

std::string_view to_string(MinuteStatus status) {
  switch (status) {
    case MinuteStatus::measured: return "measured";
    case MinuteStatus::interpolated: return "interpolated";
    case MinuteStatus::missing: return "missing";
  }
  return "missing";
}

std::optional<MinuteStatus> parse_minute_status(std::string_view text) {
  for (auto st : {MinuteStatus::measured, MinuteStatus::interpolated, MinuteStatus::missing})
    if (to_string(st) == text) return st;
  return std::nullopt;
}

Result<Store> Store::open(const std::string& path, int busy_timeout_ms) {
  auto c = Connection::open(path, Connection::Mode::read_write_create, busy_timeout_ms);
  if (!c) return c.error();
  Store store(std::move(*c));
  // Found now, not at the first minute's write: a daemon that cannot store must not start.
  if (store.db_.read_only())
    return make_error("database " + path + ": opened read-only (file permissions, a read-only mount or an "
                      "immutable file); uvdosed must be able to write it");
  try {
    // Another application's file is refused before anything in it changes (WAL is a change).
    const int version = store.schema_version();
    std::vector<std::string> tables;
    auto list = store.db_.prepare("SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name");
    while (list.step()) tables.push_back(list.text(0));
    const bool ours = std::find(tables.begin(), tables.end(), "minute") != tables.end();
    if ((version == 0 && !tables.empty()) || (version > 0 && !ours)) {
      std::string names;
      for (std::size_t i = 0; i < tables.size() && i < 5; ++i) names += (i ? ", " : "") + tables[i];
      return make_error("database " + path + ": not a uvdose database (schema version " + std::to_string(version) +
                        ", tables " + names + "); left untouched");
    }
    if (version > kSchemaVersion)
      return make_error("database " + path + ": schema version " + std::to_string(version) +
                        " is newer than this uvdosed (" + std::to_string(kSchemaVersion) + ")");
    if (auto wal = store.db_.enable_wal(); !wal) return wal.error();
    {  // finished before migrate(): VACUUM INTO (its backup) refuses to run beside an open statement
      auto check = store.db_.prepare("PRAGMA quick_check");
      check.step();
      if (std::string verdict = check.text(0); verdict != "ok")
        return make_error("database " + path + ": quick_check failed: " + verdict);
    }
    store.migrate();
  } catch (const SqliteError& e) {
    return make_error("database " + path + ": " + e.what());
  }
  store.remember_file();
  return store;
}

namespace {
template <typename Identity>
std::optional<Identity> identity_of(const std::string& path) {
  struct stat st{};
  if (::stat(path.c_str(), &st) != 0) return std::nullopt;
  return Identity{static_cast<std::uint64_t>(st.st_dev), static_cast<std::uint64_t>(st.st_ino)};
}
}  // namespace

void Store::remember_file() {
  file_ = identity_of<FileIdentity>(db_.path());
  wal_ = identity_of<FileIdentity>(db_.path() + "-wal");
  shm_ = identity_of<FileIdentity>(db_.path() + "-shm");
}

Status Store::check_wal_files() {
  if (!file_) return Ok{};
  for (auto [suffix, known] : {std::pair{"-wal", &wal_}, std::pair{"-shm", &shm_}}) {
    const std::string name = db_.path() + suffix;
    const auto now = identity_of<FileIdentity>(name);
    if (!*known && now) {
      *known = now;  // not there at open (a connection that had not read yet): from now on
      continue;
    }
    if (!now)
      return make_error("database " + db_.path() + ": its " + suffix + " file was deleted while open: " +
                        (std::string(suffix) == "-wal"
                             ? "committed minutes live only in a file nobody can reach, and a crash would lose them"
                             : "another process would build a second index of the WAL beside ours"));
    if (now->device != (*known)->device || now->inode != (*known)->inode)
      return make_error("database " + db_.path() + ": its " + suffix + " file was replaced while open (inode " +
                        std::to_string((*known)->inode) + " -> " + std::to_string(now->inode) + ")");
  }
  return Ok{};
}

void Store::checkpoint_into_database_file() {
  auto s = db_.prepare("PRAGMA wal_checkpoint(TRUNCATE)");
  if (!s.step()) throw SqliteError("wal_checkpoint gave no result", SQLITE_ERROR);
  const std::int64_t busy = s.int64(0), frames = s.int64(1), copied = s.int64(2);
  if (busy != 0 || (frames >= 0 && copied != frames))
    throw SqliteError("wal_checkpoint: " + std::to_string(copied) + " of " + std::to_string(frames) +
                          " page(s) copied (readers or another writer held it)",
                      SQLITE_BUSY);
}

Status Store::reopen(int busy_timeout_ms) {
  const std::string path = db_.path();
  keep_wal_files_on_close();
  db_.close();
  auto fresh = open(path, busy_timeout_ms);
  if (!fresh) return fresh.error();
  *this = std::move(*fresh);
  return Ok{};
}

void Store::keep_wal_files_on_close() {
  if (!db_.handle()) return;
  int persist = 1;
  sqlite3_file_control(db_.handle(), "main", SQLITE_FCNTL_PERSIST_WAL, &persist);
}

Status Store::check_file() const {
  if (!file_) return Ok{};
  struct stat st{};
  const std::string& path = db_.path();
  if (::stat(path.c_str(), &st) != 0)
    return make_error("database " + path + " was deleted while open: writes would go to a file nobody can read");
  if (static_cast<std::uint64_t>(st.st_dev) != file_->device || static_cast<std::uint64_t>(st.st_ino) != file_->inode)
    return make_error("database " + path + " was replaced by another file while open (inode " + std::to_string(file_->inode) +
                      " -> " + std::to_string(st.st_ino) + ")");
  return Ok{};
}

Result<Store> Store::attach(const std::string& path, int busy_timeout_ms) {
  // Never creates: a deleted database must not come back empty from a reader's request.
  auto c = Connection::open(path, Connection::Mode::read_write, busy_timeout_ms);
  if (!c) return c.error();
  Store store(std::move(*c));
  try {
    if (int v = store.schema_version(); v != kSchemaVersion)
      return make_error("database " + path + ": schema version " + std::to_string(v) + ", expected " +
                        std::to_string(kSchemaVersion));
  } catch (const SqliteError& e) {
    return make_error("database " + path + ": " + e.what());
  }
  store.remember_file();
  return store;
}

Result<Store> Store::open_read_only(const std::string& path, int busy_timeout_ms) {
  auto c = Connection::open(path, Connection::Mode::read_only, busy_timeout_ms);
  if (!c) return c.error();
  return Store(std::move(*c));
}

int Store::schema_version() {
  auto s = db_.prepare("PRAGMA user_version");
  s.step();
  return static_cast<int>(s.int64(0));
}

std::int64_t Store::label_legacy_days(const std::string& station_timezone) {
  Transaction t(db_);
  std::int64_t n = 0;
  for (const char* table : {"daily_dose", "engine_state", "alert"}) {
    db_.prepare(std::string("UPDATE ") + table + " SET timezone = ? WHERE timezone IS NULL").bind(1, station_timezone).run();
    n += db_.changes();
  }
  t.commit();
  return n;
}

std::string Store::schema_backup_path(const std::string& database_path, int from_version) {
  const std::string stem = database_path + ".schema-" + std::to_string(from_version);
  if (!std::filesystem::exists(stem + ".bak")) return stem + ".bak";
  for (int n = 2;; ++n)
    if (auto p = stem + "." + std::to_string(n) + ".bak"; !std::filesystem::exists(p)) return p;
}

void Store::migrate() {
  const int from = schema_version();
  // An archive an older uvdosed wrote (0 is a file created just now: nothing to keep) is copied
  // whole before its first migration: a migration that goes wrong, or a downgrade, must find the
  // rows as they were. A backup that cannot be written stops the upgrade (SqliteError to open()).
  if (from > 0 && from < kSchemaVersion) {
    const std::string backup = schema_backup_path(db_.path(), from);
    try {
      backup_to(backup);
    } catch (const SqliteError& e) {
      throw SqliteError("schema " + std::to_string(from) + " left as it is: no backup at " + backup + ": " + e.what(),
                        e.code());
    }
    spdlog::info("database {}: schema {} backed up to {} before migrating to schema {}", db_.path(), from, backup,
                 kSchemaVersion);
  }
  for (int v = from; v < kSchemaVersion; ++v) {
    Transaction t(db_);
    db_.exec(kMigrations[v]);
    db_.exec("PRAGMA user_version = " + std::to_string(v + 1));
    t.commit();
  }
}

void Store::commit_minute(const MinuteCommit& c) {
  Transaction t(db_);
  commit_minute_rows(c);
  t.commit();
}

void Store::supersede_minute(const MinuteCommit& c, const std::string& reason, std::int64_t now_utc_s) {
  Transaction t(db_);
  quarantine_rows(c.minute.minute_utc_s, c.minute.minute_utc_s + 60, false, reason, now_utc_s);
  commit_minute_rows(c);
  t.commit();
}

void Store::commit_minute_rows(const MinuteCommit& c) {
  const MinuteRow& m = c.minute;
  // INSERT (not REPLACE): a minute already stored is a bug upstream, never a second count.
  db_.prepare(
         "INSERT INTO minute (minute_utc, status, global_wm2, diffuse_wm2, direct_normal_wm2, reflected_wm2, uvi, "
         "e_b_wm2, e_d_wm2, e_r_wm2, e_g_wm2, flags, sample_count) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?)")
      .bind(1, m.minute_utc_s).bind(2, to_string(m.status)).bind(3, m.global_wm2).bind(4, m.diffuse_wm2)
      .bind(5, m.direct_normal_wm2).bind(6, m.reflected_wm2).bind(7, m.uvi).bind(8, m.e_b_wm2)
      .bind(9, m.e_d_wm2).bind(10, m.e_r_wm2).bind(11, m.e_g_wm2).bind(12, static_cast<std::int64_t>(m.flags))
      .bind(13, m.sample_count).run();
  db_.prepare("INSERT INTO sun (minute_utc, zenith_deg, azimuth_deg, elevation_deg) VALUES (?,?,?,?)")
      .bind(1, m.minute_utc_s).bind(2, m.zenith_deg).bind(3, m.azimuth_deg).bind(4, m.elevation_deg).run();
  for (const auto& r : c.replaced) {
    // Only a minute stored as missing may change, and only once: the status guards it.
    db_.prepare(
           "UPDATE minute SET status = ?, global_wm2 = ?, diffuse_wm2 = ?, direct_normal_wm2 = ?, reflected_wm2 = ?, "
           "uvi = ?, e_b_wm2 = ?, e_d_wm2 = ?, e_r_wm2 = ?, e_g_wm2 = ?, flags = ? WHERE minute_utc = ? AND status = 'missing'")
        .bind(1, to_string(r.status)).bind(2, r.global_wm2).bind(3, r.diffuse_wm2).bind(4, r.direct_normal_wm2)
        .bind(5, r.reflected_wm2).bind(6, r.uvi).bind(7, r.e_b_wm2).bind(8, r.e_d_wm2).bind(9, r.e_r_wm2)
        .bind(10, r.e_g_wm2).bind(11, static_cast<std::int64_t>(r.flags)).bind(12, r.minute_utc_s).run();
  }
  if (!c.raw.empty()) {
    auto s = db_.prepare(
        "INSERT OR REPLACE INTO raw_sample (time_ms, instrument, channel, role, unit, value, status, detail, "
        "temperature_c) VALUES (?,?,?,?,?,?,?,?,?)");
    for (const auto& r : c.raw) {
      s.bind(1, r.time_ms).bind(2, r.instrument).bind(3, r.channel).bind(4, r.role).bind(5, r.unit)
          .bind(6, r.value).bind(7, r.status).bind(8, r.detail).bind(9, r.temperature_c).run();
    }
  }
  if (!c.doses.empty()) {
    auto s = db_.prepare(
        "INSERT INTO daily_dose (profile, zone, local_day, direct_jm2, diffuse_jm2, reflected_jm2, total_jm2, "
        "max_total_jm2, timezone, ambient_outdoor_jm2, ambient_day_jm2, u_jm2, U95_jm2) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?) "
        "ON CONFLICT (profile, zone, local_day) DO UPDATE SET "
        "direct_jm2 = excluded.direct_jm2, diffuse_jm2 = excluded.diffuse_jm2, "
        "reflected_jm2 = excluded.reflected_jm2, total_jm2 = excluded.total_jm2, "
        "max_total_jm2 = excluded.max_total_jm2, timezone = excluded.timezone, "
        "ambient_outdoor_jm2 = excluded.ambient_outdoor_jm2, ambient_day_jm2 = excluded.ambient_day_jm2, "
        "u_jm2 = excluded.u_jm2, U95_jm2 = excluded.U95_jm2");
    for (const auto& d : c.doses) {
      s.bind(1, d.profile).bind(2, d.zone).bind(3, d.local_day).bind(4, d.direct_jm2).bind(5, d.diffuse_jm2)
          .bind(6, d.reflected_jm2).bind(7, d.total_jm2).bind(8, d.max_total_jm2).bind(9, d.timezone)
          .bind(10, d.ambient_outdoor_jm2).bind(11, d.ambient_day_jm2).bind(12, d.u_jm2).bind(13, d.U95_jm2).run();
    }
  }
  if (!c.states.empty()) {
    auto s = db_.prepare(
        "INSERT INTO engine_state (profile, local_day, last_minute_utc, state, timezone) VALUES (?,?,?,?,?) "
        "ON CONFLICT (profile) DO UPDATE SET local_day = excluded.local_day, "
        "last_minute_utc = excluded.last_minute_utc, state = excluded.state, timezone = excluded.timezone");
    for (const auto& st : c.states) {
      s.bind(1, st.profile).bind(2, st.local_day).bind(3, st.last_minute_utc_s)
          .bind(4, std::span<const std::byte>(st.blob)).bind(5, st.timezone).run();
    }
  }
}

std::int64_t Store::import_minutes(const std::vector<MinuteRow>& rows) {
  Transaction t(db_);
  auto minute = db_.prepare(
      "INSERT INTO minute (minute_utc, status, global_wm2, diffuse_wm2, direct_normal_wm2, reflected_wm2, uvi, "
      "e_b_wm2, e_d_wm2, e_r_wm2, e_g_wm2, flags, sample_count, source) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?) "
      "ON CONFLICT (minute_utc) DO NOTHING");
  auto sun = db_.prepare("INSERT INTO sun (minute_utc, zenith_deg, azimuth_deg, elevation_deg) VALUES (?,?,?,?)");
  std::int64_t inserted = 0;
  for (const MinuteRow& m : rows) {
    minute.bind(1, m.minute_utc_s).bind(2, to_string(m.status)).bind(3, m.global_wm2).bind(4, m.diffuse_wm2)
        .bind(5, m.direct_normal_wm2).bind(6, m.reflected_wm2).bind(7, m.uvi).bind(8, m.e_b_wm2)
        .bind(9, m.e_d_wm2).bind(10, m.e_r_wm2).bind(11, m.e_g_wm2).bind(12, static_cast<std::int64_t>(m.flags))
        .bind(13, m.sample_count);
    if (m.source.empty())
      minute.bind(14, std::nullopt);
    else
      minute.bind(14, m.source);
    minute.run();
    if (db_.changes() == 0) continue;  // the minute is stored already: its sun too
    ++inserted;
    sun.bind(1, m.minute_utc_s).bind(2, m.zenith_deg).bind(3, m.azimuth_deg).bind(4, m.elevation_deg).run();
  }
  t.commit();
  return inserted;
}

std::optional<std::int64_t> Store::last_minute_utc_s() {
  auto s = db_.prepare("SELECT max(minute_utc) FROM minute");
  s.step();
  if (s.is_null(0)) return std::nullopt;
  return s.int64(0);
}

std::optional<std::int64_t> Store::last_minute_before(std::int64_t before_utc_s) {
  auto s = db_.prepare("SELECT max(minute_utc) FROM minute WHERE minute_utc < ?");
  s.bind(1, before_utc_s);
  s.step();
  if (s.is_null(0)) return std::nullopt;
  return s.int64(0);
}

MinuteSpan Store::minutes_from(std::int64_t from_utc_s) {
  auto s = db_.prepare("SELECT count(*), min(minute_utc), max(minute_utc) FROM minute WHERE minute_utc >= ?");
  s.bind(1, from_utc_s);
  MinuteSpan out;
  if (s.step() && s.int64(0) > 0) out = MinuteSpan{s.int64(0), s.int64(1), s.int64(2)};
  return out;
}

QuarantineCounts Store::quarantine_from(std::int64_t from_utc_s, const std::string& reason, std::int64_t now_utc_s) {
  Transaction t(db_);
  const QuarantineCounts n =
      quarantine_rows(from_utc_s, std::numeric_limits<std::int64_t>::max() / 1000, true, reason, now_utc_s);
  t.commit();
  return n;
}

std::int64_t Store::quarantined_rows() {
  auto s = db_.prepare("SELECT count(*) FROM quarantine");
  s.step();
  return s.int64(0);
}

// Copies, then deletes, inside the caller's transaction. ?1 now, ?2 reason, ?3 from, ?4 to.
QuarantineCounts Store::quarantine_rows(std::int64_t from_utc_s, std::int64_t to_utc_s, bool with_days_and_alerts,
                                        const std::string& reason, std::int64_t now_utc_s) {
  QuarantineCounts n;
  const auto move = [&](const std::string& copy, const std::string& remove, std::int64_t scale) {
    db_.prepare("INSERT INTO quarantine (quarantined_utc, reason, source_table, minute_utc, row) " + copy)
        .bind(1, now_utc_s).bind(2, reason).bind(3, from_utc_s * scale).bind(4, to_utc_s * scale).run();
    const std::int64_t copied = db_.changes();
    db_.prepare(remove).bind(1, from_utc_s * scale).bind(2, to_utc_s * scale).run();
    return copied;
  };
  n.minutes = move(
      "SELECT ?1, ?2, 'minute', m.minute_utc, json_object('minute_utc', m.minute_utc, 'status', m.status, "
      "'global_wm2', m.global_wm2, 'diffuse_wm2', m.diffuse_wm2, 'direct_normal_wm2', m.direct_normal_wm2, "
      "'reflected_wm2', m.reflected_wm2, 'uvi', m.uvi, 'e_b_wm2', m.e_b_wm2, 'e_d_wm2', m.e_d_wm2, 'e_r_wm2', m.e_r_wm2, "
      "'e_g_wm2', m.e_g_wm2, 'flags', m.flags, 'sample_count', m.sample_count, 'source', m.source, "
      "'zenith_deg', s.zenith_deg, 'azimuth_deg', s.azimuth_deg, 'elevation_deg', s.elevation_deg) "
      "FROM minute m LEFT JOIN sun s USING (minute_utc) WHERE m.minute_utc >= ?3 AND m.minute_utc < ?4",
      "DELETE FROM minute WHERE minute_utc >= ? AND minute_utc < ?", 1);  // its sun goes by ON DELETE CASCADE
  db_.prepare("DELETE FROM sun WHERE minute_utc >= ? AND minute_utc < ?").bind(1, from_utc_s).bind(2, to_utc_s).run();
  n.raw_samples = move(
      "SELECT ?1, ?2, 'raw_sample', time_ms / 1000 / 60 * 60, json_object('time_ms', time_ms, 'instrument', instrument, "
      "'channel', channel, 'role', role, 'unit', unit, 'value', value, 'status', status, 'detail', detail, "
      "'temperature_c', temperature_c) FROM raw_sample WHERE time_ms >= ?3 AND time_ms < ?4",
      "DELETE FROM raw_sample WHERE time_ms >= ? AND time_ms < ?", 1000);
  if (!with_days_and_alerts) return n;
  n.states = move(
      "SELECT ?1, ?2, 'engine_state', last_minute_utc, json_object('profile', profile, 'local_day', local_day, "
      "'last_minute_utc', last_minute_utc, 'timezone', timezone, 'state', hex(state)) FROM engine_state "
      "WHERE last_minute_utc >= ?3 AND last_minute_utc < ?4",
      "DELETE FROM engine_state WHERE last_minute_utc >= ? AND last_minute_utc < ?", 1);
  // Notifications of those alerts first: the outbox refers to the alert.
  n.notifications = move(
      "SELECT ?1, ?2, 'outbox', a.time_utc, json_object('id', o.id, 'alert_id', o.alert_id, 'target', o.target, "
      "'payload', o.payload, 'idempotency_key', o.idempotency_key, 'attempts', o.attempts, "
      "'next_attempt_utc_ms', o.next_attempt_utc_ms, 'delivered_utc_ms', o.delivered_utc_ms, 'last_error', o.last_error) "
      "FROM outbox o JOIN alert a ON a.id = o.alert_id WHERE a.time_utc >= ?3 AND a.time_utc < ?4",
      "DELETE FROM outbox WHERE alert_id IN (SELECT id FROM alert WHERE time_utc >= ? AND time_utc < ?)", 1);
  n.alerts = move(
      "SELECT ?1, ?2, 'alert', time_utc, json_object('id', id, 'time_utc', time_utc, 'rule', rule, 'profile', profile, "
      "'zone', zone, 'local_day', local_day, 'kind', kind, 'value', value, 'threshold', threshold, 'message', message, "
      "'acknowledged', acknowledged, 'timezone', timezone, 'U95', U95) FROM alert WHERE time_utc >= ?3 AND time_utc < ?4",
      "DELETE FROM alert WHERE time_utc >= ? AND time_utc < ?", 1);
  // A day's dose belongs to the future when the day starts (local midnight, in its own zone) at
  // or after `from`. A day already begun keeps its row: the loop rewrites it from the minutes
  // before the present at its next minute.
  struct Day {
    std::string profile, zone, local_day;
  };
  std::vector<Day> future_days;
  {
    auto days = db_.prepare("SELECT profile, zone, local_day, timezone FROM daily_dose WHERE timezone IS NOT NULL");
    while (days.step()) {
      const auto day = parse_iso_day(days.text(2));
      const auto zone = TimeZone::locate(days.text(3));
      if (!zone || !day) continue;  // an unknown zone or a bad day: not decided here
      const auto start = (*zone)->to_sys(date::local_seconds(day->time_since_epoch()), Choose::earliest);
      if (start.time_since_epoch().count() >= from_utc_s) future_days.push_back({days.text(0), days.text(1), days.text(2)});
    }
  }
  for (const Day& d : future_days) {
    db_.prepare(
           "INSERT INTO quarantine (quarantined_utc, reason, source_table, minute_utc, row) SELECT ?, ?, 'daily_dose', NULL, "
           "json_object('profile', profile, 'zone', zone, 'local_day', local_day, 'direct_jm2', direct_jm2, "
           "'diffuse_jm2', diffuse_jm2, 'reflected_jm2', reflected_jm2, 'total_jm2', total_jm2, "
           "'max_total_jm2', max_total_jm2, 'timezone', timezone, 'ambient_outdoor_jm2', ambient_outdoor_jm2, "
           "'ambient_day_jm2', ambient_day_jm2, 'u_jm2', u_jm2, 'U95_jm2', U95_jm2) FROM daily_dose WHERE profile = ? AND zone = ? AND local_day = ?")
        .bind(1, now_utc_s).bind(2, reason).bind(3, d.profile).bind(4, d.zone).bind(5, d.local_day).run();
    db_.prepare("DELETE FROM daily_dose WHERE profile = ? AND zone = ? AND local_day = ?")
        .bind(1, d.profile).bind(2, d.zone).bind(3, d.local_day).run();
    ++n.daily_doses;
  }
  return n;
}

bool Store::has_minute(std::int64_t minute_utc_s) {
  auto s = db_.prepare("SELECT 1 FROM minute WHERE minute_utc = ?");
  s.bind(1, minute_utc_s);
  return s.step();
}

std::vector<StateRow> Store::load_states() {
  std::vector<StateRow> out;
  auto s = db_.prepare("SELECT profile, local_day, last_minute_utc, state, timezone FROM engine_state ORDER BY profile");
  while (s.step()) out.push_back(StateRow{s.text(0), s.text(1), s.int64(2), s.blob(3), s.is_null(4) ? std::string() : s.text(4)});
  return out;
}

std::vector<MinuteRow> Store::minutes(std::int64_t from_utc_s, std::int64_t to_utc_s, int limit, int offset) {
  std::vector<MinuteRow> out;
  auto s = db_.prepare(std::string("SELECT ") + kMinuteColumns +
                       " FROM minute m LEFT JOIN sun s USING (minute_utc) WHERE m.minute_utc >= ? AND "
                       "m.minute_utc < ? ORDER BY m.minute_utc LIMIT ? OFFSET ?");
  s.bind(1, from_utc_s).bind(2, to_utc_s).bind(3, limit).bind(4, offset);
  while (s.step()) out.push_back(read_minute(s));
  return out;
}

std::int64_t Store::import_doses(const std::vector<DoseRow>& rows) {
  Transaction t(db_);
  auto s = db_.prepare(
      "INSERT INTO daily_dose (profile, zone, local_day, direct_jm2, diffuse_jm2, reflected_jm2, total_jm2, "
      "max_total_jm2, timezone, ambient_outdoor_jm2, ambient_day_jm2, u_jm2, U95_jm2) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?) "
      "ON CONFLICT (profile, zone, local_day) DO NOTHING");
  std::int64_t inserted = 0;
  for (const auto& d : rows) {
    s.bind(1, d.profile).bind(2, d.zone).bind(3, d.local_day).bind(4, d.direct_jm2).bind(5, d.diffuse_jm2)
        .bind(6, d.reflected_jm2).bind(7, d.total_jm2).bind(8, d.max_total_jm2).bind(9, d.timezone)
        .bind(10, d.ambient_outdoor_jm2).bind(11, d.ambient_day_jm2).bind(12, d.u_jm2).bind(13, d.U95_jm2).run();
    inserted += db_.changes();
  }
  t.commit();
  return inserted;
}

bool Store::has_doses(const std::string& profile, const std::string& local_day) {
  auto s = db_.prepare("SELECT 1 FROM daily_dose WHERE profile = ? AND local_day = ? LIMIT 1");
  s.bind(1, profile).bind(2, local_day);
  return s.step();
}

Store::MinuteSummary Store::summarise_minutes(std::int64_t from_utc_s, std::int64_t to_utc_s) {
  // The primary key's range: a day reads its 1,440 rows at most.
  auto s = db_.prepare(
      "SELECT count(*), coalesce(sum(status = 'measured'), 0), coalesce(sum(e_g_wm2), 0) * 60.0, "
      "max(CASE WHEN status = 'missing' THEN NULL ELSE coalesce(uvi, 40.0 * e_g_wm2) END), "
      "coalesce(sum(status != 'missing'), 0) "
      "FROM minute WHERE minute_utc >= ? AND minute_utc < ?");
  s.bind(1, from_utc_s).bind(2, to_utc_s);
  MinuteSummary out;
  if (s.step()) {
    out.minutes = s.int64(0);
    out.measured = s.int64(1);
    out.horizontal_dose_jm2 = s.real(2);
    if (!s.is_null(3)) out.peak_uvi = s.real(3);
    out.not_missing = s.int64(4);
  }
  return out;
}

std::vector<DoseRow> Store::doses(const std::string& local_day) { return doses_range(local_day, local_day); }

std::vector<DoseRow> Store::doses_range(const std::string& from_day, const std::string& to_day) {
  std::vector<DoseRow> out;
  auto s = db_.prepare(
      "SELECT profile, zone, local_day, direct_jm2, diffuse_jm2, reflected_jm2, total_jm2, max_total_jm2, timezone, "
      "ambient_outdoor_jm2, ambient_day_jm2, u_jm2, U95_jm2 FROM daily_dose WHERE local_day >= ? AND local_day <= ? ORDER BY local_day, profile, zone");
  s.bind(1, from_day).bind(2, to_day);
  while (s.step()) out.push_back(read_dose(s));
  return out;
}

std::optional<std::int64_t> Store::insert_alert(const AlertRow& a) {
  auto s = db_.prepare(
      "INSERT INTO alert (time_utc, rule, profile, zone, local_day, kind, value, threshold, message, timezone, U95) "
      "VALUES (?,?,?,?,?,?,?,?,?,?,?) ON CONFLICT (rule, profile, zone, local_day) DO NOTHING");
  s.bind(1, a.time_utc_s).bind(2, a.rule).bind(3, a.profile).bind(4, a.zone).bind(5, a.local_day)
      .bind(6, a.kind).bind(7, a.value).bind(8, a.threshold).bind(9, a.message).bind(10, a.timezone).bind(11, a.U95).run();
  if (db_.changes() == 0) return std::nullopt;
  return db_.last_insert_rowid();
}

bool Store::alert_exists(const std::string& rule, const std::string& profile, const std::string& zone,
                         const std::string& local_day) {
  auto s = db_.prepare("SELECT 1 FROM alert WHERE rule = ? AND profile = ? AND zone = ? AND local_day = ?");
  s.bind(1, rule).bind(2, profile).bind(3, zone).bind(4, local_day);
  return s.step();
}

namespace {

// An alert row of "SELECT id, time_utc, rule, profile, zone, local_day, kind, message, value,
// threshold, acknowledged, timezone, U95".
AlertRow read_alert(const Statement& s) {
  AlertRow a{s.int64(0), s.int64(1), s.text(2), s.text(3), s.text(4), s.text(5), s.text(6),
             s.text(7), s.real(8), s.real(9), s.int64(10) != 0, s.is_null(11) ? std::string() : s.text(11),
             s.optional_real(12) /* NULL: stored before schema 6 */, false};
  return a;
}

}  // namespace

std::vector<AlertRow> Store::alerts(int limit, bool only_unacknowledged) {
  std::vector<AlertRow> out;
  auto s = db_.prepare(std::string("SELECT id, time_utc, rule, profile, zone, local_day, kind, message, value, "
                                   "threshold, acknowledged, timezone, U95 FROM alert ") +
                       (only_unacknowledged ? "WHERE acknowledged = 0 " : "") + "ORDER BY id DESC LIMIT ?");
  s.bind(1, limit);
  while (s.step()) {
    out.push_back(read_alert(s));
  }
  return out;
}

std::vector<AlertRow> Store::open_alerts(const std::string& from_day, const std::vector<std::string>& sticky_rules,
                                         int limit) {
  std::vector<AlertRow> out;
  // The sticky rules go in as one JSON array (json_each): a statement of fixed text for any count.
  nlohmann::json rules = sticky_rules;
  auto s = db_.prepare(
      "SELECT id, time_utc, rule, profile, zone, local_day, kind, message, value, threshold, acknowledged, timezone, U95 "
      "FROM alert WHERE acknowledged = 0 AND (local_day >= ? OR rule IN (SELECT value FROM json_each(?))) "
      "ORDER BY id DESC LIMIT ?");
  s.bind(1, from_day).bind(2, rules.dump()).bind(3, limit);
  while (s.step()) {
    out.push_back(read_alert(s));
  }
  return out;
}

bool Store::acknowledge_alert(std::int64_t id) {
  db_.prepare("UPDATE alert SET acknowledged = 1 WHERE id = ?").bind(1, id).run();
  return db_.changes() > 0;
}

void Store::enqueue_notification(const OutboxRow& r) {
  db_.prepare(
         "INSERT INTO outbox (alert_id, target, payload, idempotency_key, next_attempt_utc_ms) VALUES (?,?,?,?,?) "
         "ON CONFLICT (idempotency_key) DO NOTHING")
      .bind(1, r.alert_id).bind(2, r.target).bind(3, r.payload).bind(4, r.idempotency_key)
      .bind(5, r.next_attempt_utc_ms).run();
}

std::vector<OutboxRow> Store::due_notifications(std::int64_t now_utc_ms, int limit) {
  std::vector<OutboxRow> out;
  auto s = db_.prepare(
      "SELECT id, alert_id, target, payload, idempotency_key, attempts, next_attempt_utc_ms, last_error FROM outbox "
      "WHERE delivered_utc_ms IS NULL AND next_attempt_utc_ms <= ? ORDER BY id LIMIT ?");
  s.bind(1, now_utc_ms).bind(2, limit);
  while (s.step()) {
    OutboxRow r;
    r.id = s.int64(0);
    r.alert_id = s.int64(1);
    r.target = s.text(2);
    r.payload = s.text(3);
    r.idempotency_key = s.text(4);
    r.attempts = static_cast<int>(s.int64(5));
    r.next_attempt_utc_ms = s.int64(6);
    r.last_error = s.text(7);
    out.push_back(std::move(r));
  }
  return out;
}

void Store::mark_delivered(std::int64_t id, std::int64_t now_utc_ms) {
  db_.prepare("UPDATE outbox SET delivered_utc_ms = ?, attempts = attempts + 1 WHERE id = ?")
      .bind(1, now_utc_ms).bind(2, id).run();
}

void Store::mark_failed(std::int64_t id, int attempts, std::int64_t next_attempt_utc_ms, const std::string& error) {
  db_.prepare("UPDATE outbox SET attempts = ?, next_attempt_utc_ms = ?, last_error = ? WHERE id = ?")
      .bind(1, attempts).bind(2, next_attempt_utc_ms).bind(3, error).bind(4, id).run();
}

std::int64_t Store::pending_notifications() {
  auto s = db_.prepare("SELECT count(*) FROM outbox WHERE delivered_utc_ms IS NULL");
  s.step();
  return s.int64(0);
}

void Store::apply_retention(const RetentionPolicy& p, std::int64_t now_utc_s) {
  Transaction t(db_);
  if (p.raw_days > 0)
    db_.prepare("DELETE FROM raw_sample WHERE time_ms < ?").bind(1, (now_utc_s - p.raw_days * std::int64_t{86400}) * 1000).run();
  if (p.minute_days > 0)
    db_.prepare("DELETE FROM minute WHERE minute_utc < ?").bind(1, now_utc_s - p.minute_days * std::int64_t{86400}).run();
  if (p.outbox_days > 0)
    db_.prepare("DELETE FROM outbox WHERE delivered_utc_ms IS NOT NULL AND delivered_utc_ms < ?")
        .bind(1, (now_utc_s - p.outbox_days * std::int64_t{86400}) * 1000).run();
  t.commit();
}

void Store::backup_to(const std::string& path) {
  if (std::filesystem::exists(path)) throw SqliteError("backup target " + path + " already exists", SQLITE_CANTOPEN);
  // Written under a temporary name beside the target, then renamed: a full disk once left a 0-byte
  // target behind, and the retry failed "already exists".
  const std::string partial = path + ".partial";
  std::error_code ec;
  std::filesystem::remove(partial, ec);  // a previous attempt's, never a backup
  try {
    db_.prepare("VACUUM INTO ?").bind(1, partial).run();
  } catch (...) {
    std::filesystem::remove(partial, ec);
    throw;
  }
  // VACUUM INTO writes its target without syncing it: flushed here, so that a rotation never
  // deletes an older copy while the new one is still in the page cache.
  if (auto s = fsync_path(partial); !s) {
    std::filesystem::remove(partial, ec);
    throw SqliteError("backup: " + s.message(), SQLITE_IOERR);
  }
  if (std::filesystem::exists(path)) {  // taken while we wrote: keep what is there
    std::filesystem::remove(partial, ec);
    throw SqliteError("backup target " + path + " already exists", SQLITE_CANTOPEN);
  }
  if (auto s = rename_durably(partial, path); !s) {
    std::filesystem::remove(partial, ec);
    throw SqliteError("backup: " + s.message(), SQLITE_CANTOPEN);
  }
}

}  // namespace uvdose::store
