// `uvdose expose` job: minute records (archive files through daemon/archive's readers and merge,
// or uvdosed's stored minutes) -> the minute pipeline (engine/pipeline, as uvdosed) -> per-zone
// daily doses (CSV, JSON), final state, the optional long-period report, and a summary table.
// Streams: memory does not grow with the number of records.
#include "expose/expose_job.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "archive/input_file.hpp"
#include "expose/archive_options.hpp"
#include "expose/expose_report.hpp"
#include "expose/expose_uncertainty.hpp"
#include "station/station_config.hpp"
#include "store/minute_row.hpp"
#include "store/store.hpp"
#include "common/time.hpp"
#include "common/units.hpp"
#include "engine/profile/profile.hpp"
#include "engine/visibility/sky_sampling.hpp"
#include "engine/pipeline/minute_budget.hpp"
#include "engine/pipeline/minute_pipeline.hpp"

namespace uvdose::cli {
namespace {

using namespace std::chrono;

struct Counters {
  long records = 0, outdoors = 0, missing = 0, invalid = 0, out_of_range = 0, clipped = 0, low_sun = 0, diffuse_modelled = 0;
  long closure = 0, direct_capped = 0;  // G != D + B cos z (B re-derived); B above its clear-sky bound
  std::string first_out_of_range;  // where the first one was, for the warning
  archive::GapCounter gaps;        // runs of minutes with no record between two records
  bool split_measured = false;     // some minute had diffuse or direct normal
};

// One minute of the run, from archive files or from the database, and where it came from.
struct SourceMinute {
  pipeline::PreparedMinute prepared;
  const std::string* file = nullptr;
  long line = 0;  // 0: a stored minute (file is then the database)
  bool split_measured = false;
  std::string where() const {
    return line > 0 ? *file + ":" + std::to_string(line)
                    : *file + ": minute " + format_iso8601(prepared.minute_start_utc);
  }
};

// The minutes of the run, in time order. The archive files go through their readers, the minute
// grid and the merge, then the minute pipeline's prepare (sun and components); the database's
// minutes are as uvdosed stored them (sun, components and flags).
class MinuteSource {
 public:
  virtual ~MinuteSource() = default;
  virtual Result<std::optional<SourceMinute>> next() = 0;
  virtual std::uint64_t total_bytes() const { return 0; }
  virtual std::uint64_t bytes_read() const { return 0; }
  virtual std::string name() const = 0;
};

class ArchiveSource final : public MinuteSource {
 public:
  ArchiveSource(std::unique_ptr<archive::ArchiveMerge> merge, pipeline::MinutePipeline pipeline, bool use_file_sun, std::string name)
      : merge_(std::move(merge)), pipeline_(std::move(pipeline)), use_file_sun_(use_file_sun), name_(std::move(name)) {}
  Result<std::optional<SourceMinute>> next() override {
    auto m = merge_->next();
    if (!m) return m.error();
    if (!*m) return std::optional<SourceMinute>{};
    const archive::MergedMinute& minute = **m;
    pipeline::MinuteRecord record{minute.start_utc, minute.measured, true, std::nullopt};
    if (use_file_sun_) record.given_sun = minute.sun;
    const bool split = minute.measured.diffuse.has_value() || minute.measured.direct_normal.has_value();
    return std::optional<SourceMinute>(SourceMinute{pipeline_.prepare(record), minute.file, minute.line, split});
  }
  std::uint64_t total_bytes() const override { return merge_->total_bytes(); }
  std::uint64_t bytes_read() const override { return merge_->bytes_read(); }
  std::string name() const override { return name_; }
  const archive::ArchiveSummary& summary() const { return merge_->summary(); }

