// MinuteLoop: samples -> minute record -> sun -> components -> doses -> transaction -> snapshot
// -> alerts, once per UTC minute, with restart and database-outage handling that neither loses
// nor double-counts a minute.
#include "daemon/loop/minute_loop.hpp"

#include <date/date.h>
#include <date/tz.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "engine/common/units.hpp"
#include "engine/sky/derive.hpp"
#include "engine/solar/spa.hpp"

namespace uvdose::daemon {
namespace {

using namespace std::chrono;

constexpr auto kMinute = minutes(1);
constexpr std::size_t kRateWindowMinutes = 10;
constexpr std::size_t kMaxPendingCommits = 7 * 1440;

std::optional<sky::IrradianceUnit> sky_unit(drivers::ChannelUnit u) {
  switch (u) {
    case drivers::ChannelUnit::wm2: return sky::IrradianceUnit::wm2;
    case drivers::ChannelUnit::mwm2: return sky::IrradianceUnit::mwm2;
    case drivers::ChannelUnit::med_per_hour: return sky::IrradianceUnit::med_per_hour;
    case drivers::ChannelUnit::uvi: return sky::IrradianceUnit::uvi;
    case drivers::ChannelUnit::volt: return std::nullopt;  // needs a calibration to MED/h first
  }
  return std::nullopt;
}

struct RoleMean {
  double sum_wm2 = 0;
  int count = 0;
  std::optional<double> mean() const { return count ? std::optional<double>(sum_wm2 / count) : std::nullopt; }
};

std::int64_t unix_s(UtcMillis t) { return duration_cast<seconds>(t.time_since_epoch()).count(); }
UtcMillis from_unix_s(std::int64_t s) { return UtcMillis(milliseconds(s * 1000)); }

}  // namespace

MinuteLoop::MinuteLoop(config::DaemonConfig config, drivers::Clock& clock, store::Store& store,
                       exposure::BodyProvider body_provider, SnapshotBox& snapshots, alerts::OutboxWorker* outbox)
    : config_(std::move(config)), clock_(clock), store_(store), body_provider_(std::move(body_provider)),
      snapshots_(snapshots), outbox_(outbox) {}

MinuteLoop::~MinuteLoop() {
  for (auto& p : pollers_) p->stop();
}

std::string MinuteLoop::local_day_of(UtcMillis minute) const {
  const auto local = station_zone_->to_local(floor<seconds>(minute));
  return date::format("%F", floor<days>(local));
}

Status MinuteLoop::start_instruments() {
  for (auto& p : pollers_) p->stop();
  pollers_.clear();
  const drivers::StationSite site{config_.station.latitude_deg, config_.station.longitude_deg,
                                  config_.station.elevation_m};
  for (const auto& ic : config_.instruments) {
    auto instrument = drivers::make_instrument(ic, clock_, site);
    if (!instrument) return make_error("instrument " + ic.name + ": " + instrument.message());
    pollers_.push_back(std::make_unique<InstrumentPoller>(std::move(*instrument), clock_,
                                                          static_cast<int>(ic.poll_interval_s)));
  }
  for (auto& p : pollers_) p->start(next_minute_);
  return Ok{};
}

Status MinuteLoop::build_profiles(std::map<std::string, std::unique_ptr<dose::DoseAccumulator>> keep) {
  std::vector<ProfileRuntime> built;
  for (const auto& ref : config_.profiles) {
    auto pe = exposure::ProfileExposure::create(ref.profile, body_provider_,
                                                {.direct_table_step_deg = config_.engine.direct_table_step_deg});
    if (!pe) return make_error("profile " + ref.name + ": " + pe.message());
    ProfileRuntime rt;
    rt.ref = ref;
    rt.exposure = std::make_unique<exposure::ProfileExposure>(std::move(*pe));
    rt.mesh = std::make_shared<const geometry::Mesh>(rt.exposure->reference_body().mesh());
    auto kept = keep.find(ref.name);
    if (kept != keep.end() && kept->second && rt.exposure->check_state(*kept->second)) {
      rt.accumulator = std::move(kept->second);
    } else {
      if (kept != keep.end()) spdlog::warn("profile {}: body changed with the new configuration; dose restarts", ref.name);
      rt.accumulator = std::make_unique<dose::DoseAccumulator>(rt.exposure->new_accumulator());
    }
    // Alert rules must name zones the body has.
    for (const auto& rule : config_.alerts) {
      if (rule.kind != config::AlertKind::dose || rule.zone == "*") continue;
      if ((rule.profile == "*" || rule.profile == ref.name) && !rt.accumulator->zone_index(rule.zone))
        return make_error(config_.file + ":" + std::to_string(rule.line) + ": alert " + rule.name + ": profile " +
                          ref.name + " has no zone '" + rule.zone + "'");
    }
    built.push_back(std::move(rt));
  }
  // Carry over day and rate bookkeeping of profiles that stay.
  for (auto& rt : built) {
    for (auto& old : profiles_) {
      if (old.ref.name != rt.ref.name) continue;
      rt.local_day = old.local_day;
      rt.recent_increment_jm2 = std::move(old.recent_increment_jm2);
      rt.last_total_jm2 = std::move(old.last_total_jm2);
    }
  }
  profiles_ = std::move(built);
  return Ok{};
}

Status MinuteLoop::initialize() {
  try {
    station_zone_ = date::locate_zone(config_.station.timezone);
  } catch (const std::exception&) {
    return make_error("station.timezone: unknown zone " + config_.station.timezone);
  }
  // Resume after the last stored minute; never process a minute twice.
  const UtcMillis now_minute = floor<minutes>(clock_.now());
  next_minute_ = now_minute;
  const auto last = store_.last_minute_utc_s();
  if (last && from_unix_s(*last) + kMinute > next_minute_) next_minute_ = from_unix_s(*last) + kMinute;

  if (auto s = build_profiles({}); !s) return s;
  // Restore today's doses from the checkpoints, then replay the minutes stored after them.
  std::map<std::string, store::StateRow> states;
  for (auto& st : store_.load_states()) states[st.profile] = std::move(st);
  for (auto& rt : profiles_) {
    auto it = states.find(rt.ref.name);
    if (it == states.end()) continue;
    auto restored = dose::DoseAccumulator::deserialize(it->second.blob);
    if (!restored || !rt.exposure->check_state(*restored)) {
      spdlog::warn("profile {}: stored state unusable ({}); today's dose restarts from the stored minutes",
                   rt.ref.name, restored ? "body changed" : restored.message());
      continue;
    }
    rt.accumulator = std::make_unique<dose::DoseAccumulator>(std::move(*restored));
    rt.local_day = it->second.local_day;
    rt.saved_additions = rt.accumulator->additions();
    rt.saved_minute_utc_s = it->second.last_minute_utc_s;
  }
  replay_stored_minutes();
  if (last) backfill_missing(next_minute_);
  spdlog::info("minute loop ready: {} instrument(s), {} profile(s), first minute {}", config_.instruments.size(), profiles_.size(),
               format_iso8601(next_minute_));
  return Ok{};
}

// Minutes committed after a profile's checkpoint (possible after a database outage) are added
// again from their stored components: the same inputs through the same code give the same sums.
void MinuteLoop::replay_stored_minutes() {
  std::map<std::string, std::int64_t> checkpoint;
  for (const auto& st : store_.load_states()) checkpoint[st.profile] = st.last_minute_utc_s;
  const UtcMillis last_done = next_minute_ - kMinute;
  const std::string today = local_day_of(last_done);
  const auto local_now = station_zone_->to_local(floor<seconds>(last_done));
  const std::int64_t today_start_s =
      unix_s(station_zone_->to_sys(floor<days>(local_now), date::choose::earliest));
  for (auto& rt : profiles_) {
    // From the checkpoint when it is today's; else from local midnight (earlier days are final).
    std::int64_t from = today_start_s;
    auto it = checkpoint.find(rt.ref.name);
    if (it != checkpoint.end() && rt.local_day == today) {
      from = it->second + 60;
    } else {
      rt.accumulator->reset();
      rt.local_day = today;
    }
    const auto rows = store_.minutes(from, unix_s(next_minute_));
    for (const auto& row : rows) {
      if (row.status == "missing") continue;
      // Only the sky bits: the loop's own flags (bit 20 and up) never reach the engine live either.
      sky::Components c{row.e_b_wm2, row.e_d_wm2, row.e_r_wm2, row.e_g_wm2, row.flags & (kLoopFlagInterpolated - 1)};
      exposure::MinuteInput in{sys_seconds(seconds(row.minute_utc_s)), c, {row.zenith_deg, row.azimuth_deg}};
      rt.exposure->add_minute(in, *rt.accumulator);
    }
    if (!rows.empty()) spdlog::info("profile {}: replayed {} stored minute(s)", rt.ref.name, rows.size());
  }
}

void MinuteLoop::backfill_missing(UtcMillis until) {
  const auto last = store_.last_minute_utc_s();
  if (!last) return;
  UtcMillis m = from_unix_s(*last) + kMinute;
  const auto limit = minutes(config_.loop.max_backfill_missing_min);
  if (until - m > limit) m = until - limit;
  int n = 0;
  for (; m < until; m += kMinute, ++n) {
    store::MinuteCommit c;
    c.minute.minute_utc_s = unix_s(m);
    c.minute.status = "missing";
    c.minute.flags = sky::kFlagMissing;
    const auto sun = solar::sun_direction(to_unix_seconds(m + seconds(30)),
                                          solar::Observer{config_.station.latitude_deg, config_.station.longitude_deg,
                                                          config_.station.elevation_m, config_.station.pressure_hpa,
                                                          config_.station.temperature_c});
    c.minute.zenith_deg = sun.zenith_deg;
    c.minute.azimuth_deg = sun.azimuth_deg;
    c.minute.elevation_deg = sun.elevation_deg;
    commit(std::move(c));
  }
  if (n) spdlog::warn("recorded {} missing minute(s) while uvdosed was not running", n);
}

void MinuteLoop::request_reload(config::DaemonConfig config) {
  std::lock_guard lock(reload_mutex_);
  pending_reload_ = std::make_unique<config::DaemonConfig>(std::move(config));
}

void MinuteLoop::apply_pending_reload() {
  std::unique_ptr<config::DaemonConfig> next;
  {
    std::lock_guard lock(reload_mutex_);
    next = std::move(pending_reload_);
  }
  if (!next) return;
  config::DaemonConfig previous = config_;
  std::map<std::string, std::unique_ptr<dose::DoseAccumulator>> keep;
  for (auto& rt : profiles_) keep[rt.ref.name] = std::move(rt.accumulator);
  config_ = std::move(*next);
  if (auto s = build_profiles(std::move(keep)); !s) {
    spdlog::error("reload rejected: {}; keeping the previous configuration", s.message());
    // build_profiles moved the accumulators only into profiles it built; profiles_ is intact
    // except for accumulators, which we take back from the failed attempt.
    config_ = std::move(previous);
    return;
  }
  if (polling_) {
    if (auto s = start_instruments(); !s) spdlog::error("reload: {}", s.message());
  }
  if (outbox_) outbox_->set_targets(config_.targets);
  spdlog::info("configuration reloaded from {}", config_.file);
}

Status MinuteLoop::start_polling() {
  if (polling_) return Ok{};
  if (auto s = start_instruments(); !s) return s;
  polling_ = true;
  return Ok{};
}

void MinuteLoop::run(StopSignal& stop) {
  if (auto s = start_polling(); !s) {
    spdlog::error("{}", s.message());
    return;
  }
  while (!stop.requested()) {
    const UtcMillis minute = next_minute_;
    if (!stop.wait_until(clock_, minute + kMinute + milliseconds(config_.loop.close_delay_ms))) return;
    wait_for_samples(seconds(5));
    process_next_minute();
  }
}

void MinuteLoop::wait_for_samples(std::chrono::steady_clock::duration limit) {
  // Each instrument gets until its last slot of the minute is done, bounded in real time, so a
  // dead instrument costs at most `limit` and never a minute.
  const auto deadline = steady_clock::now() + limit;
  for (auto& p : pollers_) p->wait_slot_done(next_minute_ + kMinute - p->interval(), deadline);
}

void MinuteLoop::process_next_minute() {
  process_minute(next_minute_);
  next_minute_ += kMinute;
  // Between minutes: the minute just stored used the old instruments' samples; the new
  // configuration starts with the next one.
  apply_pending_reload();
}

void MinuteLoop::process_minute(UtcMillis minute) {
  const auto t0 = steady_clock::now();
  store::MinuteCommit commit_row;
  store::MinuteRow& row = commit_row.minute;
  row.minute_utc_s = unix_s(minute);

  RoleMean role[4];  // global, diffuse, direct_normal, reflected
  int slots = 0, samples = 0;
  bool fault = false, temperature_out = false;
  for (auto& p : pollers_) {
    slots += static_cast<int>(kMinute / p->interval());
    for (auto& sr : p->take(minute, minute + kMinute)) {
      const auto& r = sr.reading;
      bool sample_used = false;
      temperature_out = temperature_out || r.temperature_out_of_band;
      for (const auto& ch : r.channels) {
        commit_row.raw.push_back(store::RawSampleRow{r.time.time_since_epoch().count(), p->name(), ch.name,
                                                     std::string(drivers::to_string(ch.role)),
                                                     std::string(drivers::to_string(ch.unit)),
                                                     std::string(drivers::to_string(ch.status)), ch.detail,
                                                     ch.status == drivers::ChannelStatus::ok ? std::optional(ch.value) : std::nullopt,
                                                     r.detector_temperature_c});
        if (ch.status != drivers::ChannelStatus::ok) {
          fault = true;
          continue;
        }
        if (ch.role == drivers::ChannelRole::other) continue;
        const auto unit = sky_unit(ch.unit);
        if (!unit || !std::isfinite(ch.value)) {
          fault = true;
          continue;
        }
        RoleMean& m = role[static_cast<int>(ch.role)];
        m.sum_wm2 += sky::to_wm2(ch.value, *unit);
        ++m.count;
        sample_used = true;
      }
      samples += sample_used;
    }
  }
  row.sample_count = samples;
  row.global_wm2 = role[0].mean();
  row.diffuse_wm2 = role[1].mean();
  row.direct_normal_wm2 = role[2].mean();
  row.reflected_wm2 = role[3].mean();

  const sky::Components c = complete_row(row, samples > 0);
  row.flags |= (fault ? kLoopFlagInstrumentFault : 0u) | (temperature_out ? kLoopFlagTemperatureOutOfBand : 0u) |
               (samples > 0 && samples < slots ? kLoopFlagPartialSamples : 0u);
  if (row.status == "missing") ++minutes_missing_;

  fill_gap_before(row, commit_row);
  add_to_profiles(row, c, commit_row);
  // `row` lives inside commit_row, which commit() takes by move: readers get a copy made before,
  // or they would see the moved-from strings (an empty status on the dashboard and in the API).
  const store::MinuteRow published = row;
  commit(std::move(commit_row));
  if (published.minute_utc_s % 3600 == 0 && database_error_.empty()) {
    try {  // hourly: old raw samples and delivered notifications go
      store_.apply_retention(config_.storage.retention, row.minute_utc_s);
    } catch (const store::SqliteError& e) {
      spdlog::warn("retention: {}", e.what());
    }
  }
  ++minutes_processed_;
  const double loop_s = duration<double>(steady_clock::now() - t0).count();
  publish_snapshot(published, loop_s);
  evaluate_alerts(published);
  // The loop is alive even while the database refuses writes: keep the watchdog fed, or systemd
  // would restart us and lose the minutes held in memory.
  if (on_iteration) on_iteration(*snapshots_.load());
}

sky::Components MinuteLoop::complete_row(store::MinuteRow& row, bool has_samples) const {
  const auto sun = solar::sun_direction(
      to_unix_seconds(from_unix_s(row.minute_utc_s) + seconds(30)),
      solar::Observer{config_.station.latitude_deg, config_.station.longitude_deg, config_.station.elevation_m,
                      config_.station.pressure_hpa, config_.station.temperature_c});
  row.zenith_deg = sun.zenith_deg;
  row.azimuth_deg = sun.azimuth_deg;
  row.elevation_deg = sun.elevation_deg;
  sky::Components c;
  if (!has_samples) {
    c.flags = sky::kFlagMissing;
  } else {
    sky::Measurements meas{row.global_wm2, row.diffuse_wm2, row.direct_normal_wm2, row.reflected_wm2};
    sky::DeriveOptions opt;
    opt.unit = sky::IrradianceUnit::wm2;
    opt.mu_min = config_.sky.mu_min;
    opt.albedo = config_.sky.albedo;
    opt.diffuse_fraction = config_.sky.diffuse_fraction;
    c = sky::derive_components(meas, sun.zenith_deg, opt);
  }
  row.status = (c.flags & sky::kFlagMissing) ? "missing" : "measured";
  row.e_b_wm2 = c.direct_normal_wm2;
  row.e_d_wm2 = c.diffuse_wm2;
  row.e_r_wm2 = c.reflected_wm2;
  row.e_g_wm2 = c.global_wm2;
  row.flags = c.flags;
  row.uvi = row.status == "missing" ? std::nullopt : std::optional<double>(units::wm2_to_uvi(c.global_wm2));
  return c;
}

// A short run of missing minutes closed by this measured one is filled by linear interpolation
// of the measured means between its two neighbours; each filled minute's components and dose
// then go through the same code as a measured minute, in time order, before this minute.
void MinuteLoop::fill_gap_before(const store::MinuteRow& current, store::MinuteCommit& commit) {
  const int max_gap = config_.loop.max_interpolation_gap_min;
  if (max_gap <= 0 || current.status != "measured") return;
  std::map<std::int64_t, store::MinuteRow> recent;
  try {
    for (auto& r : store_.minutes(current.minute_utc_s - (max_gap + 1) * 60, current.minute_utc_s))
      recent[r.minute_utc_s] = std::move(r);
  } catch (const store::SqliteError&) {
  }
  for (const auto& p : pending_) {
    if (p.minute.minute_utc_s >= current.minute_utc_s - (max_gap + 1) * 60) recent[p.minute.minute_utc_s] = p.minute;
  }
  std::vector<std::int64_t> gap;
  std::int64_t t = current.minute_utc_s - 60;
  for (; recent.count(t) && recent[t].status == "missing"; t -= 60) gap.push_back(t);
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
    const sky::Components c = complete_row(r, any);
    if (r.status == "missing") continue;
    r.status = "interpolated";
    r.flags |= kLoopFlagInterpolated;
    add_to_profiles(r, c, commit);
    bool still_pending = false;
    for (auto& p : pending_) {
      if (p.minute.minute_utc_s == g) {
        p.minute = r;  // not yet in the database: store it interpolated in the first place
        still_pending = true;
      }
    }
    if (!still_pending) commit.replaced.push_back(r);
    if (minutes_missing_ > 0) --minutes_missing_;
  }
  if (!gap.empty()) spdlog::info("interpolated {} missing minute(s) before {}", gap.size(), format_iso8601(from_unix_s(current.minute_utc_s)));
}

