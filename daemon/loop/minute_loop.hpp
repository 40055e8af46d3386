// The minute loop of uvdosed (DESIGN.md section 1): for each UTC minute, the instruments' samples
// and their mean, then the minute pipeline (engine/pipeline: sun, components, every profile's
// dose), one SQLite transaction, a new snapshot for readers, then alerts. One thread owns it and
// every database write. Recovery (gaps, replay, backfill) is in recovery.cpp, the snapshot in snapshot.cpp,
// the minute's write (rows ahead of the clock) in storage.cpp, the minutes the database has not
// taken yet (journal, spill, a lost database file, -wal or -shm) in storage_backlog.{hpp,cpp}, the
// checks of a journal record in journal_checks.cpp, the [reports] files in report_schedule.cpp.
#pragma once

#include <deque>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "common/time_zone.hpp"
#include "daemon/alerts/alert_rules.hpp"
#include "daemon/alerts/outbox_worker.hpp"
#include "station/daemon_config.hpp"
#include "daemon/loop/clock_wait.hpp"
#include "daemon/loop/instrument_poller.hpp"
#include "daemon/loop/journal_checks.hpp"
#include "daemon/loop/report_schedule.hpp"
#include "store/minute_row.hpp"
#include "daemon/loop/snapshot.hpp"
#include "daemon/loop/storage_backlog.hpp"
#include "store/minute_journal.hpp"
#include "store/store.hpp"
#include "engine/dose/accumulator.hpp"
#include "engine/dose/ambient_dose.hpp"
#include "engine/exposure/profile_exposure.hpp"
#include "engine/pipeline/minute_budget.hpp"
#include "engine/pipeline/minute_pipeline.hpp"
#include "engine/pipeline/table_warmer.hpp"

namespace uvdose::daemon {

class MinuteLoop {
 public:
  MinuteLoop(config::DaemonConfig config, drivers::Clock& clock, store::Store& store,
             exposure::BodyProvider body_provider, SnapshotBox& snapshots, alerts::OutboxWorker* outbox);
  ~MinuteLoop();

  // Starts instruments, builds the profiles' bodies, restores today's accumulated doses (and
  // replays stored minutes newer than a checkpoint). Errors name what failed.
  Status initialize();
  // The first minute this loop will process (after what the database already holds).
  UtcMillis resume_minute() const { return next_minute_; }
  // Starts the instrument pollers (run() does it when not done yet).
  Status start_polling();
  // Processes minutes until `stop` is requested; finishes the minute in flight first.
  void run(StopSignal& stop);
  // Waits (bounded in real time) until every poller finished its slots of the next minute.
  void wait_for_samples(std::chrono::steady_clock::duration limit);
  // Processes the minute starting at resume_minute() with the samples that arrived, then moves on.
  void process_next_minute();
  std::shared_ptr<const Snapshot> snapshot() const { return snapshots_.load(); }
  // The background filler of the profiles' direct-beam tables ([engine] warm_direct_tables;
  // engine/pipeline/table_warmer.hpp), or null. Restarted by initialize() and each reload.
  pipeline::TableWarmer* table_warmer() { return table_warmer_.get(); }
  // Adopts a new configuration at the next minute boundary; doses are kept.
  void request_reload(config::DaemonConfig config);
  // At shutdown: writes what memory still holds to the database or a journal. An error names the
  // minutes that could not be kept (then uvdosed exits non-zero).
  Status finish_storage();

  // Called after each healthy iteration (sd_notify WATCHDOG=1 and STATUS=...).
  std::function<void(const Snapshot&)> on_iteration;
  // Called for each alert fired, after it is stored.
  std::function<void(const store::AlertRow&)> on_alert;

 private:
  struct ProfileRuntime {
    config::ProfileRef ref;
    std::shared_ptr<const profile::Profile> definition;  // ref.profile, shared with snapshot readers
    std::unique_ptr<exposure::ProfileExposure> exposure;
    std::unique_ptr<dose::DoseAccumulator> accumulator;
    pipeline::ProfileLane lane;                  // points at exposure and accumulator; holds the local day
    dose::AmbientDose ambient;                   // of lane.day: what the zones' exposure ratios divide by
    std::shared_ptr<const geometry::Mesh> mesh;  // the body doses are laid out on (for maps)
    std::array<std::string, 2> map_views{"front", "back"};  // the views that show `mesh`'s posture
    // Per period, the body in its main posture (same topology as `mesh`): the 3D viewer's body.
    std::vector<std::shared_ptr<const geometry::Mesh>> period_meshes;
    std::uint64_t saved_additions = ~0ull;
    std::int64_t saved_minute_utc_s = std::numeric_limits<std::int64_t>::min() / 2;  // last checkpoint's minute
    std::map<std::string, std::deque<double>> recent_increment_jm2;  // per zone, last minutes
    std::map<std::string, double> last_total_jm2;
    // Today's uncertainty budget over the same minutes as `accumulator` (a restart, or a reload
    // that changes its inputs, rebuilds it from today's stored minutes: what DayReplay sums too)
    // and each zone's U95 of last_total_jm2, for alerts `on = "upper"` and the daily rows.
    pipeline::BudgetInputs budget_inputs;
    std::unique_ptr<dose::DayBudget> budget;
    std::map<std::string, double> last_U95_jm2;
    exposure::MinuteOutcome last_outcome;
    std::string local_day() const { return lane.day ? pipeline::day_text(*lane.day) : std::string(); }
  };

