// The immutable picture of the station after a minute, published by the loop (one writer) and
// read by the HTTP server and metrics (many readers) through an atomic shared_ptr swap.
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "daemon/loop/instrument_poller.hpp"
#include "engine/dose/ambient_dose.hpp"
#include "engine/pipeline/minute_budget.hpp"
#include "engine/sky/sky_model.hpp"
#include "store/store.hpp"
#include "engine/geometry/mesh.hpp"
#include "engine/profile/profile.hpp"

namespace uvdose::daemon {

struct ZoneSnapshot {
  std::string zone;
  double direct_jm2 = 0, diffuse_jm2 = 0, reflected_jm2 = 0, total_jm2 = 0, max_total_jm2 = 0;
  double sed = 0, percent_med = 0;
  double rate_jm2_per_min = 0;  // mean increment over the last minutes (for time to threshold)
  struct Threshold {
    std::string rule;
    double threshold_jm2 = 0;
    std::optional<double> minutes_to_threshold;  // empty: reached, or not at the current rate
    bool reached = false;
  };
  std::vector<Threshold> thresholds;
  std::optional<double> exposure_ratio;  // total_jm2 / the profile's ambient outdoor dose; empty without one
  double U95_jm2 = 0;  // expanded uncertainty (k = 2) of total_jm2: the day's budget (engine/dose/uncertainty.hpp)
};

struct ProfileSnapshot {
  std::string name, description;
  std::string local_day, timezone;  // the profile's own local day (YYYY-MM-DD) and its IANA zone
  int skin_type = 2;
  double med_jm2 = 250;
  bool outdoors = false;  // a period is in force this minute
  // The day's ambient: horizontal global erythemal dose over the minutes the profile was outdoors
  // (what the zones' exposure ratios divide by) and over all of the day's minutes so far.
  double ambient_outdoor_jm2 = 0, ambient_day_jm2 = 0;
  std::string period;
  std::vector<ZoneSnapshot> zones;
  std::shared_ptr<const std::vector<double>> vertex_total_jm2;  // for the mannequin map
  std::shared_ptr<const geometry::Mesh> mesh;                    // the body of those vertices
  // The same topology in the posture of this minute (the period's main posture; the reference
  // posture indoors): what the 3D viewer shows.
  std::shared_ptr<const geometry::Mesh> posed_mesh;
  std::string posture;           // the period whose posture posed_mesh is, or "reference"
  // Per period of `definition`, the body in its main posture (the viewer's body at a stored minute).
  std::vector<std::shared_ptr<const geometry::Mesh>> period_meshes;
  double map_scale_max_jm2 = 1;  // top of this profile's colour scale: its hottest vertex, at least one MED
  // The two views map.png shows `mesh` from (its posture file's `views`, geometry::MapViews; front
  // and back for upright bodies).
  std::array<std::string, 2> map_views{"front", "back"};
  // The profile as the loop runs it (one object per configuration: a reload makes a new one), so
  // a reader can replay a stored day through the same profile (DayReplay).
  std::shared_ptr<const profile::Profile> definition;
};

struct Snapshot {
  std::string station_name;
  double latitude_deg = 0, longitude_deg = 0, elevation_m = 0;
  std::string timezone;
  std::string station_day;  // the station's local day (YYYY-MM-DD) of `minute`
  bool clock_virtual = false;  // the daemon runs on a simulated clock (a demo or a test)
  double clock_speed = 1.0;    // virtual seconds per real second
  // Rules whose alerts stay active until acknowledged (config::AlertLifetime::acknowledged).
  std::vector<std::string> sticky_alert_rules;
  double direct_table_step_deg = 0;  // the loop's ([engine]): a replay uses the same, to agree to the bit
  sky::SkyModel sky_model = sky::SkyModel::isotropic;  // the loop's ([sky] model): likewise for a replay
  pipeline::BudgetInputs budget_inputs;  // the loop's uncertainty inputs: a replay's U95 is the loop's
  std::chrono::system_clock::time_point started_at;
  // The minute the loop processes next (unix s): before the first minute, the station's "now"
  // (a virtual clock's too), so that the days and ranges readers default to are the station's.
  std::int64_t next_minute_utc_s = 0;
  // Empty until the first minute is processed: the snapshot published at start holds the
  // configuration only (station, clock, the profiles' definitions, no doses); readers answer
  // 503 where they need a minute's data (daemon/http/route_table.hpp).
  std::optional<store::MinuteRow> minute;  // the last minute processed
  std::vector<InstrumentHealth> instruments;
  std::vector<ProfileSnapshot> profiles;
  std::vector<store::AlertRow> active_alerts;
  std::uint64_t minutes_processed = 0, minutes_missing = 0, alerts_total = 0;
  std::uint64_t minutes_closure_failed = 0;  // flagged closure since start (engine/sky/closure.hpp)
  std::uint64_t minutes_direct_capped = 0;   // flagged direct_capped since start (engine/sky/clear_sky.hpp)
  std::uint64_t pending_commits = 0;  // minutes held in memory: neither the database nor a journal took them
  std::uint64_t journal_minutes = 0;  // minutes kept in journal files, not yet in the database
  std::vector<std::string> journal_files;
  std::uint64_t minutes_dropped = 0;  // lost past the memory bound since start (each one logged)
  std::string database_error;         // the last write failure or a lost file, empty when healthy
  std::string journal_error;          // the last journal append failure
  // Stored minutes ahead of the clock (a clock that ran ahead, a simulated run into the future):
  // how many, their span (unix s), and how many the live minute took the key of since start.
  std::uint64_t ahead_of_clock_minutes = 0;
  std::int64_t ahead_of_clock_first_utc_s = 0, ahead_of_clock_last_utc_s = 0;
  std::uint64_t minutes_superseded = 0;
  // Cumulative histogram of loop iteration durations since start (Prometheus buckets).
  static constexpr std::array<double, 11> kLoopBucketsS = {0.001, 0.0025, 0.005, 0.01, 0.025, 0.05,
                                                           0.1,   0.25,   0.5,   1.0,  2.5};
  std::array<std::uint64_t, kLoopBucketsS.size()> loop_duration_bucket_counts{};
  std::uint64_t loop_duration_count = 0;
  double loop_duration_sum_s = 0;
};

// The loop publishes, HTTP threads read: C++20's atomic shared_ptr (the free atomic_load and
// atomic_store on a shared_ptr are deprecated in C++20).
class SnapshotBox {
 public:
  std::shared_ptr<const Snapshot> load() const { return current_.load(std::memory_order_acquire); }
  void publish(std::shared_ptr<const Snapshot> s) { current_.store(std::move(s), std::memory_order_release); }

 private:
  std::atomic<std::shared_ptr<const Snapshot>> current_{std::make_shared<const Snapshot>()};
};

}  // namespace uvdose::daemon
