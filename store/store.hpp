// The station archive in SQLite: schema and migrations, the one transaction per minute, engine
// state checkpoints, daily doses, alerts and the notification outbox (DESIGN.md section 6).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "store/sqlite.hpp"
#include "common/result.hpp"

namespace uvdose::store {

inline constexpr int kSchemaVersion = 6;

// What a stored minute is: measured by the instruments, filled in by interpolation across a
// short gap, or missing (no dose added). Stored as its to_string text.
enum class MinuteStatus { measured, interpolated, missing };
std::string_view to_string(MinuteStatus status);
std::optional<MinuteStatus> parse_minute_status(std::string_view text);

struct MinuteRow {
  std::int64_t minute_utc_s = 0;  // start of the UTC minute: the key of everything
  MinuteStatus status = MinuteStatus::missing;
  std::optional<double> global_wm2, diffuse_wm2, direct_normal_wm2, reflected_wm2;  // calibrated
  std::optional<double> uvi;
  double e_b_wm2 = 0, e_d_wm2 = 0, e_r_wm2 = 0, e_g_wm2 = 0;  // components used for the dose
  std::uint32_t flags = 0;                        // sky::ComponentFlag bits and loop flags
  int sample_count = 0;
  double zenith_deg = 0, azimuth_deg = 0, elevation_deg = 0;
  // Where the minute came from: empty for the station's own instruments (uvdosed), else the
  // archive `uvdose import` loaded it from, e.g. "woudc:toronto/20050601.csv" (schema 3 on).
  std::string source;
};

struct RawSampleRow {
  std::int64_t time_ms = 0;
  std::string instrument, channel, role, unit, status, detail;
  std::optional<double> value, temperature_c;
};

// A profile's dose of one local day. local_day is YYYY-MM-DD in `timezone`: the profile's own
// zone (schema 2 on); rows written under schema 1 were filed by the station's day and say so.
struct DoseRow {
  std::string profile, zone, local_day;
  double direct_jm2 = 0, diffuse_jm2 = 0, reflected_jm2 = 0, total_jm2 = 0, max_total_jm2 = 0;
  std::string timezone;
  // The day's ambient so far (horizontal global over the profile's outdoor minutes, and over all
  // minutes; schema 5 on): empty in rows stored before it, which no migration can recompute.
  std::optional<double> ambient_outdoor_jm2, ambient_day_jm2;
  // The day budget's uncertainty of total_jm2 (k = 1 and k = 2, engine/dose/uncertainty.hpp;
  // schema 6 on): empty in rows stored before it, unknown rather than zero.
  std::optional<double> u_jm2, U95_jm2;
};

// A profile's engine checkpoint: the daily accumulator of `local_day` (in `timezone`).
struct StateRow {
  std::string profile, local_day;
  std::int64_t last_minute_utc_s = 0;
  std::vector<std::byte> blob;
  std::string timezone;
};

// Everything one minute writes, in one transaction.
struct MinuteCommit {
  MinuteRow minute;
  std::vector<MinuteRow> replaced;  // earlier "missing" minutes now interpolated
  std::vector<RawSampleRow> raw;
  std::vector<DoseRow> doses;
  std::vector<StateRow> states;
};

struct AlertRow {
  std::int64_t id = 0;
  std::int64_t time_utc_s = 0;
  std::string rule, profile, zone, local_day, kind, message;
  double value = 0, threshold = 0;
  bool acknowledged = false;
  std::string timezone;  // of local_day: the profile's zone (dose), the station's (uvi)
  // The value's expanded uncertainty (k = 2, in the value's unit): stored (schema 6 on; empty in
  // alerts stored before it: unknown, not zero). The rule's `on` is carried in the notification
  // payload and the active list of the process that fired it, not stored.
  std::optional<double> U95;
  bool on_upper = false;
};

struct OutboxRow {
  std::int64_t id = 0, alert_id = 0;
  std::string target, payload, idempotency_key;
  int attempts = 0;
  std::int64_t next_attempt_utc_ms = 0;
  std::optional<std::int64_t> delivered_utc_ms;
  std::string last_error;
};

// Rows moved out of the archive into its quarantine table (schema 4), each with the reason: what
// an operator takes out (`uvdose quarantine-future`) and stored minutes the live clock reached.
struct QuarantineCounts {
  std::int64_t minutes = 0, raw_samples = 0, daily_doses = 0, states = 0, alerts = 0, notifications = 0;
  std::int64_t total() const { return minutes + raw_samples + daily_doses + states + alerts + notifications; }
};

// Stored minutes from a given time on: how many, and the first and last of them.
struct MinuteSpan {
  std::int64_t minutes = 0, first_utc_s = 0, last_utc_s = 0;
};

struct RetentionPolicy {
  int raw_days = 30;     // raw samples
  int minute_days = 0;   // minute records and sun; 0 keeps them forever
  int outbox_days = 30;  // delivered notifications
};

class Store {
 public:
  // Opens (creating if needed) and migrates forward to kSchemaVersion; runs quick_check. A
  // database of an older schema is first copied by VACUUM INTO to schema_backup_path(path, its
  // version), which is never overwritten; a copy that cannot be written refuses the open.
  static Result<Store> open(const std::string& path, int busy_timeout_ms = 5000);
  // A second writer's connection to a database the daemon already opened and migrated
  // (the outbox thread): no quick_check, and the schema must be current.
  static Result<Store> attach(const std::string& path, int busy_timeout_ms = 5000);
  // A reader's connection (HTTP): no migrations, no writes.
  static Result<Store> open_read_only(const std::string& path, int busy_timeout_ms = 5000);