void MinuteLoop::add_to_profiles(const store::MinuteRow& row, const sky::Components& c, store::MinuteCommit& commit) {
  const std::string day = local_day_of(from_unix_s(row.minute_utc_s));
  for (auto& rt : profiles_) {
    if (rt.local_day != day) {  // a new local day: daily doses start from zero
      rt.accumulator->reset();
      rt.local_day = day;
      rt.last_total_jm2.clear();
      rt.recent_increment_jm2.clear();
    }
    exposure::MinuteInput in{sys_seconds(seconds(row.minute_utc_s)), c, {row.zenith_deg, row.azimuth_deg}};
    rt.last_outcome = rt.exposure->add_minute(in, *rt.accumulator);
    for (const auto& z : rt.accumulator->all_zone_doses()) {
      const double total = z.mean.total_jm2();
      commit.doses.push_back(store::DoseRow{rt.ref.name, z.zone, day, z.mean.direct_jm2, z.mean.diffuse_jm2,
                                            z.mean.reflected_jm2, total, z.max_total_jm2});
      auto& window = rt.recent_increment_jm2[z.zone];
      const double previous = rt.last_total_jm2.count(z.zone) ? rt.last_total_jm2[z.zone] : 0.0;
      window.push_back(total - previous);
      if (window.size() > kRateWindowMinutes) window.pop_front();
      rt.last_total_jm2[z.zone] = total;
    }
    // A checkpoint every state_checkpoint_min minutes, not every minute: a state is the whole
    // per-vertex sum (MBs at fine resolutions) while a restart replays the few stored minutes
    // after the checkpoint through the same code, to the same bits.
    const bool due = row.minute_utc_s - rt.saved_minute_utc_s >= 60LL * config_.storage.state_checkpoint_min;
    if (due && rt.accumulator->additions() != rt.saved_additions) {
      rt.saved_minute_utc_s = row.minute_utc_s;
      commit.states.push_back(store::StateRow{rt.ref.name, day, row.minute_utc_s, rt.accumulator->serialize()});
      rt.saved_additions = rt.accumulator->additions();
    }
  }
}

