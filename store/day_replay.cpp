// DayReplay: the stored minutes of a profile's local day, read an hour at a time and added through
// MinutePipeline::add from their stored sun and components, with a checkpoint at each hour.
#include "store/day_replay.hpp"

#include <algorithm>

#include "store/minute_row.hpp"

namespace uvdose::daemon {

DaySpan local_day_span(const profile::Profile& profile, date::local_days day) {
  const auto start = [&](date::local_days d) {
    // A midnight that a DST change skips begins at the first instant after it (choose::earliest
    // for the ambiguous one), as the loop's recovery counts it.
    return profile.zone->to_sys(date::local_seconds(d.time_since_epoch()), Choose::earliest)
        .time_since_epoch()
        .count();
  };
  return {start(day), start(day + date::days(1))};
}

Result<std::unique_ptr<DayReplay>> DayReplay::create(const profile::Profile& profile, exposure::BodyProvider provider,
                                                     double direct_table_step_deg, sky::SkyModel sky_model,
                                                     std::optional<pipeline::BudgetInputs> budget) {
  // No per-minute zone increments: only the accumulators are read.
  auto pe = exposure::ProfileExposure::create(
      profile, std::move(provider),
      {.report_increments = false, .direct_table_step_deg = direct_table_step_deg, .sky_model = sky_model});
  if (!pe) return pe.error();
  return std::unique_ptr<DayReplay>(new DayReplay(std::make_unique<exposure::ProfileExposure>(std::move(*pe)), std::move(budget)));
}

DayReplay::DayReplay(std::unique_ptr<exposure::ProfileExposure> exposure, std::optional<pipeline::BudgetInputs> budget)
    : exposure_(std::move(exposure)), accumulator_(exposure_->new_accumulator()), budget_inputs_(std::move(budget)) {
  if (budget_inputs_) budget_.emplace(budget_inputs_->settings);
  lane_.exposure = exposure_.get();
  lane_.daily = &accumulator_;
}

std::size_t DayReplay::state_bytes() const {
  // Per vertex: three components' sums and compensations, the area, the zone, its zone index entry.
  const std::size_t per_vertex = dose::kComponentCount * 2 * sizeof(double) + sizeof(double) + sizeof(std::uint16_t) +
                                 sizeof(std::uint32_t);
  return accumulator_.vertex_count() * per_vertex * (1 + checkpoints_.size());
}

void DayReplay::start_day(date::local_days day) {
  day_ = day;
  span_ = local_day_span(exposure_->profile(), day);
  lane_.day = day;  // the pipeline resets nothing: every minute read is of this day
  checkpoints_.clear();
  reset_to_midnight();
}

void DayReplay::reset_to_midnight() {
  accumulator_.reset();
  ambient_.reset();
  if (budget_) budget_->reset();
  position_utc_s_ = span_.start_utc_s;
  last_minute_utc_s_.reset();
  minutes_added_ = 0;
}

void DayReplay::restore(const Checkpoint& c) {
  accumulator_ = c.doses;
  ambient_ = c.ambient;
  budget_ = c.budget;
  position_utc_s_ = c.at_utc_s;
  last_minute_utc_s_ = c.last_minute_utc_s;
  minutes_added_ = c.minutes_added;
}

ReplayPoint DayReplay::advance_to(store::Store& db, date::local_days day, std::int64_t until_utc_s) {
  if (day_ != day) start_day(day);
  const std::int64_t until = std::clamp(until_utc_s, span_.start_utc_s, span_.end_utc_s);
  // A state holds the minutes before its position; it still stands when the database has as many
  // of them as it added. The stored minutes change only by growing: a minute committed late (from
  // the journal after an outage, an import) or a missing one interpolated when the gap closes.
  const auto still_stands = [&](std::int64_t at_utc_s, std::int64_t added) {
    return at_utc_s == span_.start_utc_s || db.summarise_minutes(span_.start_utc_s, at_utc_s).not_missing == added;
  };
  bool current_stands = position_utc_s_ <= until && still_stands(position_utc_s_, minutes_added_);
  // The last checkpoint at or before `until` that still stands, when it is further on than the
  // current state (or that state no longer stands); a checkpoint that no longer stands goes.
  for (auto it = checkpoints_.upper_bound(until); it != checkpoints_.begin();) {
    const auto prev = std::prev(it);
    if (current_stands && prev->first <= position_utc_s_) break;
    if (still_stands(prev->first, prev->second.minutes_added)) {
      restore(prev->second);
      current_stands = true;
      break;
    }
    it = checkpoints_.erase(prev);
  }
  if (!current_stands) reset_to_midnight();
  ReplayPoint point;
  forward_to(db, until, point);
  return finish(point, until);
}

ReplayPoint DayReplay::sweep(store::Store& db, date::local_days day, std::int64_t until_utc_s, std::int64_t step_s,
                             const std::function<void(std::int64_t at_utc_s)>& at_each) {
  if (day_ != day) start_day(day);
  const std::int64_t end = std::clamp(until_utc_s, span_.start_utc_s, span_.end_utc_s);
  // From midnight, checked as advance_to checks; then forward only, so the states need no check.
  ReplayPoint point = advance_to(db, day, span_.start_utc_s);
  for (std::int64_t t = span_.start_utc_s + std::max<std::int64_t>(step_s, 60); t - step_s < end; t += step_s) {
    const std::int64_t at = std::min(t, end);
    forward_to(db, at, point);
    at_each(at);
  }
  return finish(point, end);
}

ReplayPoint DayReplay::finish(ReplayPoint point, std::int64_t until) const {
  point.until_utc_s = until;
  point.last_minute_utc_s = last_minute_utc_s_;
  point.minutes_added = minutes_added_;
  // The period of the last minute shown (the minute that starts 60 s before `until`).
  if (until > span_.start_utc_s)
    point.period = exposure_->profile().active_period_index(std::chrono::sys_seconds(std::chrono::seconds(until - 60)));
  return point;
}

void DayReplay::forward_to(store::Store& db, std::int64_t until, ReplayPoint& point) {
  while (position_utc_s_ < until) {
    // Up to the next whole hour after the day's start (the checkpoints' grid), or `until`.
    const std::int64_t hour_end =
        span_.start_utc_s + ((position_utc_s_ - span_.start_utc_s) / kCheckpointEveryS + 1) * kCheckpointEveryS;
    const std::int64_t chunk_end = std::min({hour_end, until, span_.end_utc_s});
    for (const auto& row : db.minutes(position_utc_s_, chunk_end)) {
      if (row.status == store::MinuteStatus::missing) continue;
      const pipeline::PreparedMinute minute = stored_prepared_minute(row);
      const auto step = pipeline::MinutePipeline::add(lane_, minute);
      ambient_.add_minute(pipeline::horizontal_global_wm2(minute), step.outcome.dosed);
      if (budget_)
        pipeline::add_to_day_budget(*budget_, minute, exposure_->profile(), step.outcome.period, budget_inputs_->station_albedo);
      last_minute_utc_s_ = row.minute_utc_s;
      ++minutes_added_;
      ++point.minutes_replayed;
    }
    position_utc_s_ = chunk_end;
    if (chunk_end != hour_end) continue;
    // An hour that added no minute (nothing stored: the night before the station's start) keeps
    // no copy of the same state: going back there replays empty hours, a query each.
    const auto before = checkpoints_.lower_bound(chunk_end);
    const std::int64_t added_before = before == checkpoints_.begin() ? 0 : std::prev(before)->second.minutes_added;
    if (minutes_added_ > added_before)
      checkpoints_.insert_or_assign(chunk_end, Checkpoint{chunk_end, accumulator_, ambient_, budget_, last_minute_utc_s_, minutes_added_});
  }
}

}  // namespace uvdose::daemon