  int schema_version();
  // Where the copy before a migration from `from_version` goes: "<database>.schema-<v>.bak", or
  // "<database>.schema-<v>.<n>.bak" with the first free n when an earlier upgrade left one.
  static std::string schema_backup_path(const std::string& database_path, int from_version);
  // Rows stored before schema 2 carry no zone for their local_day: they were filed by the
  // station's day. Labels them so (idempotent; the daemon calls it at start). Returns rows labelled.
  std::int64_t label_legacy_days(const std::string& station_timezone);
  void commit_minute(const MinuteCommit& commit);  // throws SqliteError
  // Archive minutes (`uvdose import --to-database`), with their sun, in one transaction. A
  // minute already stored (the daemon's own or an earlier import's) is left as it is. Returns
  // how many were inserted. Throws SqliteError.
  std::int64_t import_minutes(const std::vector<MinuteRow>& rows);
  std::optional<std::int64_t> last_minute_utc_s();
  // The last stored minute before `before_utc_s` (the clock's present): where a restart resumes,
  // whatever a clock that ran ahead stored after it.
  std::optional<std::int64_t> last_minute_before(std::int64_t before_utc_s);
  // The stored minutes at or after `from_utc_s` (with the present minute: those ahead of the clock).
  MinuteSpan minutes_from(std::int64_t from_utc_s);
  // Moves everything stored for times at or after `from_utc_s` into the quarantine table, in one
  // transaction: minutes with their sun, raw samples, checkpoints of those minutes, alerts (and
  // their notifications), and daily doses of local days that start at or after it. Nothing is
  // deleted that is not first copied there (as JSON, with the reason and `now_utc_s`).
  QuarantineCounts quarantine_from(std::int64_t from_utc_s, const std::string& reason, std::int64_t now_utc_s);
  // Like commit_minute, for a minute whose key a row from the future holds (a clock that ran
  // ahead stored it): that row and its raw samples go to the quarantine table with `reason`, and
  // the live minute takes the key, in one transaction.
  void supersede_minute(const MinuteCommit& commit, const std::string& reason, std::int64_t now_utc_s);
  std::int64_t quarantined_rows();
  bool has_minute(std::int64_t minute_utc_s);
  std::vector<StateRow> load_states();
  std::vector<MinuteRow> minutes(std::int64_t from_utc_s, std::int64_t to_utc_s, int limit = 100000,
                                 int offset = 0);
  // The minutes of [from, to) in three numbers, for a day's line of the history: how many are
  // stored (and how many of them measured), the horizontal dose (the sum of E_g times 60 s, J/m2)
  // and the highest UV index (the instrument's, or 40 x E_g for archive minutes that carry none;
  // empty: no minute with a value).
  struct MinuteSummary {
    std::int64_t minutes = 0, measured = 0;
    std::int64_t not_missing = 0;  // measured or interpolated: the minutes a dose replay adds
    double horizontal_dose_jm2 = 0;
    std::optional<double> peak_uvi;
  };
  MinuteSummary summarise_minutes(std::int64_t from_utc_s, std::int64_t to_utc_s);
  // Daily doses computed after the fact (`uvdose import --doses`), in one transaction: a row
  // already stored (the daemon's own) is left as it is. Returns how many were inserted.
  std::int64_t import_doses(const std::vector<DoseRow>& rows);
  bool has_doses(const std::string& profile, const std::string& local_day);
  std::vector<DoseRow> doses(const std::string& local_day);
  std::vector<DoseRow> doses_range(const std::string& from_day, const std::string& to_day);