bool MinuteLoop::commit(store::MinuteCommit c) {
  pending_.push_back(std::move(c));
  // Older pending minutes need not carry state blobs: the newest checkpoint supersedes them, and
  // a restart replays committed minutes newer than the stored checkpoint.
  for (std::size_t i = 0; i + 1 < pending_.size(); ++i) {
    for (auto& st : pending_[i].states) {
      for (const auto& newer : pending_.back().states)
        if (newer.profile == st.profile) st.blob.clear();
    }
    std::erase_if(pending_[i].states, [](const store::StateRow& s) { return s.blob.empty(); });
  }
  while (!pending_.empty()) {
    try {
      store_.commit_minute(pending_.front());
      pending_.pop_front();
    } catch (const store::SqliteError& e) {
      if (!e.is_transient_write_failure() && (e.code() & 0xff) == SQLITE_CONSTRAINT) {
        spdlog::error("minute {} already stored; not counted twice ({})", pending_.front().minute.minute_utc_s, e.what());
        pending_.pop_front();
        continue;
      }
      if (database_error_.empty()) spdlog::error("database write failed: {}; keeping minutes in memory", e.what());
      database_error_ = e.what();
      if (pending_.size() > kMaxPendingCommits) pending_.pop_front();
      return false;
    }
  }
  if (!database_error_.empty()) spdlog::info("database writable again; pending minutes written");
  database_error_.clear();
  return true;
}

