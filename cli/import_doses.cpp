// store_imported_doses: per profile, per local day of the imported span, a replay to the day's
// end and its zone doses as daily_dose rows (the loop's DoseRow of a day's last minute).
#include "cli/import_doses.hpp"

#include <chrono>

#include "store/day_replay.hpp"
#include "engine/exposure/mannequin_provider.hpp"

namespace uvdose::cli {

Result<ImportedDoses> store_imported_doses(store::Store& db, const config::DaemonConfig& config, std::int64_t from_utc_s,
                                           std::int64_t to_utc_s, std::ostream& out) {
  auto provider = exposure::mannequin_body_provider(config::body_settings(config));
  if (!provider) return make_error(config.file + ": " + provider.message());
  ImportedDoses total;
  for (const auto& ref : config.profiles) {
    // With the loop's budget inputs: an imported day's rows carry the U95 uvdosed would have stored.
    auto replay = daemon::DayReplay::create(ref.profile, *provider, config.engine.direct_table_step_deg, config.sky.model,
                                            pipeline::BudgetInputs{config::budget_settings(config), config.sky.albedo});
    if (!replay) return make_error(ref.path + ": " + replay.message());
    const auto& prof = ref.profile;
    const auto first = prof.local_day(std::chrono::sys_seconds(std::chrono::seconds(from_utc_s)));
    const auto last = prof.local_day(std::chrono::sys_seconds(std::chrono::seconds(to_utc_s)));
    ImportedDoses mine;
    try {
      for (auto day = first; day <= last; day += date::days(1)) {
        const std::string text = pipeline::day_text(day);
        if (db.has_doses(ref.name, text)) {
          ++mine.days_kept;
          continue;
        }
        const auto point = (*replay)->advance_to(db, day, daemon::local_day_span(prof, day).end_utc_s);
        if (point.minutes_added == 0) continue;  // nothing stored that day
        std::vector<store::DoseRow> rows;
        for (const auto& z : (*replay)->doses().all_zone_doses()) {
          const dose::ZoneUncertainty u = (*replay)->budget()->zone(z.mean);
          rows.push_back({ref.name, z.zone, text, z.mean.direct_jm2, z.mean.diffuse_jm2, z.mean.reflected_jm2,
                          z.mean.total_jm2(), z.max_total_jm2, prof.timezone, (*replay)->ambient().outdoor_jm2(),
                          (*replay)->ambient().all_day_jm2(), u.u_jm2(), u.U95_jm2()});
        }
        mine.rows += db.import_doses(rows);
        ++mine.days_written;
      }
    } catch (const store::SqliteError& e) {
      return make_error(std::string("storing the doses of profile ") + ref.name + ": " + e.what());
    }
    out << "Profile " << ref.name << ": zone doses of " << mine.days_written << " day(s) stored";
    if (mine.days_kept) out << ", " << mine.days_kept << " day(s) already had theirs (kept)";
    out << "\n";
    total.days_written += mine.days_written;
    total.days_kept += mine.days_kept;
    total.rows += mine.rows;
  }
  return total;
}

}  // namespace uvdose::cli
