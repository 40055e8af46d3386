// `uvdose expose` job: CSV minute records -> the minute pipeline (engine/pipeline, as uvdosed) ->
// per-zone daily doses (CSV, JSON), final state, and a summary table. Streams: memory does not
// grow with the number of records.
#include "daemon/cli/expose_job.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "daemon/config/station_config.hpp"
#include "common/time.hpp"
#include "common/units.hpp"
#include "engine/profile/profile.hpp"
#include "engine/pipeline/minute_pipeline.hpp"

namespace uvdose::cli {
namespace {

using namespace std::chrono;

std::string trim(std::string_view s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return std::string(s.substr(a, b - a));
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(trim(std::string_view(line).substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return fields;
}

// Columns of the minute file, by header name.
struct Columns {
  int time = -1, global = -1, diffuse = -1, direct_normal = -1, reflected = -1, zenith = -1, azimuth = -1;
  std::size_t count = 0;
};

Result<Columns> read_header(const std::string& line, const std::string& file) {
  Columns c;
  const auto names = split_csv(line);
  c.count = names.size();
  std::map<std::string, int*> known = {{"time", &c.time},           {"global", &c.global},
                                       {"diffuse", &c.diffuse},     {"direct_normal", &c.direct_normal},
                                       {"reflected", &c.reflected}, {"zenith", &c.zenith},
                                       {"azimuth", &c.azimuth}};
  for (std::size_t i = 0; i < names.size(); ++i) {
    auto it = known.find(names[i]);
    if (it == known.end()) continue;  // other columns (temperature, status, ...) are not ours
    if (*it->second >= 0) return make_error(file + ":1: column '" + names[i] + "' appears twice");
    *it->second = static_cast<int>(i);
  }
  if (c.time < 0) return make_error(file + ":1: no 'time' column (the header must name the columns)");
  if (c.global < 0 && c.diffuse < 0 && c.direct_normal < 0)
    return make_error(file + ":1: none of the columns 'global', 'diffuse', 'direct_normal'");
  return c;
}

// An optional number: empty means "not measured"; "nan" and "inf" pass through to be rejected
// (and counted) by the sky derivation; anything else that is not a number is a file error.
Result<std::optional<double>> field_value(const std::vector<std::string>& fields, int column, const char* name,
                                          const std::string& where) {
  if (column < 0 || static_cast<std::size_t>(column) >= fields.size() || fields[column].empty())
    return std::optional<double>{};
  const std::string& text = fields[column];
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size())
    return make_error(where + ": column '" + name + "': '" + text + "' is not a number");
  return std::optional<double>{v};
}

struct Counters {
  long records = 0, outdoors = 0, missing = 0, invalid = 0, out_of_range = 0, clipped = 0, low_sun = 0, diffuse_modelled = 0;
  std::string first_out_of_range;  // where the first one was, for the warning
  long gaps = 0, gap_minutes = 0;  // runs of minutes with no record between two records, and their length
  std::string first_gap;           // "<file>:<line>" of the record after the first gap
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
  if (opt.diffuse_fraction && !in(*opt.diffuse_fraction, 0.0, 1.0))
    return outside("--diffuse-fraction", *opt.diffuse_fraction, 0.0, 1.0, "");
  if (!in(opt.direct_table_step_deg, 0.0, 10.0)) return outside("--direct-table-step", opt.direct_table_step_deg, 0.0, 10.0, "");
  return Ok{};
}

// A sun read from the file (--use-file-sun): zenith 0 (overhead) to 180 (nadir), azimuth within one
// turn either way. Empty fields stay missing (NaN: the minute is flagged, as a missing reading).
Status check_file_sun(const std::optional<double>& zenith, const std::optional<double>& azimuth, const std::string& where) {
  if (zenith && !(std::isfinite(*zenith) && *zenith >= 0.0 && *zenith <= 180.0))
    return make_error(fmt::format("{}: column 'zenith': {} is outside [0, 180] degrees", where, *zenith));
  if (azimuth && !(std::isfinite(*azimuth) && *azimuth >= -360.0 && *azimuth <= 360.0))
    return make_error(fmt::format("{}: column 'azimuth': {} is outside [-360, 360] degrees", where, *azimuth));
  return Ok{};
}

nlohmann::json zone_json(const dose::ZoneDose& z, int skin_type) {
  const double total = z.mean.total_jm2();
  return {{"zone", z.zone},
          {"area_m2", z.area_m2},
          {"direct_jm2", z.mean.direct_jm2},
          {"diffuse_jm2", z.mean.diffuse_jm2},
          {"reflected_jm2", z.mean.reflected_jm2},
          {"total_jm2", total},
          {"total_sed", dose::jm2_to_sed(total)},
          {"total_pct_med", dose::percent_of_med(total, skin_type)},
          {"max_total_jm2", z.max_total_jm2},
          {"max_total_pct_med", dose::percent_of_med(z.max_total_jm2, skin_type)}};
}

void csv_row(std::ostream& csv, const std::string& label, long exposed_min, const dose::ZoneDose& z, int skin_type) {
  const double total = z.mean.total_jm2();
  csv << label << ',' << z.zone << ',' << fmt::format("{:.6g}", z.area_m2) << ',' << exposed_min << ','
      << fmt::format("{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g}", z.mean.direct_jm2, z.mean.diffuse_jm2,
                     z.mean.reflected_jm2, total, dose::jm2_to_sed(total), dose::percent_of_med(total, skin_type),
                     z.max_total_jm2)
      << '\n';
}

constexpr const char* kCsvHeader =
    "date,zone,area_m2,exposed_min,direct_jm2,diffuse_jm2,reflected_jm2,total_jm2,total_sed,total_pct_med,max_total_jm2\n";

class Progress {
 public:
  Progress(std::ostream& err, bool enabled, std::uintmax_t total_bytes)
      : err_(err), enabled_(enabled && total_bytes > 0), total_(total_bytes) {}
  void advance(std::size_t bytes, long records) {
    if (!enabled_) return;
    done_ += bytes;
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
  auto loaded = profile::load_profile(opt.profile_path);
  if (!loaded) return fail(loaded.message());
  const int skin_type = loaded->skin_type;
  solar::Observer observer;
  if (!opt.station_path.empty()) {
    auto station = config::load_station(opt.station_path);
    if (!station) return fail(station.message());
    observer = config::station_observer(*station);
  } else if (!opt.use_file_sun) {
    return fail("--station is needed to compute the sun (or give --use-file-sun with zenith and azimuth columns)");
  }
  auto created = exposure::ProfileExposure::create(std::move(loaded.value()), deps.bodies, {.zones_read = opt.zones, .report_increments = false, .direct_table_step_deg = opt.direct_table_step_deg});
  if (!created) return fail(created.message());
  exposure::ProfileExposure& pe = *created;
  const profile::Profile& prof = pe.profile();

  std::ifstream in(opt.irradiance_path, std::ios::binary);
  if (!in) return fail(opt.irradiance_path + ": cannot open");
  std::error_code ec;
  std::filesystem::create_directories(opt.out_dir, ec);
  if (ec) return fail(opt.out_dir + ": cannot create the output directory: " + ec.message());
  const std::filesystem::path dir(opt.out_dir);
  std::ofstream daily_csv(dir / "daily_zone_doses.csv"), daily_json(dir / "daily_zone_doses.json");
  if (!daily_csv || !daily_json) return fail(opt.out_dir + ": cannot write the dose files");

  std::string line;
  long line_no = 0;
  if (!std::getline(in, line)) return fail(opt.irradiance_path + ": empty file");
  ++line_no;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line.starts_with("\xEF\xBB\xBF")) line.erase(0, 3);  // a UTF-8 byte-order mark (spreadsheet exports)
  auto columns = read_header(line, opt.irradiance_path);
  if (!columns) return fail(columns.message());
  if (opt.use_file_sun && (columns->zenith < 0 || columns->azimuth < 0))
    return fail(opt.irradiance_path + ":1: --use-file-sun needs the columns 'zenith' and 'azimuth'");

  const std::vector<std::uint16_t>& zones = pe.zones_read();
  const pipeline::MinutePipeline minute_pipeline(
      observer, {.unit = opt.unit, .mu_min = opt.mu_min, .albedo = opt.albedo, .diffuse_fraction = opt.diffuse_fraction});
  dose::DoseAccumulator total = pe.new_accumulator();
  dose::DoseAccumulator today = pe.new_accumulator();
  pipeline::ProfileLane lane{&pe, &today, {&total}, std::nullopt};
  long day_outdoors = 0;
  long days = 0;
  Counters n;
  std::optional<sys_seconds> previous;

  daily_csv << kCsvHeader;
  nlohmann::json head = {{"profile", prof.name},     {"profile_file", opt.profile_path},
                         {"timezone", prof.timezone}, {"skin_type", skin_type},
                         {"med_jm2", dose::skin_type_med_jm2(skin_type)}, {"irradiance_file", opt.irradiance_path}};
  std::string head_text = head.dump(1);
  head_text.pop_back();  // reopen the object to stream the days into it
  while (!head_text.empty() && head_text.back() == '\n') head_text.pop_back();
  daily_json << head_text << ",\n \"days\": [";

  // The profile's day ends (at its own local midnight): its rows go out before the reset.
  auto flush_day = [&](date::local_days day) {
    nlohmann::json day_json = {{"date", pipeline::day_text(day)}, {"exposed_minutes", day_outdoors}};
    nlohmann::json zone_rows = nlohmann::json::array();
    for (std::uint16_t z : zones) {
      const dose::ZoneDose d = today.zone_dose(z);
      csv_row(daily_csv, pipeline::day_text(day), day_outdoors, d, skin_type);
      zone_rows.push_back(zone_json(d, skin_type));
    }
    day_json["zones"] = std::move(zone_rows);
    daily_json << (days == 0 ? "\n  " : ",\n  ") << day_json.dump();
    ++days;
    day_outdoors = 0;
  };

  Progress progress(err, opt.progress, std::filesystem::file_size(opt.irradiance_path, ec));
  while (std::getline(in, line)) {
    ++line_no;
    progress.advance(line.size() + 1, n.records);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (trim(line).empty()) continue;
    const std::string where = opt.irradiance_path + ":" + std::to_string(line_no);
    const auto fields = split_csv(line);
    if (static_cast<std::size_t>(columns->time) >= fields.size()) return fail(where + ": no 'time' field");
    auto instant = parse_iso8601(fields[columns->time]);
    if (!instant) return fail(where + ": column 'time': " + instant.message());
    const auto stamp = floor<seconds>(instant->utc);
    if (stamp != instant->utc || stamp.time_since_epoch() % minutes{1} != seconds{0})
      return fail(where + ": time " + fields[columns->time] + " is not on a whole minute");
    const sys_seconds minute_start = opt.time_is_end ? stamp - minutes{1} : stamp;
    if (previous && minute_start <= *previous)
      return fail(where + ": time " + fields[columns->time] + " does not follow the previous record (" +
                  format_iso8601(*previous) + " minute start): minutes must ascend, each once");
    if (previous && minute_start - *previous > minutes{1}) {
      if (n.gaps++ == 0) n.first_gap = where;
      n.gap_minutes += static_cast<long>((minute_start - *previous) / minutes{1}) - 1;
    }
    previous = minute_start;

    sky::Measurements m;
    std::optional<double>* targets[] = {&m.global, &m.diffuse, &m.direct_normal, &m.reflected};
    const int cols[] = {columns->global, columns->diffuse, columns->direct_normal, columns->reflected};
    const char* names[] = {"global", "diffuse", "direct_normal", "reflected"};
    for (int i = 0; i < 4; ++i) {
      auto v = field_value(fields, cols[i], names[i], where);
      if (!v) return fail(v.message());
      *targets[i] = *v;
    }
    pipeline::MinuteRecord record{minute_start, m, true, std::nullopt};
    if (opt.use_file_sun) {
      auto z = field_value(fields, columns->zenith, "zenith", where);
      auto a = field_value(fields, columns->azimuth, "azimuth", where);
      if (!z) return fail(z.message());
      if (!a) return fail(a.message());
      if (auto s = check_file_sun(*z, *a, where); !s) return fail(s.message());
      const double nan = std::numeric_limits<double>::quiet_NaN();
      record.given_sun = exposure::SunGeometry{z->value_or(nan), a->value_or(nan)};
    }
    const pipeline::PreparedMinute prepared = minute_pipeline.prepare(record);
    const sky::Components& components = prepared.components;
    const auto step = pipeline::MinutePipeline::add(
        lane, prepared, [&](const pipeline::ProfileLane&, date::local_days closed) { flush_day(closed); });
    const auto& outcome = step.outcome;
    ++n.records;
    if (outcome.dosed) {
      ++n.outdoors;
      ++day_outdoors;
    }
    if (components.flags & sky::kFlagMissing) ++n.missing;
    if (components.flags & sky::kFlagInvalidInput) ++n.invalid;
    if ((components.flags & sky::kFlagOutOfRange) && n.out_of_range++ == 0) n.first_out_of_range = where;
    if (components.flags & sky::kFlagNegativeClipped) ++n.clipped;
    if (components.flags & sky::kFlagLowSun) ++n.low_sun;
    if (components.flags & sky::kFlagDiffuseFromFraction) ++n.diffuse_modelled;
  }
  progress.finish();
  if (lane.day) flush_day(*lane.day);

  // Totals over the whole file.
  std::ofstream total_csv(dir / "total_zone_doses.csv");
  total_csv << kCsvHeader;
  nlohmann::json total_zones = nlohmann::json::array();
  std::vector<dose::ZoneDose> total_rows;
  for (std::uint16_t z : zones) {
    total_rows.push_back(total.zone_dose(z));
    csv_row(total_csv, "total", n.outdoors, total_rows.back(), skin_type);
    total_zones.push_back(zone_json(total_rows.back(), skin_type));
  }
  nlohmann::json total_json = {{"days", days},
                               {"records", n.records},
                               {"exposed_minutes", n.outdoors},
                               {"gaps", {{"count", n.gaps}, {"missing_minutes", n.gap_minutes}}},
                               {"flagged", {{"missing", n.missing}, {"invalid", n.invalid}, {"out_of_range", n.out_of_range}, {"negative_clipped", n.clipped},
                                            {"low_sun", n.low_sun}, {"diffuse_from_fraction", n.diffuse_modelled}}},
                               {"zones", std::move(total_zones)}};
  daily_json << "\n ],\n \"total\": " << total_json.dump() << "\n}\n";
  {
    const auto state = total.serialize();
    std::ofstream bin(dir / "dose_state.bin", std::ios::binary);
    bin.write(reinterpret_cast<const char*>(state.data()), static_cast<std::streamsize>(state.size()));
    if (!bin) return fail((dir / "dose_state.bin").string() + ": cannot write");
  }
  if (!daily_csv || !daily_json || !total_csv) return fail(opt.out_dir + ": writing the dose files failed");

  std::string renders;
  if (deps.render) {
    if (auto s = deps.render(pe.reference_body(), total, opt.out_dir); !s) return fail(s.message());
    renders = "PLY and PNG renders written";
  } else {
    renders = "PLY and PNG renders: not in this build (the geometry side's render module is not integrated)";
  }

  out << fmt::format("Profile: {} (skin type {}, MED {:.0f} J/m2), zone {}\n", prof.name, skin_type,
                     dose::skin_type_med_jm2(skin_type), prof.timezone);
  out << fmt::format("Records: {}  outdoors: {} min  days: {}  missing: {}  invalid: {}  out of range: {}  clipped: {}  low sun: {}\n",
                     n.records, n.outdoors, days, n.missing, n.invalid, n.out_of_range, n.clipped, n.low_sun);
  if (n.gaps > 0)
    out << fmt::format("Gaps: {} ({} minute(s) without a record between records), the first before {}\n", n.gaps,
                       n.gap_minutes, n.first_gap);
  if (n.out_of_range > 0)
    err << fmt::format("uvdose expose: warning: {} record(s) outside the physical range of erythemal UV ({} to {} W/m2) "
                       "were not dosed, the first at {}; is --unit right (the file's unit is taken as {})?\n",
                       n.out_of_range, units::kMinPlausibleWm2, units::kMaxPlausibleWm2, n.first_out_of_range,
                       sky::to_string(opt.unit));
  if (n.missing > 0 && columns->diffuse < 0 && columns->direct_normal < 0 && !opt.diffuse_fraction)
    out << "Note: only global is measured; give --diffuse-fraction to split it into direct and diffuse.\n";
  out << fmt::format("{:<20} {:>12} {:>8} {:>8} {:>12} {:>7} {:>7} {:>7}\n", "zone", "mean J/m2", "SED", "% MED",
                     "max J/m2", "dir %", "dif %", "ref %");
  for (const auto& z : total_rows) {
    const double t = z.mean.total_jm2();
    auto share = [&](double part) { return t > 0 ? 100.0 * part / t : 0.0; };
    out << fmt::format("{:<20} {:>12.1f} {:>8.2f} {:>8.1f} {:>12.1f} {:>7.1f} {:>7.1f} {:>7.1f}\n", z.zone, t,
                       dose::jm2_to_sed(t), dose::percent_of_med(t, skin_type), z.max_total_jm2,
                       share(z.mean.direct_jm2), share(z.mean.diffuse_jm2), share(z.mean.reflected_jm2));
  }
  out << "Wrote " << (dir / "daily_zone_doses.csv").string() << ", daily_zone_doses.json, total_zone_doses.csv, "
      << "dose_state.bin\n" << renders << "\n";
  return 0;
}

}  // namespace uvdose::cli