void MinuteLoop::publish_snapshot(const store::MinuteRow& row, double loop_s) {
  auto s = std::make_shared<Snapshot>();
  s->station_name = config_.station.name;
  s->latitude_deg = config_.station.latitude_deg;
  s->longitude_deg = config_.station.longitude_deg;
  s->elevation_m = config_.station.elevation_m;
  s->timezone = config_.station.timezone;
  s->started_at = started_at_;
  s->minute = row;
  for (auto& p : pollers_) s->instruments.push_back(p->health());
  for (auto& rt : profiles_) {
    ProfileSnapshot ps;
    ps.name = rt.ref.name;
    ps.description = rt.ref.profile.description;
    ps.local_day = rt.local_day;
    ps.skin_type = rt.ref.profile.skin_type;
    ps.med_jm2 = dose::skin_type_med_jm2(ps.skin_type);
    ps.outdoors = rt.last_outcome.period.has_value();
    if (ps.outdoors) ps.period = rt.ref.profile.periods[*rt.last_outcome.period].name;
    for (const auto& z : rt.accumulator->all_zone_doses()) {
      ZoneSnapshot zs;
      zs.zone = z.zone;
      zs.direct_jm2 = z.mean.direct_jm2;
      zs.diffuse_jm2 = z.mean.diffuse_jm2;
      zs.reflected_jm2 = z.mean.reflected_jm2;
      zs.total_jm2 = z.mean.total_jm2();
      zs.max_total_jm2 = z.max_total_jm2;
      zs.sed = dose::jm2_to_sed(zs.total_jm2);
      zs.percent_med = dose::percent_of_med(zs.total_jm2, ps.skin_type);
      const auto& window = rt.recent_increment_jm2[z.zone];
      double sum = 0;
      for (double v : window) sum += v;
      zs.rate_jm2_per_min = window.empty() ? 0 : sum / static_cast<double>(window.size());
      for (const auto& rule : config_.alerts) {
        if (rule.kind != config::AlertKind::dose) continue;
        if ((rule.profile != "*" && rule.profile != ps.name) || (rule.zone != "*" && rule.zone != zs.zone)) continue;
        ZoneSnapshot::Threshold t;
        t.rule = rule.name;
        t.threshold_jm2 = config::threshold_jm2(rule, ps.skin_type);
        t.reached = zs.total_jm2 >= t.threshold_jm2;
        if (!t.reached && zs.rate_jm2_per_min > 0) t.minutes_to_threshold = (t.threshold_jm2 - zs.total_jm2) / zs.rate_jm2_per_min;
        zs.thresholds.push_back(t);
      }
      ps.zones.push_back(std::move(zs));
    }
    auto vertex = std::make_shared<std::vector<double>>(rt.accumulator->vertex_count());
    for (std::size_t v = 0; v < vertex->size(); ++v) (*vertex)[v] = rt.accumulator->vertex_doses(v).total_jm2();
    ps.vertex_total_jm2 = std::move(vertex);
    ps.mesh = rt.mesh;
    s->profiles.push_back(std::move(ps));
  }
  s->active_alerts = active_alerts_;
  s->minutes_processed = minutes_processed_;
  s->minutes_missing = minutes_missing_;
  s->alerts_total = alerts_total_;
  s->pending_commits = pending_.size();
  s->database_error = database_error_;
  for (std::size_t b = 0; b < Snapshot::kLoopBucketsS.size(); ++b)
    if (loop_s <= Snapshot::kLoopBucketsS[b]) ++loop_buckets_[b];
  ++loop_count_;
  loop_sum_s_ += loop_s;
  s->loop_duration_bucket_counts = loop_buckets_;
  s->loop_duration_count = loop_count_;
  s->loop_duration_sum_s = loop_sum_s_;
  snapshots_.publish(std::move(s));
}

