// Recovery of the minute loop: short gaps filled by interpolation, engine states restored from
// checkpoints and the stored minutes after them replayed, and the downtime recorded as missing.
// Every minute goes through the same pipeline as live, so a restart continues to the bit.
#include "daemon/loop/minute_loop.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

namespace uvdose::daemon {

using namespace std::chrono;

namespace {
constexpr auto kMinute = minutes(1);
}  // namespace

// A short run of missing minutes closed by this measured one is filled by linear interpolation
// of the measured means between its two neighbours; each filled minute's components and dose
// then go through the same code as a measured minute, in time order, before this minute.
void MinuteLoop::fill_gap_before(const store::MinuteRow& current, store::MinuteCommit& commit) {
  const int max_gap = config_.loop.max_interpolation_gap_min;
  if (max_gap <= 0 || current.status != store::MinuteStatus::measured) return;
  std::map<std::int64_t, store::MinuteRow> recent;
  try {
    for (auto& r : store_.minutes(current.minute_utc_s - (max_gap + 1) * 60, current.minute_utc_s))
      recent[r.minute_utc_s] = std::move(r);
  } catch (const store::SqliteError&) {
  }
  for (const auto& p : backlog_.pending()) {
    if (p.minute.minute_utc_s >= current.minute_utc_s - (max_gap + 1) * 60) recent[p.minute.minute_utc_s] = p.minute;
  }
  std::vector<std::int64_t> gap;
  std::int64_t t = current.minute_utc_s - 60;
  for (; recent.count(t) && recent[t].status == store::MinuteStatus::missing; t -= 60) gap.push_back(t);
  if (gap.empty() || gap.size() > static_cast<std::size_t>(max_gap) || !recent.count(t)) return;
  const store::MinuteRow anchor = recent[t];
  std::reverse(gap.begin(), gap.end());
  auto lerp = [](const std::optional<double>& a, const std::optional<double>& b, double f) -> std::optional<double> {
    if (!a || !b) return std::nullopt;
    return *a + (*b - *a) * f;
  };
  for (std::int64_t g : gap) {
    store::MinuteRow r;
    r.minute_utc_s = g;
    const double f = static_cast<double>(g - anchor.minute_utc_s) / static_cast<double>(current.minute_utc_s - anchor.minute_utc_s);
    r.global_wm2 = lerp(anchor.global_wm2, current.global_wm2, f);
    r.diffuse_wm2 = lerp(anchor.diffuse_wm2, current.diffuse_wm2, f);
    r.direct_normal_wm2 = lerp(anchor.direct_normal_wm2, current.direct_normal_wm2, f);
    r.reflected_wm2 = lerp(anchor.reflected_wm2, current.reflected_wm2, f);
    const bool any = r.global_wm2 || r.diffuse_wm2 || r.direct_normal_wm2 || r.reflected_wm2;
    pipeline::PreparedMinute prepared = complete_row(r, any);
    if (r.status == store::MinuteStatus::missing) continue;
    r.status = store::MinuteStatus::interpolated;
    r.flags |= kLoopFlagInterpolated;
    add_to_profiles(r, prepared, commit);
    // Not yet in the database: stored interpolated in the first place.
    if (!backlog_.replace_pending_minute(r)) commit.replaced.push_back(r);
    if (minutes_missing_ > 0) --minutes_missing_;
  }
  if (!gap.empty()) spdlog::info("interpolated {} missing minute(s) before {}", gap.size(), format_iso8601(UtcMillis(seconds(current.minute_utc_s))));
}

// Today's doses from the checkpoints. A checkpoint is used only when it is of the profile's own
// zone (schema 1 filed days by the station's zone) and fits the body; else the day is replayed.
void MinuteLoop::restore_states() {
  std::map<std::string, store::StateRow> states;
  for (auto& st : store_.load_states()) states[st.profile] = std::move(st);
  for (auto& rt : profiles_) {
    auto it = states.find(rt.ref.name);
    if (it == states.end()) continue;
    const store::StateRow& st = it->second;
    if (st.last_minute_utc_s >= present_at_start_utc_s_) {
      // Written by a clock that ran ahead: its doses include minutes that have not happened.
      spdlog::warn("profile {}: stored state is of minute {}, ahead of the clock; today is replayed from the stored minutes before {}",
                   rt.ref.name, format_iso8601(UtcMillis(seconds(st.last_minute_utc_s))),
                   format_iso8601(UtcMillis(seconds(present_at_start_utc_s_))));
      continue;
    }
    if (st.timezone != rt.ref.profile.timezone) {
      spdlog::info("profile {}: stored state is of the day in {}, the profile's day is in {}; today is replayed", rt.ref.name,
                   st.timezone.empty() ? "an unknown zone" : st.timezone, rt.ref.profile.timezone);
      continue;
    }
    const auto day = parse_iso_day(st.local_day);
    auto restored = dose::DoseAccumulator::deserialize(st.blob);
    if (!day || !restored || !rt.exposure->check_state(*restored)) {
      spdlog::warn("profile {}: stored state unusable ({}); today's dose restarts from the stored minutes", rt.ref.name,
                   !day ? "bad day '" + st.local_day + "'" : restored ? "body changed" : restored.message());
      continue;
    }
    *rt.accumulator = std::move(*restored);
    rt.lane.day = date::local_days(day->time_since_epoch());
    rt.saved_additions = rt.accumulator->additions();
    rt.saved_minute_utc_s = st.last_minute_utc_s;
  }
}

// Minutes committed after a profile's checkpoint (possible after a database outage) are added
// again from their stored components: the same inputs through the same code give the same sums.
void MinuteLoop::replay_stored_minutes() {
  const sys_seconds last_done = floor<seconds>(next_minute_ - kMinute);
  for (auto& rt : profiles_) {
    const profile::Profile& prof = rt.ref.profile;
    // The profile's today, from its own local midnight.
    const date::local_days today = prof.local_day(last_done);
    const std::int64_t today_start_s =
        prof.zone->to_sys(date::local_seconds(today.time_since_epoch()), Choose::earliest).time_since_epoch().count();
    // From the checkpoint restore_states() took when it is of today (the lane has a day only
    // then); else from local midnight (earlier days are final).
    std::int64_t from = today_start_s;
    if (rt.lane.day == today) {
      from = rt.saved_minute_utc_s + 60;
    } else {
      rt.accumulator->reset();
      rt.lane.day = today;
    }
    const auto rows = store_.minutes(from, to_unix_whole_seconds(next_minute_));
    for (const auto& row : rows) {
      if (row.status == store::MinuteStatus::missing) continue;
      pipeline::MinutePipeline::add(rt.lane, stored_prepared_minute(row));
    }
    // The ambient is not in the checkpoint: today's, from its midnight, out of the same rows (the
    // schedule says which minutes the profile was outdoors, the components the horizontal global).
    rt.ambient.reset();
    for (const auto& row : store_.minutes(today_start_s, to_unix_whole_seconds(next_minute_))) {
      if (row.status == store::MinuteStatus::missing) continue;
      const pipeline::PreparedMinute minute = stored_prepared_minute(row);
      const bool outdoors = prof.active_period_index(minute.minute_start_utc).has_value() &&
                            !(minute.components.flags & sky::kFlagMissing);
      rt.ambient.add_minute(pipeline::horizontal_global_wm2(minute), outdoors);
    }
    rebuild_day_budget(rt, today_start_s);
    if (!rows.empty()) spdlog::info("profile {}: replayed {} stored minute(s)", rt.ref.name, rows.size());
    // The next minute's increment is measured from today's restored total, not from zero (the
    // first rate after a restart was once the whole day's dose per minute).
    rt.last_total_jm2.clear();
    rt.recent_increment_jm2.clear();
    for (const auto& z : rt.accumulator->all_zone_doses()) rt.last_total_jm2[z.zone] = z.mean.total_jm2();
  }
}

// The budget is not in the checkpoint either: today's from its midnight, out of the stored rows
// through the loop's own step (pipeline::add_to_day_budget), in time order as the loop added them.
void MinuteLoop::rebuild_day_budget(ProfileRuntime& rt, std::int64_t day_start_utc_s) {
  const profile::Profile& prof = rt.ref.profile;
  rt.budget->reset();
  for (const auto& row : store_.minutes(day_start_utc_s, to_unix_whole_seconds(next_minute_))) {
    if (row.status == store::MinuteStatus::missing) continue;
    const pipeline::PreparedMinute minute = stored_prepared_minute(row);
    pipeline::add_to_day_budget(*rt.budget, minute, prof, prof.active_period_index(minute.minute_start_utc),
                                rt.budget_inputs.station_albedo);
  }
  rt.last_U95_jm2.clear();
  for (const auto& z : rt.accumulator->all_zone_doses()) rt.last_U95_jm2[z.zone] = rt.budget->zone(z.mean).U95_jm2();
}

// The minutes uvdosed was not running are stored as missing (with their sun), up to a limit:
// those after the last minute before the present (rows ahead of the clock are not a gap).
void MinuteLoop::backfill_missing(UtcMillis until) {
  const auto last = store_.last_minute_before(to_unix_whole_seconds(until));
  if (!last) return;
  UtcMillis m = UtcMillis(seconds(*last)) + kMinute;
  const auto limit = minutes(config_.loop.max_backfill_missing_min);
  if (until - m > limit) m = until - limit;
  int n = 0;
  for (; m < until; m += kMinute, ++n) {
    store::MinuteCommit c;
    c.minute.minute_utc_s = to_unix_whole_seconds(m);
    complete_row(c.minute, false);
    backlog_.commit(std::move(c));
  }
  if (n) spdlog::warn("recorded {} missing minute(s) while uvdosed was not running", n);
}

}  // namespace uvdose::daemon
