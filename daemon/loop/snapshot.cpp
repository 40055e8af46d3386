// The loop's picture of a minute for readers: station, instruments, each profile's doses with
// thresholds and time to reach them, alerts, and loop health (built by the loop, published
// atomically); and before the first minute, the picture of the configuration alone.
#include "daemon/loop/minute_loop.hpp"

#include <algorithm>

#include "drivers/clock.hpp"
#include "engine/render/colormap.hpp"  // default_scale_max

namespace uvdose::daemon {
namespace {

// What a snapshot says of the station and its clock: the same before and after the first minute.
void fill_station(Snapshot& s, const config::DaemonConfig& config, const drivers::Clock& clock) {
  s.station_name = config.station.name;
  s.latitude_deg = config.station.latitude_deg;
  s.longitude_deg = config.station.longitude_deg;
  s.elevation_m = config.station.elevation_m;
  s.timezone = config.station.timezone;
  if (const auto* sim = dynamic_cast<const drivers::SimulatedClock*>(&clock)) {
    s.clock_virtual = true;
    s.clock_speed = sim->speed();
  }
  for (const auto& rule : config.alerts)
    if (rule.until == config::AlertLifetime::acknowledged) s.sticky_alert_rules.push_back(rule.name);
  s.direct_table_step_deg = config.engine.direct_table_step_deg;
  s.sky_model = config.sky.model;  // the replays' sky, the loop's
  s.budget_inputs = {config::budget_settings(config), config.sky.albedo};  // and their budget's
}

}  // namespace

void MinuteLoop::publish_start_snapshot() {
  // Published once the bodies are built, before the HTTP server starts: no reader ever sees a
  // snapshot without the station's zone, the clock's kind or the configured profiles.
  auto s = std::make_shared<Snapshot>();
  fill_station(*s, config_, clock_);
  s->started_at = started_at_;
  s->next_minute_utc_s = to_unix_whole_seconds(next_minute_);
  s->station_day = station_day_of(next_minute_);
  const std::chrono::sys_seconds next{std::chrono::seconds(s->next_minute_utc_s)};
  for (const auto& rt : profiles_) {
    ProfileSnapshot ps;
    ps.name = rt.ref.name;
    ps.description = rt.ref.profile.description;
    // The profile's day of the minute to come (its own zone), as the first minute will say.
    ps.local_day = pipeline::day_text(rt.definition->local_day(next));
    ps.timezone = rt.ref.profile.timezone;
    ps.definition = rt.definition;
    ps.skin_type = rt.ref.profile.skin_type;
    ps.med_jm2 = dose::skin_type_med_jm2(ps.skin_type);
    ps.map_scale_max_jm2 = ps.med_jm2;  // the scale of a day without dose: one MED
    ps.posture = "reference";
    ps.map_views = rt.map_views;
    s->profiles.push_back(std::move(ps));
  }
  snapshots_.publish(std::move(s));
}

void MinuteLoop::publish_snapshot(const store::MinuteRow& row, double loop_s) {
  auto s = std::make_shared<Snapshot>();
  fill_station(*s, config_, clock_);
  s->station_day = station_day_of(UtcMillis(std::chrono::seconds(row.minute_utc_s)));
  s->started_at = started_at_;
  s->next_minute_utc_s = row.minute_utc_s + 60;
  s->minute = row;
  for (auto& p : pollers_) s->instruments.push_back(p->health());
  for (auto& rt : profiles_) {
    ProfileSnapshot ps;
    ps.name = rt.ref.name;
    ps.description = rt.ref.profile.description;
    ps.local_day = rt.local_day();
    ps.timezone = rt.ref.profile.timezone;
    ps.definition = rt.definition;
    ps.skin_type = rt.ref.profile.skin_type;
    ps.med_jm2 = dose::skin_type_med_jm2(ps.skin_type);
    ps.outdoors = rt.last_outcome.period.has_value();
    if (ps.outdoors) ps.period = rt.ref.profile.periods[*rt.last_outcome.period].name;
    ps.ambient_outdoor_jm2 = rt.ambient.outdoor_jm2();
    ps.ambient_day_jm2 = rt.ambient.all_day_jm2();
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
      zs.exposure_ratio = dose::exposure_ratio(zs.total_jm2, ps.ambient_outdoor_jm2);
      if (auto u = rt.last_U95_jm2.find(z.zone); u != rt.last_U95_jm2.end()) zs.U95_jm2 = u->second;
      const auto& window = rt.recent_increment_jm2[z.zone];
      double sum = 0;
      for (double v : window) sum += v;
      zs.rate_jm2_per_min = window.empty() ? 0 : sum / static_cast<double>(window.size());
      for (const auto& rule : config_.alerts) {
        if (rule.kind != config::AlertKind::dose) continue;
        if ((rule.profile != "*" && rule.profile != ps.name) || (rule.zone != "*" && rule.zone != zs.zone)) continue;
        ZoneSnapshot::Threshold t;
        t.rule = rule.name;
        t.threshold_jm2 = config::threshold_jm2(rule, ps.skin_type, ps.ambient_outdoor_jm2);
        const bool ratio_rule = rule.unit == config::DoseUnit::ratio;
        t.reached = ratio_rule ? zs.exposure_ratio && *zs.exposure_ratio >= rule.threshold : zs.total_jm2 >= t.threshold_jm2;
        // A ratio's threshold moves with the ambient: no time to reach it at the current rate.
        if (!t.reached && !ratio_rule && zs.rate_jm2_per_min > 0) t.minutes_to_threshold = (t.threshold_jm2 - zs.total_jm2) / zs.rate_jm2_per_min;
        zs.thresholds.push_back(t);
      }
      ps.zones.push_back(std::move(zs));
    }
    auto vertex = std::make_shared<std::vector<double>>(rt.accumulator->vertex_count());
    for (std::size_t v = 0; v < vertex->size(); ++v) (*vertex)[v] = rt.accumulator->vertex_doses(v).total_jm2();
    // The scale of the maps and the viewer: the day's hottest vertex, but at least the skin type's
    // MED, so that a morning's small doses do not look alarming.
    ps.map_scale_max_jm2 = std::max(render::default_scale_max(*vertex), ps.med_jm2);
    ps.vertex_total_jm2 = std::move(vertex);
    ps.mesh = rt.mesh;
    ps.map_views = rt.map_views;
    const bool posed = rt.last_outcome.period && *rt.last_outcome.period < rt.period_meshes.size();
    ps.posed_mesh = posed ? rt.period_meshes[*rt.last_outcome.period] : rt.mesh;
    ps.posture = posed ? ps.period : "reference";
    ps.period_meshes = rt.period_meshes;
    s->profiles.push_back(std::move(ps));
  }
  s->active_alerts = alerts_.active();
  const auto storage = backlog_.update_alert(row.minute_utc_s, ahead_of_clock_, config_.station.timezone);
  if (storage.alert) {
    s->active_alerts.insert(s->active_alerts.begin(), *storage.alert);
    if (storage.raised && on_alert) on_alert(*storage.alert);
  }
  s->minutes_processed = minutes_processed_;
  s->minutes_missing = minutes_missing_;
  s->minutes_closure_failed = minutes_closure_failed_;
  s->minutes_direct_capped = minutes_direct_capped_;
  s->alerts_total = alerts_.fired_total();
  backlog_.describe(*s);
  s->ahead_of_clock_minutes = static_cast<std::uint64_t>(ahead_of_clock_.minutes);
  s->ahead_of_clock_first_utc_s = ahead_of_clock_.first_utc_s;
  s->ahead_of_clock_last_utc_s = ahead_of_clock_.last_utc_s;
  s->minutes_superseded = minutes_superseded_;
  for (std::size_t b = 0; b < Snapshot::kLoopBucketsS.size(); ++b)
    if (loop_s <= Snapshot::kLoopBucketsS[b]) ++loop_buckets_[b];
  ++loop_count_;
  loop_sum_s_ += loop_s;
  s->loop_duration_bucket_counts = loop_buckets_;
  s->loop_duration_count = loop_count_;
  s->loop_duration_sum_s = loop_sum_s_;
  snapshots_.publish(std::move(s));
}

}  // namespace uvdose::daemon