void MinuteLoop::fire_alert(const config::AlertRule& rule, const std::string& profile, const std::string& zone,
                            const std::string& local_day, double value, double threshold, const std::string& message,
                            const store::MinuteRow& row) {
  store::AlertRow a;
  a.time_utc_s = row.minute_utc_s;
  a.rule = rule.name;
  a.profile = profile;
  a.zone = zone;
  a.local_day = local_day;
  a.kind = rule.kind == config::AlertKind::uvi ? "uvi" : "dose";
  a.value = value;
  a.threshold = threshold;
  a.message = message;
  try {
    store::Transaction t(store_.connection());
    auto id = store_.insert_alert(a);
    if (!id) return;  // fired already today (before a restart, say)
    a.id = *id;
    nlohmann::json payload = {{"alert_id", a.id},
                              {"station", config_.station.name},
                              {"rule", a.rule},
                              {"kind", a.kind},
                              {"profile", a.profile},
                              {"zone", a.zone},
                              {"local_day", a.local_day},
                              {"minute", format_iso8601(from_unix_s(row.minute_utc_s))},
                              {"value", a.value},
                              {"threshold", a.threshold},
                              {"unit", a.kind == "uvi" ? "uvi" : "J/m2"},
                              {"message", a.message}};
    for (const auto& action : rule.actions) {
      if (action == "log") continue;
      store::OutboxRow o;
      o.alert_id = a.id;
      o.target = action;
      o.payload = payload.dump();
      o.idempotency_key = "uvdose:" + config_.station.name + ":" + a.rule + ":" + a.profile + ":" + a.zone + ":" +
                          a.local_day + ":" + action;
      o.next_attempt_utc_ms = 0;
      store_.enqueue_notification(o);
    }
    t.commit();
  } catch (const store::SqliteError& e) {
    spdlog::error("alert {} not stored yet ({}); retried next minute", rule.name, e.what());
    return;
  }
  ++alerts_total_;
  active_alerts_.push_back(a);
  spdlog::warn("ALERT {}: {}", rule.name, message);
  if (outbox_) outbox_->wake();
  if (on_alert) on_alert(a);
}