 private:
  std::unique_ptr<archive::ArchiveMerge> merge_;
  pipeline::MinutePipeline pipeline_;
  bool use_file_sun_;
  std::string name_;
};

class DatabaseSource final : public MinuteSource {
 public:
  DatabaseSource(store::Store db, std::string path, archive::ArchiveMerge::Period period)
      : db_(std::move(db)), path_(std::move(path)), period_(period) {
    from_s_ = period.from ? to_unix_whole_seconds(*period.from) : std::numeric_limits<std::int64_t>::min() / 2;
    to_s_ = period.to ? to_unix_whole_seconds(*period.to) : std::numeric_limits<std::int64_t>::max() / 2;
  }
  Result<std::optional<SourceMinute>> next() override {
    if (at_ == page_.size()) {
      // Pages by key, not by offset: each page is an index range scan however deep the run is.
      try {
        page_ = db_.minutes(from_s_, to_s_, 10000);
      } catch (const store::SqliteError& e) {
        return make_error(path_ + ": " + e.what());
      }
      at_ = 0;
      if (page_.empty()) return std::optional<SourceMinute>{};
      from_s_ = page_.back().minute_utc_s + 1;
    }
    const store::MinuteRow& row = page_[at_++];
    const bool split = row.diffuse_wm2.has_value() || row.direct_normal_wm2.has_value();
    return std::optional<SourceMinute>(SourceMinute{daemon::stored_prepared_minute(row), &path_, 0, split});
  }
  std::string name() const override { return path_; }

 private:
  store::Store db_;
  std::string path_;
  archive::ArchiveMerge::Period period_;
  std::int64_t from_s_, to_s_;
  std::vector<store::MinuteRow> page_;
  std::size_t at_ = 0;
};

// The options that no flag parser checks for NaN: explicit, finite bounds (issue 13 item 9).
Status check_options(const ExposeOptions& opt) {
  auto outside = [](const char* option, double v, double lo, double hi, const char* why) {
    return make_error(fmt::format("{}: {} is outside [{}, {}]{}", option, v, lo, hi, why));
  };
  auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  if (!in(opt.mu_min, sky::kMuMinLowest, sky::kMuMinHighest))
    return outside("--mu-min", opt.mu_min, sky::kMuMinLowest, sky::kMuMinHighest, " (the range uvdosed's mu_min takes)");
  if (!in(opt.albedo, 0.0, 1.0)) return outside("--albedo", opt.albedo, 0.0, 1.0, "");
  if (!in(opt.ozone_du, 100.0, 700.0)) return outside("--ozone-du", opt.ozone_du, 100.0, 700.0, " (as uvdosed's [sky] ozone_du)");
  if (opt.diffuse_fraction && !in(*opt.diffuse_fraction, 0.0, 1.0))
    return outside("--diffuse-fraction", *opt.diffuse_fraction, 0.0, 1.0, "");
  if (!in(opt.direct_table_step_deg, 0.0, 10.0)) return outside("--direct-table-step", opt.direct_table_step_deg, 0.0, 10.0, "");
  if (opt.uncertainty_runs < 0 || opt.uncertainty_runs > 100000)
    return outside("--uncertainty-runs", opt.uncertainty_runs, 0, 100000, "");
  // One run has no spread: its interval would be 0 wide and read as "no uncertainty".
  if (opt.uncertainty_runs == 1)
    return make_error("--uncertainty-runs: 1 run gives no spread; give 0 (no Monte Carlo check) or at least 2");
  return Ok{};
}

class Progress {
 public:
  Progress(std::ostream& err, bool enabled, std::uintmax_t total_bytes)
      : err_(err), enabled_(enabled && total_bytes > 0), total_(total_bytes) {}
  void advance(std::uintmax_t bytes_done, long records) {
    if (!enabled_) return;
    done_ = bytes_done;
    const int percent = static_cast<int>(std::min<std::uintmax_t>(100, done_ * 100 / total_));
    if (percent == shown_) return;
    shown_ = percent;
    const int bar = percent * 40 / 100;
    err_ << '\r' << '[' << std::string(bar, '=') << std::string(40 - bar, ' ') << "] " << percent << "%  " << records
         << " records" << std::flush;
  }
  void finish() {
    if (enabled_ && shown_ >= 0) err_ << '\n';
  }