  Status start_instruments();
  Status build_profiles(std::map<std::string, std::unique_ptr<dose::DoseAccumulator>>& keep);
  void apply_pending_reload();
  // A new TableWarmer over profiles_ from next_minute_ (none when the configuration says so).
  void start_table_warmer();
  void process_minute(UtcMillis minute);
  // The pipeline's sun and components of a minute, written into its row (status, UVI, flags).
  pipeline::PreparedMinute complete_row(store::MinuteRow& row, bool has_samples) const;
  void fill_gap_before(const store::MinuteRow& current, store::MinuteCommit& commit);
  void add_to_profiles(const store::MinuteRow& row, const pipeline::PreparedMinute& minute, store::MinuteCommit& commit);
  // One minute into the database (pending or from a journal). A minute whose key a row from the
  // future holds (stored by a clock that ran ahead) takes it: that row goes to the quarantine table.
  void write_minute(const store::MinuteCommit& commit);
  // Counts the stored minutes at or after `from_utc_s` (ahead of the clock); logs when that changes.
  void refresh_ahead_of_clock(std::int64_t from_utc_s);
  // The rules a journal record meets before import (journal_checks.hpp): this clock, these profiles.
  JournalRecordRules journal_rules() const;
  void publish_snapshot(const store::MinuteRow& row, double loop_s);
  void evaluate_alerts(const store::MinuteRow& row);
  void restore_states();
  // Today's budget of `rt` from its stored minutes since `day_start_utc_s` (recovery, a reload).
  void rebuild_day_budget(ProfileRuntime& rt, std::int64_t day_start_utc_s);
  void replay_stored_minutes();
  void backfill_missing(UtcMillis until);
  std::string station_day_of(UtcMillis minute) const;
  void publish_start_snapshot();  // snapshot.cpp: the configuration, before the first minute

  config::DaemonConfig config_;
  drivers::Clock& clock_;
  store::Store& store_;
  StorageBacklog backlog_;  // minutes the database has not taken yet; writes through write_minute()
  exposure::BodyProvider body_provider_;
  SnapshotBox& snapshots_;
  alerts::OutboxWorker* outbox_;
  const TimeZone* station_zone_ = nullptr;
  pipeline::MinutePipeline pipeline_;
  alerts::AlertRules alerts_;
  ReportSchedule reports_;  // [reports]: files for publishing after each local midnight

  std::vector<std::unique_ptr<InstrumentPoller>> pollers_;
  bool polling_ = false;
  std::vector<ProfileRuntime> profiles_;
  UtcMillis next_minute_{};
  // Minutes stored ahead of the clock (a clock that ran ahead, a simulated run into the future):
  // reported every minute, never in the way of the present one.
  store::MinuteSpan ahead_of_clock_;
  std::uint64_t minutes_superseded_ = 0;  // rows from the future the live minute took the key of
  bool virtual_clock_ = false;            // drivers::SimulatedClock: resumes after what is stored
  std::int64_t present_at_start_utc_s_ = 0;
  // The newest minute this loop wrote (or found stored before the present at start): a key held
  // above it, from the present at start on, is a row from the future, not one written twice.
  std::int64_t stored_through_utc_s_ = std::numeric_limits<std::int64_t>::min();
  std::uint64_t minutes_processed_ = 0, minutes_missing_ = 0;
  // Minutes flagged closure (G != D + B cos z) and direct_capped (B above its clear-sky bound).
  std::uint64_t minutes_closure_failed_ = 0, minutes_direct_capped_ = 0;
  std::array<std::uint64_t, Snapshot::kLoopBucketsS.size()> loop_buckets_{};
  std::uint64_t loop_count_ = 0;
  double loop_sum_s_ = 0;
  std::chrono::system_clock::time_point started_at_ = std::chrono::system_clock::now();

  std::mutex reload_mutex_;
  std::unique_ptr<config::DaemonConfig> pending_reload_;
  // Fills profiles_' tables: after profiles_, so that it stops before they go (and build_profiles
  // stops it before it replaces them).
  std::unique_ptr<pipeline::TableWarmer> table_warmer_;
};

}  // namespace uvdose::daemon
