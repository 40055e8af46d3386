// DayReplay: a profile's dose at any stored minute of one of its local days, recomputed from the
// archive. The day's stored minutes go through the minute pipeline again (as recovery does), so
// the doses are what the loop accumulated, to the bit; checkpoints each hour make going back cheap.
#pragma once

#include <date/date.h>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "common/result.hpp"
#include "store/store.hpp"
#include "engine/dose/accumulator.hpp"
#include "engine/dose/ambient_dose.hpp"
#include "engine/exposure/profile_exposure.hpp"
#include "engine/pipeline/minute_budget.hpp"
#include "engine/pipeline/minute_pipeline.hpp"
#include "engine/profile/profile.hpp"

namespace uvdose::daemon {

// The UTC span [start, end) of a profile's local day (23 or 25 hours across a DST change).
struct DaySpan {
  std::int64_t start_utc_s = 0, end_utc_s = 0;
};
DaySpan local_day_span(const profile::Profile& profile, date::local_days day);

// Where a replay stands after DayReplay::advance_to.
struct ReplayPoint {
  std::int64_t until_utc_s = 0;                   // every stored minute starting before this is in
  std::optional<std::int64_t> last_minute_utc_s;  // the last stored minute added (empty: none yet)
  std::int64_t minutes_added = 0;                 // stored minutes of the day added so far (not missing)
  std::int64_t minutes_replayed = 0;              // of them, read and added by this call
  std::optional<std::size_t> period;              // the profile's period in force at until - 60 s
};

class DayReplay {
 public:
  static constexpr std::int64_t kCheckpointEveryS = 3600;

  // The profile's bodies through `provider` (shared with the loop: the posed bodies are built
  // once), with the loop's direct-beam table step and sky model so the sums agree with the loop's.
  // With `budget` (the loop's own inputs) the replay keeps the day's uncertainty budget too.
  static Result<std::unique_ptr<DayReplay>> create(const profile::Profile& profile, exposure::BodyProvider provider,
                                                   double direct_table_step_deg,
                                                   sky::SkyModel sky_model = sky::SkyModel::isotropic,
                                                   std::optional<pipeline::BudgetInputs> budget = std::nullopt);

  const exposure::ProfileExposure& exposure() const { return *exposure_; }
  // The day's doses so far (through the last advance_to).
  const dose::DoseAccumulator& doses() const { return accumulator_; }
  // The ambient of the same minutes: horizontal global over those the profile was outdoors, and
  // over all of them (the denominator of each zone's exposure ratio).
  const dose::AmbientDose& ambient() const { return ambient_; }
  // The uncertainty budget of the same minutes (null when made without budget inputs): a zone's
  // U95 is budget()->zone(doses().zone_dose(i).mean), as the loop computes it.
  const dose::DayBudget* budget() const { return budget_ ? &*budget_ : nullptr; }
  const std::optional<pipeline::BudgetInputs>& budget_inputs() const { return budget_inputs_; }
  std::optional<date::local_days> day() const { return day_; }
  // Bytes held by the checkpoints and the current state (bounded: 25 checkpoints of one day),
  // each a whole accumulator: sums, compensations and layout.
  std::size_t state_bytes() const;

  // The day's doses through the stored minutes that start before `until_utc_s` (clamped to the
  // day), from the furthest state at or before it that still stands: the current one, or a
  // checkpoint (back, or a jump forward); else midnight. Another day starts from its midnight.
  // Throws store::SqliteError.
  ReplayPoint advance_to(store::Store& db, date::local_days day, std::int64_t until_utc_s);
  // The day from midnight to `until_utc_s` (clamped to the day) in steps of `step_s` (at least a
  // minute), calling `at_each` with the end of each step (the last one `until_utc_s`) while
  // doses() holds the minutes before it: one pass, with no check of the database between steps.
  // Throws store::SqliteError.
  ReplayPoint sweep(store::Store& db, date::local_days day, std::int64_t until_utc_s, std::int64_t step_s,
                    const std::function<void(std::int64_t at_utc_s)>& at_each);

 private:
  struct Checkpoint {
    std::int64_t at_utc_s = 0;  // the state holds every minute starting before this
    dose::DoseAccumulator doses;
    dose::AmbientDose ambient;
    std::optional<dose::DayBudget> budget;
    std::optional<std::int64_t> last_minute_utc_s;
    std::int64_t minutes_added = 0;
  };

  DayReplay(std::unique_ptr<exposure::ProfileExposure> exposure, std::optional<pipeline::BudgetInputs> budget);
  void start_day(date::local_days day);  // another day: its midnight, no checkpoints
  void reset_to_midnight();              // this day's midnight; the checkpoints stay
  void restore(const Checkpoint& c);
  // Adds the stored minutes of [position, until), checkpointing each hour reached.
  void forward_to(store::Store& db, std::int64_t until_utc_s, ReplayPoint& point);
  ReplayPoint finish(ReplayPoint point, std::int64_t until_utc_s) const;

  std::unique_ptr<exposure::ProfileExposure> exposure_;
  dose::DoseAccumulator accumulator_;
  dose::AmbientDose ambient_;
  std::optional<pipeline::BudgetInputs> budget_inputs_;
  std::optional<dose::DayBudget> budget_;
  pipeline::ProfileLane lane_;
  std::optional<date::local_days> day_;
  DaySpan span_;
  std::int64_t position_utc_s_ = 0;  // every stored minute starting before this is added
  std::optional<std::int64_t> last_minute_utc_s_;
  std::int64_t minutes_added_ = 0;
  // By at_utc_s: at most one per hour of the day, kept while the stored minutes before it stand.
  std::map<std::int64_t, Checkpoint> checkpoints_;
};

}  // namespace uvdose::daemon
