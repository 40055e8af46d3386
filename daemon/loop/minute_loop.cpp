// MinuteLoop: samples -> minute record -> the minute pipeline (sun, components, doses) ->
// transaction -> snapshot -> alerts, once per UTC minute, with database-outage handling that
// neither loses nor double-counts a minute (storage_backlog.cpp: journal, spill, a lost file).
#include "daemon/loop/minute_loop.hpp"

#include "engine/pipeline/minute_budget.hpp"

#include <date/date.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <variant>

#include "common/units.hpp"
#include "drivers/clock.hpp"
#include "engine/geometry/body_posture.hpp"
#include "engine/sky/derive.hpp"
#include "store/day_replay.hpp"  // local_day_span

namespace uvdose::daemon {
namespace {

using namespace std::chrono;

constexpr auto kMinute = minutes(1);
constexpr std::size_t kRateWindowMinutes = 10;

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


// The station's observer and sky settings: the daemon's minute pipeline (means arrive in W/m2).
pipeline::MinutePipeline make_pipeline(const config::DaemonConfig& c) {
  return pipeline::MinutePipeline(config::station_observer(c.station),
                                  {.unit = sky::IrradianceUnit::wm2, .mu_min = c.sky.mu_min, .albedo = c.sky.albedo,
                                   .diffuse_fraction = c.sky.diffuse_fraction, .ozone_du = c.sky.ozone_du});
}

StorageBacklog::Settings backlog_settings(const config::DaemonConfig& c) {
  return {.database = c.storage.database, .spill_dir = c.storage.spill_dir, .busy_timeout_ms = c.storage.busy_timeout_ms};
}

}  // namespace

MinuteLoop::MinuteLoop(config::DaemonConfig config, drivers::Clock& clock, store::Store& store,
                       exposure::BodyProvider body_provider, SnapshotBox& snapshots, alerts::OutboxWorker* outbox)
    : config_(std::move(config)), clock_(clock), store_(store),
      backlog_(backlog_settings(config_), store_, [this](const store::MinuteCommit& c) { write_minute(c); },
               [this] { return journal_rules(); }),
      body_provider_(std::move(body_provider)),
      snapshots_(snapshots), outbox_(outbox), pipeline_(make_pipeline(config_)), alerts_(store_, outbox_) {
  alerts_.configure(config_.station.name, config_.station.timezone, config_.alerts);
  alerts_.on_alert = [this](const store::AlertRow& a) {
    if (on_alert) on_alert(a);
  };
}

MinuteLoop::~MinuteLoop() {
  for (auto& p : pollers_) p->stop();
}

std::string MinuteLoop::station_day_of(UtcMillis minute) const {
  const auto local = station_zone_->to_local(floor<seconds>(minute));
  return date::format("%F", floor<days>(local));
}

Status MinuteLoop::start_instruments() {
  for (auto& p : pollers_) p->stop();
  pollers_.clear();
  const drivers::StationSun sun = config::station_sun(config_.station);
  for (const auto& ic : config_.instruments) {
    auto instrument = drivers::make_instrument(ic, clock_, sun);
    if (!instrument) return make_error("instrument " + ic.name + ": " + instrument.message());
    const drivers::TemperatureBand band =
        std::visit([](const auto& settings) { return settings.common.temperature_band; }, ic.settings);
    pollers_.push_back(std::make_unique<InstrumentPoller>(std::move(*instrument), clock_,
                                                          static_cast<int>(ic.poll_interval_s), band));
  }
  for (auto& p : pollers_) p->start(next_minute_);
  return Ok{};
}

// Builds every profile of config_ and checks the alert rules against their zones. Nothing of the
// running state is touched until all succeeded: a refused configuration leaves `keep` (the doses
// so far) with the caller, who gives them back.
Status MinuteLoop::build_profiles(std::map<std::string, std::unique_ptr<dose::DoseAccumulator>>& keep) {
  std::vector<ProfileRuntime> built;
  for (const auto& ref : config_.profiles) {
    auto pe = exposure::ProfileExposure::create(ref.profile, body_provider_,
                                                {.direct_table_step_deg = config_.engine.direct_table_step_deg, .sky_model = config_.sky.model});
    if (!pe) return make_error("profile " + ref.name + ": " + pe.message());
    ProfileRuntime rt;
    rt.ref = ref;
    rt.definition = std::make_shared<const profile::Profile>(ref.profile);
    rt.exposure = std::make_unique<exposure::ProfileExposure>(std::move(*pe));
    rt.mesh = std::make_shared<const geometry::Mesh>(rt.exposure->reference_body().mesh());
    rt.map_views = geometry::shipped_posture_views(rt.exposure->reference_posture());
    for (std::size_t i = 0; i < rt.exposure->period_count(); ++i) {
      auto body = rt.exposure->main_body_of_period(i);
      rt.period_meshes.emplace_back(body, &body->mesh());  // shares the posed body, copies nothing
    }
    rt.accumulator = std::make_unique<dose::DoseAccumulator>(rt.exposure->new_accumulator());
    rt.budget_inputs = {config::budget_settings(config_), config_.sky.albedo};
    rt.budget = std::make_unique<dose::DayBudget>(rt.budget_inputs.settings);
    // Alert rules must name zones the body has.
    for (const auto& rule : config_.alerts) {
      if (rule.kind != config::AlertKind::dose || rule.zone == "*") continue;
      if ((rule.profile == "*" || rule.profile == ref.name) && !rt.accumulator->zone_index(rule.zone))
        return make_error(config_.file + ":" + std::to_string(rule.line) + ": alert " + rule.name + ": profile " +
                          ref.name + " has no zone '" + rule.zone + "'");
    }
    built.push_back(std::move(rt));
  }
  // Accepted: kept doses, day and rate bookkeeping of the profiles that stay.
  for (auto& rt : built) {
    auto kept = keep.find(rt.ref.name);
    bool doses_kept = false;
    if (kept != keep.end() && kept->second) {
      if (rt.exposure->check_state(*kept->second)) {
        rt.accumulator = std::move(kept->second);
        doses_kept = true;
      } else {
        spdlog::warn("profile {}: body changed with the new configuration; dose restarts", rt.ref.name);
      }
    }
    for (auto& old : profiles_) {
      if (old.ref.name != rt.ref.name || !doses_kept) continue;
      // The day and the rate windows go on only with the doses they describe, in the same zone.
      if (old.ref.profile.timezone != rt.ref.profile.timezone) continue;
      rt.lane.day = old.lane.day;
      rt.ambient = old.ambient;
      // The day's budget goes on when its inputs did not change; else today's stored minutes
      // make it again with the new ones (as a replay of the day, made with them, sums it).
      if (old.budget_inputs == rt.budget_inputs) {
        rt.budget = std::move(old.budget);
        rt.last_U95_jm2 = std::move(old.last_U95_jm2);
      } else if (rt.lane.day) {
        try {
          rebuild_day_budget(rt, local_day_span(rt.ref.profile, *rt.lane.day).start_utc_s);
        } catch (const store::SqliteError& e) {  // the budget then holds the minutes from here on
          spdlog::warn("profile {}: today's uncertainty budget not rebuilt: {}", rt.ref.name, e.what());
        }
      }
      rt.recent_increment_jm2 = std::move(old.recent_increment_jm2);
      rt.last_total_jm2 = std::move(old.last_total_jm2);
    }
    rt.lane.exposure = rt.exposure.get();
    rt.lane.daily = rt.accumulator.get();
  }
  // The warmer reads the old profiles' tables: it stops (within one ray cast) before they go.
  table_warmer_.reset();
  profiles_ = std::move(built);
  return Ok{};
}

void MinuteLoop::start_table_warmer() {
  table_warmer_.reset();
  if (!config_.engine.warm_direct_tables || config_.engine.direct_table_step_deg <= 0) return;
  std::vector<const exposure::ProfileExposure*> exposures;
  for (const auto& rt : profiles_) exposures.push_back(rt.exposure.get());
  // The station's local day: the warmer plans the sun path to its midnight, then the next day's.
  const TimeZone* zone = station_zone_;
  auto day_end = [zone](sys_seconds minute) {
    const auto local_day = floor<days>(zone->to_local(minute));
    return zone->to_sys(local_day + days{1});
  };
  table_warmer_ = std::make_unique<pipeline::TableWarmer>(pipeline_, std::move(exposures), day_end,
                                                          floor<seconds>(next_minute_));
}

Status MinuteLoop::initialize() {
  const auto station_zone = TimeZone::locate(config_.station.timezone);
  if (!station_zone) return make_error("station.timezone: unknown zone " + config_.station.timezone);
  station_zone_ = *station_zone;
  // Rows of schema 1 were filed by the station's day: say so in the rows, once.
  try {
    if (const auto n = store_.label_legacy_days(config_.station.timezone); n > 0)
      spdlog::info("labelled {} stored row(s) of schema 1 with the station's zone {} (their day's zone)", n,
                   config_.station.timezone);
  } catch (const store::SqliteError& e) {
    return make_error(std::string("database: ") + e.what());
  }
  // The present is taken before the bodies are built (a virtual clock runs meanwhile, and its
  // first minute is the one it was started at).
  const UtcMillis now_minute = floor<minutes>(clock_.now());
  // The profiles before the journals: a journal record is checked against them before import.
  std::map<std::string, std::unique_ptr<dose::DoseAccumulator>> none;
  if (auto s = build_profiles(none); !s) return s;
  // A virtual clock (a demo, a test) resumes after whatever is stored; the system clock's present
  // is the wall's, and rows after it are ahead of the clock: reported, never in the way.
  virtual_clock_ = dynamic_cast<const drivers::SimulatedClock*>(&clock_) != nullptr;
  // Minutes an earlier run could only journal go in first: they come before anything new.
  if (auto s = backlog_.import_journals_at_start(); !s) return s;
  next_minute_ = now_minute;
  std::optional<std::int64_t> last;
  try {
    last = store_.last_minute_before(to_unix_whole_seconds(now_minute));
    if (virtual_clock_) {
      last = store_.last_minute_utc_s();
      if (last && UtcMillis(seconds(*last)) + kMinute > next_minute_) next_minute_ = UtcMillis(seconds(*last)) + kMinute;
    }
  } catch (const store::SqliteError& e) {
    return make_error(std::string("database: ") + e.what());
  }
  present_at_start_utc_s_ = to_unix_whole_seconds(next_minute_);
  if (last) stored_through_utc_s_ = *last;
  refresh_ahead_of_clock(present_at_start_utc_s_);

  restore_states();
  replay_stored_minutes();
  if (last) backfill_missing(next_minute_);
  publish_start_snapshot();
  start_table_warmer();
  spdlog::info("minute loop ready: {} instrument(s), {} profile(s), first minute {}", config_.instruments.size(), profiles_.size(),
               format_iso8601(next_minute_));
  return Ok{};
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
  if (auto s = build_profiles(keep); !s) {
    spdlog::error("reload rejected: {}; keeping the previous configuration", s.message());
    // build_profiles took nothing: every accumulator goes back to the profile it came from.
    config_ = std::move(previous);
    for (auto& rt : profiles_) rt.accumulator = std::move(keep[rt.ref.name]);
    return;
  }
  pipeline_ = make_pipeline(config_);
  backlog_.configure(backlog_settings(config_));
  alerts_.configure(config_.station.name, config_.station.timezone, config_.alerts);
  if (polling_) {
    if (auto s = start_instruments(); !s) spdlog::error("reload: {}", s.message());
  }
  if (outbox_) outbox_->set_targets(config_.targets);
  start_table_warmer();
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
  if (table_warmer_) table_warmer_->follow(floor<seconds>(next_minute_));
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
  row.minute_utc_s = to_unix_whole_seconds(minute);

  RoleMean role[4];  // global, diffuse, direct_normal, reflected
  int slots = 0, samples = 0;
  bool fault = false, temperature_out = false, calibration_out = false;
  for (auto& p : pollers_) {
    slots += static_cast<int>(kMinute / p->interval());
    for (auto& sr : p->take(minute, minute + kMinute)) {
      const auto& r = sr.reading;
      bool sample_used = false;
      temperature_out = temperature_out || r.temperature_out_of_band;
      for (const auto& ch : r.channels) {
        calibration_out = calibration_out || ch.calibration_out_of_range;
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

  const pipeline::PreparedMinute prepared = complete_row(row, samples > 0);
  row.flags |= (fault ? kLoopFlagInstrumentFault : 0u) | (temperature_out ? kLoopFlagTemperatureOutOfBand : 0u) |
               (samples > 0 && samples < slots ? kLoopFlagPartialSamples : 0u) |
               (calibration_out ? kLoopFlagCalibrationOutOfRange : 0u);
  if (row.status == store::MinuteStatus::missing) ++minutes_missing_;
  if (row.flags & sky::kFlagClosure) ++minutes_closure_failed_;
  if (row.flags & sky::kFlagDirectCapped) ++minutes_direct_capped_;

  fill_gap_before(row, commit_row);
  add_to_profiles(row, prepared, commit_row);
  // `row` lives inside commit_row, which commit() takes by move: readers get a copy made before,
  // or they would see the moved-from strings (an empty status on the dashboard and in the API).
  const store::MinuteRow published = row;
  backlog_.commit(std::move(commit_row));
  if (backlog_.database_writable()) refresh_ahead_of_clock(published.minute_utc_s + 60);
  if (published.minute_utc_s % 3600 == 0 && backlog_.database_writable()) {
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
  reports_.after_minute(store_, config_, published.minute_utc_s);
  // The loop is alive even while the database refuses writes: keep the watchdog fed, or systemd
  // would restart us and lose the minutes held in memory.
  if (on_iteration) on_iteration(*snapshots_.load());
}

pipeline::PreparedMinute MinuteLoop::complete_row(store::MinuteRow& row, bool has_samples) const {
  pipeline::MinuteRecord record;
  record.minute_start_utc = sys_seconds(seconds(row.minute_utc_s));
  record.measured = {row.global_wm2, row.diffuse_wm2, row.direct_normal_wm2, row.reflected_wm2};
  record.has_samples = has_samples;
  const pipeline::PreparedMinute p = pipeline_.prepare(record);
  fill_minute_row(row, p);
  return p;
}

void MinuteLoop::add_to_profiles(const store::MinuteRow& row, const pipeline::PreparedMinute& minute,
                                 store::MinuteCommit& commit) {
  for (auto& rt : profiles_) {
    // The pipeline turns the profile's day at its own local midnight; the rate windows go with it.
    const auto step = pipeline::MinutePipeline::add(rt.lane, minute, [&](const pipeline::ProfileLane&, date::local_days) {
      rt.last_total_jm2.clear();
      rt.recent_increment_jm2.clear();
      rt.ambient.reset();
      rt.budget->reset();
      rt.last_U95_jm2.clear();
    });
    rt.last_outcome = step.outcome;
    rt.ambient.add_minute(pipeline::horizontal_global_wm2(minute), step.outcome.dosed);
    pipeline::add_to_day_budget(*rt.budget, minute, rt.ref.profile, step.outcome.period, rt.budget_inputs.station_albedo);
    const std::string day = pipeline::day_text(step.day);
    const std::string& zone_name = rt.ref.profile.timezone;
    for (const auto& z : rt.accumulator->all_zone_doses()) {
      const double total = z.mean.total_jm2();
      const dose::ZoneUncertainty u = rt.budget->zone(z.mean);
      commit.doses.push_back(store::DoseRow{rt.ref.name, z.zone, day, z.mean.direct_jm2, z.mean.diffuse_jm2,
                                            z.mean.reflected_jm2, total, z.max_total_jm2, zone_name,
                                            rt.ambient.outdoor_jm2(), rt.ambient.all_day_jm2(), u.u_jm2(), u.U95_jm2()});
      auto& window = rt.recent_increment_jm2[z.zone];
      const double previous = rt.last_total_jm2.count(z.zone) ? rt.last_total_jm2[z.zone] : 0.0;
      window.push_back(total - previous);
      if (window.size() > kRateWindowMinutes) window.pop_front();
      rt.last_total_jm2[z.zone] = total;
      rt.last_U95_jm2[z.zone] = u.U95_jm2();
    }
    // A checkpoint every state_checkpoint_min minutes, not every minute: a state is the whole
    // per-vertex sum (MBs at fine resolutions) while a restart replays the few stored minutes
    // after the checkpoint through the same code, to the same bits.
    const bool due = row.minute_utc_s - rt.saved_minute_utc_s >= 60LL * config_.storage.state_checkpoint_min;
    if (due && rt.accumulator->additions() != rt.saved_additions) {
      rt.saved_minute_utc_s = row.minute_utc_s;
      commit.states.push_back(store::StateRow{rt.ref.name, day, row.minute_utc_s, rt.accumulator->serialize(), zone_name});
      rt.saved_additions = rt.accumulator->additions();
    }
  }
}

void MinuteLoop::evaluate_alerts(const store::MinuteRow& row) {
  std::vector<alerts::ProfileDoses> doses;
  doses.reserve(profiles_.size());
  for (const auto& rt : profiles_)
    doses.push_back({rt.ref.name, rt.ref.profile.skin_type, rt.local_day(), rt.ref.profile.timezone, &rt.last_total_jm2,
                     rt.ambient.outdoor_jm2(), &rt.last_U95_jm2});
  alerts_.evaluate(row, station_day_of(UtcMillis(seconds(row.minute_utc_s))), doses);
}

}  // namespace uvdose::daemon
