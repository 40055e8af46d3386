// Dose and UVI alert rules: threshold crossing, once per local day, hysteresis, and the stored
// alert with its outbox rows (idempotency keys name station, rule, profile, zone, day, target).
#include "daemon/alerts/alert_rules.hpp"

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>

#include "common/time.hpp"
#include "engine/dose/accumulator.hpp"
#include "engine/dose/ambient_dose.hpp"

namespace uvdose::alerts {

void AlertRules::configure(std::string station_name, std::string station_timezone, std::vector<config::AlertRule> rules) {
  station_name_ = std::move(station_name);
  station_timezone_ = std::move(station_timezone);
  rules_ = std::move(rules);
  // UVI states of rules that no longer exist would never clear.
  std::erase_if(uvi_high_, [&](const std::string& name) {
    return std::none_of(rules_.begin(), rules_.end(), [&](const config::AlertRule& r) { return r.name == name; });
  });
}

bool AlertRules::listed(const std::string& rule, const std::string& profile, const std::string& zone) const {
  return std::any_of(active_.begin(), active_.end(),
                     [&](const store::AlertRow& a) { return a.rule == rule && a.profile == profile && a.zone == zone; });
}

void AlertRules::fire(const config::AlertRule& rule, store::AlertRow a, std::int64_t minute_utc_s) {
  try {
    store::Transaction t(store_.connection());
    auto id = store_.insert_alert(a);
    if (!id) return;  // fired already that day (before a restart, say)
    a.id = *id;
    nlohmann::json payload = {{"alert_id", a.id},
                              {"station", station_name_},
                              {"rule", a.rule},
                              {"kind", a.kind},
                              {"profile", a.profile},
                              {"zone", a.zone},
                              {"local_day", a.local_day},
                              {"timezone", a.timezone},
                              {"minute", format_iso8601(UtcMillis(std::chrono::seconds(minute_utc_s)))},
                              {"value", a.value},
                              {"threshold", a.threshold},
                              // null: no budget for this kind of value (a UV index)
                              {"U95", a.U95 ? nlohmann::json(*a.U95) : nlohmann::json(nullptr)},
                              {"on", a.on_upper ? "upper" : "value"},
                              {"unit", a.kind == "uvi" ? "uvi" : "J/m2"},
                              {"message", a.message}};
    for (const auto& action : rule.actions) {
      if (action == "log") continue;
      store::OutboxRow o;
      o.alert_id = a.id;
      o.target = action;
      o.payload = payload.dump();
      o.idempotency_key = "uvdose:" + station_name_ + ":" + a.rule + ":" + a.profile + ":" + a.zone + ":" + a.local_day + ":" + action;
      o.next_attempt_utc_ms = 0;
      store_.enqueue_notification(o);
    }
    t.commit();
  } catch (const store::SqliteError& e) {
    // Said once per alert (it is retried every minute while the database refuses), with what
    // fired, so the log carries the alert itself even when the database cannot.
    const std::string key = a.rule + "\x1f" + a.profile + "\x1f" + a.zone + "\x1f" + a.local_day;
    if (unstored_.insert(key).second)
      spdlog::error("ALERT {} (profile '{}', zone '{}'): {}; not stored yet ({}), retried every minute", rule.name,
                    a.profile, a.zone, a.message, e.what());
    return;
  }
  unstored_.erase(a.rule + "\x1f" + a.profile + "\x1f" + a.zone + "\x1f" + a.local_day);
  ++fired_total_;
  active_.push_back(a);
  spdlog::warn("ALERT {}: {}", rule.name, a.message);
  if (outbox_) outbox_->wake();
  if (on_alert) on_alert(a);
}

void AlertRules::evaluate(const store::MinuteRow& row, const std::string& station_day,
                          std::span<const ProfileDoses> profiles) {
  // An alert stays active for the rest of its own local day: the station's for UVI, the
  // profile's for doses (a profile in another zone turns its day at another instant).
  std::map<std::string, std::string> profile_day;
  for (const auto& p : profiles) profile_day[p.name] = p.local_day;
  std::erase_if(active_, [&](const store::AlertRow& a) {
    if (a.kind == "uvi") return a.local_day != station_day;
    auto it = profile_day.find(a.profile);
    return it == profile_day.end() || it->second != a.local_day;
  });

  for (const auto& rule : rules_) {
    if (rule.kind == config::AlertKind::uvi) {
      if (!row.uvi) continue;
      if (*row.uvi >= rule.threshold && !uvi_high_.contains(rule.name)) {
        uvi_high_.insert(rule.name);
        char msg[160];
        std::snprintf(msg, sizeof msg, "UV index %.1f reached %.1f at %s", *row.uvi, rule.threshold, station_name_.c_str());
        store::AlertRow a;
        a.time_utc_s = row.minute_utc_s;
        a.rule = rule.name;
        a.local_day = station_day;
        a.timezone = station_timezone_;
        a.kind = "uvi";
        a.value = *row.uvi;
        a.threshold = rule.threshold;
        a.message = msg;
        fire(rule, std::move(a), row.minute_utc_s);
      } else if (*row.uvi < rule.clear_below && uvi_high_.erase(rule.name)) {
        std::erase_if(active_, [&](const store::AlertRow& a) { return a.rule == rule.name; });
      }
      continue;
    }
    for (const auto& p : profiles) {
      if (rule.profile != "*" && rule.profile != p.name) continue;
      if (!p.zone_total_jm2) continue;
      const bool ratio_rule = rule.unit == config::DoseUnit::ratio;
      // No outdoor ambient yet (night, indoors so far): no ratio to compare.
      if (ratio_rule && !dose::exposure_ratio(0, p.ambient_outdoor_jm2)) continue;
      const double threshold = config::threshold_jm2(rule, p.skin_type, p.ambient_outdoor_jm2);
      for (const auto& [zone, total] : *p.zone_total_jm2) {
        if (rule.zone != "*" && rule.zone != zone) continue;
        double U95 = 0;
        if (p.zone_U95_jm2)
          if (auto it = p.zone_U95_jm2->find(zone); it != p.zone_U95_jm2->end()) U95 = it->second;
        const bool upper = rule.on == config::AlertRule::On::upper;
        if ((upper ? total + U95 : total) < threshold || listed(rule.name, p.name, zone)) continue;
        char msg[260];
        const char* reached = upper && total < threshold ? "may have reached (upper bound)" : "reached";
        if (ratio_rule)
          std::snprintf(msg, sizeof msg,
                        "%s: %s %s exposure ratio %.2f (+- %.2f U95; threshold %.2f: %.0f J/m2 of %.0f J/m2 ambient outdoors)",
                        p.name.c_str(), zone.c_str(), reached, total / p.ambient_outdoor_jm2, U95 / p.ambient_outdoor_jm2,
                        rule.threshold, total, p.ambient_outdoor_jm2);
        else
          std::snprintf(msg, sizeof msg, "%s: %s %s %.0f J/m2 (+- %.0f J/m2 U95, %.2f SED, threshold %.0f J/m2)", p.name.c_str(),
                        zone.c_str(), reached, total, U95, dose::jm2_to_sed(total), threshold);
        store::AlertRow a;
        a.time_utc_s = row.minute_utc_s;
        a.rule = rule.name;
        a.profile = p.name;
        a.zone = zone;
        a.local_day = p.local_day;
        a.timezone = p.timezone;
        a.kind = "dose";
        // A ratio rule's alert is in its own unit: the ratio reached and the ratio asked for (U95 too).
        a.value = ratio_rule ? total / p.ambient_outdoor_jm2 : total;
        a.U95 = ratio_rule ? U95 / p.ambient_outdoor_jm2 : U95;
        a.on_upper = upper;
        a.threshold = ratio_rule ? rule.threshold : threshold;
        a.message = msg;
        fire(rule, a, row.minute_utc_s);
        // A rule already fired that day before a restart: remember it without firing again.
        if (listed(rule.name, p.name, zone)) continue;
        try {
          if (store_.alert_exists(rule.name, p.name, zone, p.local_day)) active_.push_back(a);
        } catch (const store::SqliteError&) {
          // The database is failing; the next minute asks again.
        }
      }
    }
  }
}

}  // namespace uvdose::alerts