void MinuteLoop::evaluate_alerts(const store::MinuteRow& row) {
  const std::string day = local_day_of(from_unix_s(row.minute_utc_s));
  std::erase_if(active_alerts_, [&](const store::AlertRow& a) { return a.local_day != day; });
  for (const auto& rule : config_.alerts) {
    if (rule.kind == config::AlertKind::uvi) {
      if (!row.uvi) continue;
      if (*row.uvi >= rule.threshold && !uvi_active_.contains(rule.name)) {
        uvi_active_.insert(rule.name);
        char msg[160];
        std::snprintf(msg, sizeof msg, "UV index %.1f reached %.1f at %s", *row.uvi, rule.threshold,
                      config_.station.name.c_str());
        fire_alert(rule, "", "", day, *row.uvi, rule.threshold, msg, row);
      } else if (*row.uvi < rule.clear_below && uvi_active_.erase(rule.name)) {
        std::erase_if(active_alerts_, [&](const store::AlertRow& a) { return a.rule == rule.name; });
      }
      continue;
    }
    for (auto& rt : profiles_) {
      if (rule.profile != "*" && rule.profile != rt.ref.name) continue;
      const double threshold = config::threshold_jm2(rule, rt.ref.profile.skin_type);
      for (const auto& [zone, total] : rt.last_total_jm2) {
        if (rule.zone != "*" && rule.zone != zone) continue;
        if (total < threshold) continue;
        bool known = false;
        for (const auto& a : active_alerts_) known = known || (a.rule == rule.name && a.profile == rt.ref.name && a.zone == zone);
        if (known) continue;
        char msg[200];
        std::snprintf(msg, sizeof msg, "%s: %s reached %.0f J/m2 (%.2f SED, threshold %.0f J/m2)", rt.ref.name.c_str(),
                      zone.c_str(), total, dose::jm2_to_sed(total), threshold);
        fire_alert(rule, rt.ref.name, zone, day, total, threshold, msg, row);
        // A rule already fired today before a restart: remember it without firing again.
        if (store_.alert_exists(rule.name, rt.ref.name, zone, day)) {
          bool listed = false;
          for (const auto& a : active_alerts_) listed = listed || (a.rule == rule.name && a.profile == rt.ref.name && a.zone == zone);
          if (!listed) active_alerts_.push_back(store::AlertRow{0, row.minute_utc_s, rule.name, rt.ref.name, zone, day, "dose", msg, total, threshold, false});
        }
      }
    }
  }
}

}  // namespace uvdose::daemon