 private:
  std::ostream& err_;
  bool enabled_;
  std::uintmax_t total_, done_ = 0;
  int shown_ = -1;
};

}  // namespace

int run_expose(const ExposeOptions& opt, const ExposeDependencies& deps, std::ostream& out, std::ostream& err) {
  auto fail = [&](const std::string& message) {
    err << "uvdose expose: " << message << "\n";
    return 1;
  };
  if (auto s = check_options(opt); !s) return fail(s.message());
  auto clock = profile_clock(opt.station_path, opt.reader.time_zone, opt.profile_time_zone);
  if (!clock) return fail(clock.message());
  auto budget_settings = uncertainty_settings(opt.station_path, opt.uncertainty,
                                              {opt.calibration_uncertainty_pct, opt.cosine_error_pct, opt.albedo_uncertainty});
  if (!budget_settings) return fail(budget_settings.message());
  auto loaded = profile::load_profile(opt.profile_path, *clock);
  if (!loaded) return fail(loaded.message());
  const int skin_type = loaded->skin_type;
  const exposure::ExposureOptions exposure_options{.zones_read = opt.zones, .report_increments = false,
                                                   .direct_table_step_deg = opt.direct_table_step_deg, .sky_model = opt.sky_model};
  // The Monte Carlo check builds its bodies again per run: from this cache, not from scratch.
  const exposure::BodyProvider bodies = exposure::caching_provider(deps.bodies);
  auto created = exposure::ProfileExposure::create(std::move(loaded.value()), bodies, exposure_options);
  if (!created) return fail(created.message());
  exposure::ProfileExposure& pe = *created;
  const profile::Profile& prof = pe.profile();

  std::error_code ec;
  std::filesystem::create_directories(opt.out_dir, ec);
  if (ec) return fail(opt.out_dir + ": cannot create the output directory: " + ec.message());
  const std::filesystem::path dir(opt.out_dir);

  // The minutes: the database's, or the archive files' through their readers.
  std::unique_ptr<MinuteSource> source;
  const ArchiveSource* archive_source = nullptr;
  const sky::DeriveOptions derive{.unit = sky::IrradianceUnit::wm2, .mu_min = opt.mu_min, .albedo = opt.albedo,
                                  .diffuse_fraction = opt.diffuse_fraction, .ozone_du = opt.ozone_du};  // the readers convert to W/m2
  if (!opt.database_path.empty()) {
    auto db = store::Store::open_read_only(opt.database_path);
    if (!db) return fail(db.message());
    try {
      if (const int v = db->schema_version(); v < 1 || v > store::kSchemaVersion)
        return fail("database " + opt.database_path + ": schema version " + std::to_string(v) + " is not one this uvdose reads");
    } catch (const store::SqliteError& e) {
      return fail("database " + opt.database_path + ": " + e.what());
    }
    source = std::make_unique<DatabaseSource>(std::move(*db), opt.database_path, opt.period);
  } else {
    archive::ReaderOptions ro = opt.reader;
    ro.unit = opt.unit;
    ro.use_file_sun = opt.use_file_sun;
    if (!ro.time_is_end && ro.format == archive::Format::csv) ro.time_is_end = opt.time_is_end;
    std::vector<std::string> files;
    if (opt.inputs.empty()) {
      files.push_back(opt.irradiance_path);
    } else {
      auto expanded = archive::expand_inputs(opt.inputs, archive::format_has_nested_directories(ro.format));
      if (!expanded) return fail(expanded.message());
      files = std::move(*expanded);
    }
    auto merge = archive::ArchiveMerge::open(files, ro, opt.period);
    if (!merge) return fail(merge.message());
    // The sun from the file (--use-file-sun; an InExEs file's own when no --station places it).
    const bool file_sun = opt.use_file_sun || (ro.format == archive::Format::inexes && opt.station_path.empty());
    solar::Observer observer;
    const std::optional<archive::FilePosition> position = opt.site ? opt.site : (*merge)->position();
    if (!opt.station_path.empty() || (!file_sun && position)) {
      auto o = archive_observer(opt.station_path, position);
      if (!o) return fail(o.message());
      observer = *o;
    } else if (!file_sun) {
      return fail("--station is needed to compute the sun (or give --use-file-sun with zenith and azimuth columns)");
    }
    auto src = std::make_unique<ArchiveSource>(std::move(*merge), pipeline::MinutePipeline(observer, derive), file_sun,
                                               files.size() == 1 ? files.front() : std::to_string(files.size()) + " files");
    archive_source = src.get();
    source = std::move(src);
  }
  std::ofstream daily_csv(dir / "daily_zone_doses.csv"), daily_json(dir / "daily_zone_doses.json");
  if (!daily_csv || !daily_json) return fail(opt.out_dir + ": cannot write the dose files");

  const std::vector<std::uint16_t>& zones = pe.zones_read();
  dose::DoseAccumulator total = pe.new_accumulator();
  dose::DoseAccumulator today = pe.new_accumulator();
  pipeline::ProfileLane lane{&pe, &today, {&total}, std::nullopt};
  std::optional<PeriodReport> report;
  if (opt.report) {
    report.emplace(pe, zones, skin_type);
    lane.cumulative.push_back(report->month());
    lane.cumulative.push_back(report->year());
  }
  // The ambient of the day and of the run (and the report's months and years): exposure ratios.
  dose::AmbientDose today_ambient, total_ambient;
  long day_outdoors = 0;
  long days = 0;
  Counters n;
  // The uncertainty budget: the day's minutes, and per zone the days' budgets summed by correlation.
  dose::DayBudget day_budget(*budget_settings);
  std::vector<dose::UncertaintySum> total_u(zones.size());
  std::vector<pipeline::PreparedMinute> monte_carlo_minutes;  // buffered only with --uncertainty-runs

  daily_csv << kZoneDoseCsvHeader;
  nlohmann::json head = {{"profile", prof.name},     {"profile_file", opt.profile_path},
                         {"timezone", prof.timezone}, {"skin_type", skin_type},
                         {"med_jm2", dose::skin_type_med_jm2(skin_type)}, {opt.database_path.empty() ? "irradiance_file" : "database", source->name()}};
  std::string head_text = head.dump(1);
  head_text.pop_back();  // reopen the object to stream the days into it
  while (!head_text.empty() && head_text.back() == '\n') head_text.pop_back();
  daily_json << head_text << ",\n \"days\": [";

  // The profile's day ends (at its own local midnight): its rows go out before the reset.
  auto flush_day = [&](date::local_days day, std::optional<date::local_days> next_day) {
    std::vector<dose::ZoneDose> day_doses;
    std::vector<dose::ZoneUncertainty> day_u;
    for (std::size_t i = 0; i < zones.size(); ++i) {
      day_doses.push_back(today.zone_dose(zones[i]));
      day_u.push_back(day_budget.zone(day_doses.back().mean));
      total_u[i].add(day_u.back());
    }
    day_budget.reset();
    if (report) report->day_ended(day, day_outdoors, next_day, day_u);
    nlohmann::json day_json = {{"date", pipeline::day_text(day)}, {"exposed_minutes", day_outdoors}};
    day_json.update(ambient_json(today_ambient));
    nlohmann::json zone_rows = nlohmann::json::array();
    for (std::size_t i = 0; i < zones.size(); ++i) {
      write_zone_dose_row(daily_csv, pipeline::day_text(day), day_outdoors, day_doses[i], skin_type, day_u[i], today_ambient);
      zone_rows.push_back(zone_dose_json(day_doses[i], skin_type, day_u[i], today_ambient));
    }
    day_json["zones"] = std::move(zone_rows);
    daily_json << (days == 0 ? "\n  " : ",\n  ") << day_json.dump();
    ++days;
    day_outdoors = 0;
    today_ambient.reset();
  };

  Progress progress(err, opt.progress, source->total_bytes());
  while (true) {
    auto next = source->next();
    if (!next) return fail(next.message());
    if (!*next) break;
    const SourceMinute& minute = **next;
    progress.advance(source->bytes_read(), n.records);
    n.gaps.see(minute.prepared.minute_start_utc, [&] { return minute.where(); });
    n.split_measured = n.split_measured || minute.split_measured;
    const pipeline::PreparedMinute& prepared = minute.prepared;
    const sky::Components& components = prepared.components;
    const auto step = pipeline::MinutePipeline::add(
        lane, prepared, [&](const pipeline::ProfileLane&, date::local_days closed) {
          flush_day(closed, prof.local_day(prepared.minute_start_utc));
        });
    const auto& outcome = step.outcome;
    {
      // After `add`: a minute that began a new day belongs to that day's ambient.
      const double horizontal_wm2 = pipeline::horizontal_global_wm2(prepared);
      today_ambient.add_minute(horizontal_wm2, outcome.dosed);
      total_ambient.add_minute(horizontal_wm2, outcome.dosed);
      if (report) report->add_ambient_minute(horizontal_wm2, outcome.dosed);
    }
    ++n.records;
    if (outcome.dosed) {
      ++n.outdoors;
      ++day_outdoors;
      day_budget.add_minute(pipeline::budget_minute(prepared, prof, *outcome.period, opt.albedo), exposure::ProfileExposure::kMinuteS);
    }
    if (opt.uncertainty_runs > 0) monte_carlo_minutes.push_back(prepared);
    if (components.flags & sky::kFlagMissing) ++n.missing;
    if (components.flags & sky::kFlagInvalidInput) ++n.invalid;
    if ((components.flags & sky::kFlagOutOfRange) && n.out_of_range++ == 0) n.first_out_of_range = minute.where();
    if (components.flags & sky::kFlagNegativeClipped) ++n.clipped;
    if (components.flags & sky::kFlagLowSun) ++n.low_sun;
    if (components.flags & sky::kFlagDiffuseFromFraction) ++n.diffuse_modelled;
    if (components.flags & sky::kFlagClosure) ++n.closure;
    if (components.flags & sky::kFlagDirectCapped) ++n.direct_capped;
  }
  progress.finish();
  if (lane.day) flush_day(*lane.day, std::nullopt);

  // Totals over the whole file.
  std::ofstream total_csv(dir / "total_zone_doses.csv");
  total_csv << kZoneDoseCsvHeader;
  nlohmann::json total_zones = nlohmann::json::array();
  std::vector<dose::ZoneDose> total_rows;
  std::vector<dose::ZoneUncertainty> total_unc;
  for (std::size_t i = 0; i < zones.size(); ++i) {
    total_rows.push_back(total.zone_dose(zones[i]));
    total_unc.push_back(total_u[i].total());
    write_zone_dose_row(total_csv, "total", n.outdoors, total_rows.back(), skin_type, total_unc.back(), total_ambient);
    total_zones.push_back(zone_dose_json(total_rows.back(), skin_type, total_unc.back(), total_ambient));
  }
  nlohmann::json total_json = {{"days", days},
                               {"records", n.records},
                               {"exposed_minutes", n.outdoors},
                               {"gaps", {{"count", n.gaps.gaps}, {"missing_minutes", n.gaps.gap_minutes}}},
                               {"flagged", {{"missing", n.missing}, {"invalid", n.invalid}, {"out_of_range", n.out_of_range}, {"negative_clipped", n.clipped},
                                            {"low_sun", n.low_sun}, {"diffuse_from_fraction", n.diffuse_modelled},
                                            {"closure", n.closure}, {"direct_capped", n.direct_capped}}},
                               {"sky_model", std::string(sky::to_string(opt.sky_model))}};
  total_json.update(ambient_json(total_ambient));
  total_json["zones"] = std::move(total_zones);
  if (archive_source && !opt.inputs.empty()) total_json["archive"] = archive_source->summary().json();
  const dose::UncertaintySettings& us = *budget_settings;
  total_json["uncertainty"] = {{"k", 2},
                               {"calibration_pct", us.calibration_pct},
                               {"cosine_error_pct", us.cosine_table.empty() ? nlohmann::json(us.cosine_error_pct) : nlohmann::json("table")},
                               {"diffuse_measured_pct", us.diffuse_measured_pct},
                               {"diffuse_modelled_pct", us.diffuse_modelled_pct},
                               {"albedo_uncertainty", us.albedo_uncertainty},
                               {"view_factor_pct", us.view_factor_pct},
                               {"body_resolution_pct", us.body_resolution_pct}};
  std::string monte_carlo_text;
  if (opt.uncertainty_runs > 0) {
    MonteCarloSources sampled = opt.uncertainty_sources;
    if (!deps.reseeded_bodies) sampled.view_factors = false;  // no rays to re-draw
    auto mc = run_uncertainty_monte_carlo(monte_carlo_minutes, prof, bodies, deps.reseeded_bodies, exposure_options, us, sampled,
                                          opt.uncertainty_runs, opt.uncertainty_seed);
    if (!mc) return fail(mc.message());
    std::ofstream mc_csv(dir / "total_zone_uncertainty_mc.csv");
    mc_csv << "zone,total_jm2,mc_p2_5_jm2,mc_p97_5_jm2,mc_half_width_jm2,U95_sampled_jm2,ratio,mc_sd_jm2,u_sampled_jm2\n";
    nlohmann::json mc_zones = nlohmann::json::array();
    double worst = 0;
    std::string worst_zone;
    for (std::size_t i = 0; i < mc->size(); ++i) {
      const MonteCarloZone& z = (*mc)[i];
      const double lo = z.percentile(2.5), hi = z.percentile(97.5), half = (hi - lo) / 2;
      const dose::ZoneUncertainty analytic_u = sampled_sources_only(total_unc[i], sampled);
      const double analytic = analytic_u.U95_jm2(), sd = z.standard_deviation();
      const double ratio = analytic > 0 ? half / analytic : 0.0;
      if (analytic > 0 && (worst_zone.empty() || std::fabs(ratio - 1) > std::fabs(worst - 1))) {
        worst = ratio;
        worst_zone = z.zone;
      }
      mc_csv << fmt::format("{},{:.10g},{:.10g},{:.10g},{:.6g},{:.6g},{:.4f},{:.6g},{:.6g}\n", z.zone, total_rows[i].mean.total_jm2(), lo,
                            hi, half, analytic, ratio, sd, analytic_u.u_jm2());
      mc_zones.push_back({{"zone", z.zone}, {"p2_5_jm2", lo}, {"p97_5_jm2", hi}, {"half_width_jm2", half},
                          {"U95_sampled_jm2", analytic}, {"ratio", ratio}, {"sd_jm2", sd}, {"u_sampled_jm2", analytic_u.u_jm2()}});
    }
    total_json["uncertainty_monte_carlo"] = {{"runs", opt.uncertainty_runs}, {"seed", opt.uncertainty_seed},
                                             {"sources", sampled.names()}, {"zones", std::move(mc_zones)}};
    if (!mc_csv) return fail((dir / "total_zone_uncertainty_mc.csv").string() + ": cannot write");
    const std::vector<std::string> names = sampled.names();
    monte_carlo_text = fmt::format(
        "Monte Carlo: {} runs (seed {}): the 95 % interval's half-width over the analytic U95 of the sources it samples "
        "({}), worst zone {} at {:.3f}; total_zone_uncertainty_mc.csv\n",
        opt.uncertainty_runs, opt.uncertainty_seed, names.empty() ? std::string("none") : fmt::format("{}", fmt::join(names, ", ")),
        worst_zone.empty() ? "-" : worst_zone, worst);
  }
  daily_json << "\n ],\n \"total\": " << total_json.dump() << "\n}\n";
  {
    const auto state = total.serialize();
    std::ofstream bin(dir / "dose_state.bin", std::ios::binary);
    bin.write(reinterpret_cast<const char*>(state.data()), static_cast<std::streamsize>(state.size()));
    if (!bin) return fail((dir / "dose_state.bin").string() + ": cannot write");
  }
  if (!daily_csv || !daily_json || !total_csv) return fail(opt.out_dir + ": writing the dose files failed");
  if (report)
    if (auto s = report->write(opt.out_dir, prof.name); !s) return fail(s.message());

  std::string renders;
  if (deps.render) {
    if (auto s = deps.render(pe.reference_body(), total, opt.out_dir); !s) return fail(s.message());
    renders = "PLY and PNG renders written";
  } else {
    renders = "PLY and PNG renders: off (--no-render)";
  }

  out << fmt::format("Profile: {} (skin type {}, MED {:.0f} J/m2), zone {}, sky {}\n", prof.name, skin_type,
                     dose::skin_type_med_jm2(skin_type), prof.timezone, sky::to_string(opt.sky_model));
  // The counts say what they count: "clipped" alone read as data thrown away, while it is the
  // radiometer's dark offset (a reading below 0, dosed as 0); days are the profile's local days.
  out << fmt::format("Records: {}  outdoors: {} min  days: {} (local days in {})  missing: {}  invalid: {}  out of range: {}"
                     "  negative, dosed as 0: {}  low sun: {}  closure: {}  direct capped: {}\n",
                     n.records, n.outdoors, days, prof.timezone, n.missing, n.invalid, n.out_of_range, n.clipped, n.low_sun,
                     n.closure, n.direct_capped);
  if (archive_source && !opt.inputs.empty()) out << archive_source->summary().text();
  if (n.gaps.gaps > 0 && !(archive_source && !opt.inputs.empty()))
    out << fmt::format("Gaps: {} ({} minute(s) without a record between records), the first before {}\n", n.gaps.gaps,
                       n.gaps.gap_minutes, n.gaps.first_gap);
  if (n.out_of_range > 0)
    err << fmt::format("uvdose expose: warning: {} record(s) outside the physical range of erythemal UV ({} to {} W/m2) "
                       "were not dosed, the first at {}; is --unit right (the file's unit is taken as {})?\n",
                       n.out_of_range, units::kMinPlausibleWm2, units::kMaxPlausibleWm2, n.first_out_of_range,
                       sky::to_string(opt.unit));
  // A schedule never met over a whole run is most often a schedule read in the wrong zone (a
  // Zurich work day on a Sydney archive falls at night there).
  if (n.records > 0 && n.outdoors == 0)
    err << fmt::format("uvdose expose: warning: profile '{}' was never outdoors in these {} record(s): its periods are "
                       "local times in {}{}; is that the zone its schedule is lived in (timezone in the profile, "
                       "--profile-time-zone)?\n",
                       prof.name, n.records, prof.timezone,
                       prof.timezone_written == "station" ? " (the station's)" : "");
  if (n.missing > 0 && !n.split_measured && !opt.diffuse_fraction)
    out << "Note: only global is measured; give --diffuse-fraction to split it into direct and diffuse.\n";
  out << fmt::format("Ambient (horizontal global erythemal): {:.1f} J/m2 over the {} outdoor minutes, {:.1f} J/m2 over all "
                     "minutes; ER = zone dose / the outdoor ambient{}\n",
                     total_ambient.outdoor_jm2(), n.outdoors, total_ambient.all_day_jm2(),
                     total_ambient.outdoor_jm2() > 0 ? "" : " (no outdoor ambient: ER undefined, shown as -)");
  // "area-mean": the zone's dose averaged over its area (vertex doses weighted by their area);
  // "max" the zone's most exposed vertex.
  // U95: the expanded uncertainty (k = 2) of the area-mean dose (docs/validation.md's budget).
  out << fmt::format("{:<20} {:>15} {:>9} {:>8} {:>8} {:>6} {:>12} {:>7} {:>7} {:>7}\n", "zone", "area-mean J/m2", "U95 J/m2",
                     "SED", "% MED", "ER", "max J/m2", "dir %", "dif %", "ref %");
  for (std::size_t i = 0; i < total_rows.size(); ++i) {
    const auto& z = total_rows[i];
    const double t = z.mean.total_jm2();
    auto share = [&](double part) { return t > 0 ? 100.0 * part / t : 0.0; };
    const std::optional<double> ratio = dose::exposure_ratio(t, total_ambient.outdoor_jm2());
    out << fmt::format("{:<20} {:>15.1f} {:>9.1f} {:>8.2f} {:>8.1f} {:>6} {:>12.1f} {:>7.1f} {:>7.1f} {:>7.1f}\n", z.zone, t,
                       total_unc[i].U95_jm2(), dose::jm2_to_sed(t), dose::percent_of_med(t, skin_type),
                       ratio ? fmt::format("{:.3f}", *ratio) : std::string("-"), z.max_total_jm2,
                       share(z.mean.direct_jm2), share(z.mean.diffuse_jm2), share(z.mean.reflected_jm2));
  }
  out << monte_carlo_text;
  out << "Wrote " << (dir / "daily_zone_doses.csv").string() << ", daily_zone_doses.json, total_zone_doses.csv, "
      << "dose_state.bin" << (report ? ", monthly_zone_doses.csv/.json, yearly_zone_doses.csv/.json, monthly_doses.png" : "")
      << "\n" << renders << "\n";
  return 0;
}

exposure::MannequinBodySettings body_for_run(ExposeOptions& options, exposure::MannequinBodySettings body,
                                             int requested_ground_directions) {
  profile::ProfileClock any_zone;  // UTC, so that timezone = "station" loads without the station
  any_zone.override_zone = "UTC";
  auto prof = profile::load_profile(options.profile_path, any_zone);
  const double albedo = prof ? profile::largest_albedo(*prof, options.albedo) : options.albedo;
  auto& vo = body.visibility;
  vo.ground_directions =
      requested_ground_directions > 0 ? requested_ground_directions : visibility::ground_directions_for(vo.directions, albedo);
  options.follow_body(body.resolution, vo.directions, vo.ground_directions, albedo);
  return body;
}

}  // namespace uvdose::cli