  // Alerts: insert returns nullopt when the rule already fired for that profile, zone and day.
  std::optional<std::int64_t> insert_alert(const AlertRow& alert);
  bool alert_exists(const std::string& rule, const std::string& profile, const std::string& zone,
                    const std::string& local_day);
  std::vector<AlertRow> alerts(int limit = 100, bool only_unacknowledged = false);
  // Unacknowledged alerts of local days from `from_day` on, and those of `sticky_rules` (kept until
  // acknowledged) whatever their day; newest first, at most `limit`.
  std::vector<AlertRow> open_alerts(const std::string& from_day, const std::vector<std::string>& sticky_rules, int limit);
  bool acknowledge_alert(std::int64_t id);

  void enqueue_notification(const OutboxRow& row);
  std::vector<OutboxRow> due_notifications(std::int64_t now_utc_ms, int limit = 50);
  void mark_delivered(std::int64_t id, std::int64_t now_utc_ms);
  void mark_failed(std::int64_t id, int attempts, std::int64_t next_attempt_utc_ms, const std::string& error);
  std::int64_t pending_notifications();

  // The file opened is still at its path (the loop checks it every minute): an error names a
  // deleted or replaced database, whose writes would be lost.
  Status check_file() const;
  // The -wal and -shm files this connection works with are still at their paths: when one was
  // deleted (or replaced), committed minutes live only in a file nobody can reach, and a crash
  // loses them. The first call after open remembers them.
  Status check_wal_files();
  // Copies every committed page of the WAL into the database file through this connection (which
  // still reads a deleted WAL): afterwards the database file alone holds everything. Throws
  // SqliteError when the checkpoint could not complete.
  void checkpoint_into_database_file();
  const std::string& path() const { return db_.path(); }
  bool is_open() const { return db_.handle() != nullptr; }
  // Before letting go of a connection whose file was deleted or replaced: SQLite deletes the
  // -wal and -shm files *by name* when a WAL connection closes, which would be the new file's.
  void keep_wal_files_on_close();
  // Closes this connection (keeping the -wal and -shm names) before opening the path again as
  // Store::open does: the process then works with the files at the path. On failure the store
  // stays closed and every query throws SqliteError (SQLITE_CANTOPEN) until a reopen succeeds.
  Status reopen(int busy_timeout_ms);

  void apply_retention(const RetentionPolicy& policy, std::int64_t now_utc_s);
  void backup_to(const std::string& path);  // VACUUM INTO

  Connection& connection() { return db_; }

 private:
  struct FileIdentity {
    std::uint64_t device = 0, inode = 0;
  };
  explicit Store(Connection db) : db_(std::move(db)) {}
  void migrate();
  void remember_file();
  void commit_minute_rows(const MinuteCommit& commit);  // inside the caller's transaction
  QuarantineCounts quarantine_rows(std::int64_t from_utc_s, std::int64_t to_utc_s, bool with_days_and_alerts,
                                   const std::string& reason, std::int64_t now_utc_s);
  Connection db_;
  std::optional<FileIdentity> file_;  // of the file Store::open opened
  std::optional<FileIdentity> wal_, shm_;  // of its -wal and -shm files, from the first check on
};

}  // namespace uvdose::store
