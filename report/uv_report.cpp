// The numbers of the UV report, from the stored minutes of each local day of the station.
#include "report/uv_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "common/time.hpp"
#include "engine/sky/components.hpp"
#include "engine/sky/derive.hpp"
#include "store/minute_row.hpp"

namespace uvdose::report {

DaySpan day_span(const TimeZone& zone, date::year_month_day day) {
  const date::local_days first{day};
  const auto start = zone.to_sys(date::local_seconds(first.time_since_epoch()), Choose::earliest);
  const auto end = zone.to_sys(date::local_seconds((first + date::days{1}).time_since_epoch()), Choose::earliest);
  return {start.time_since_epoch().count(), end.time_since_epoch().count()};
}

int minutes_begun(const DaySpan& span, std::int64_t minute_utc_s) {
  const std::int64_t in_day = (span.end_utc_s - span.start_utc_s) / 60;
  return static_cast<int>(std::clamp<std::int64_t>((minute_utc_s - span.start_utc_s) / 60 + 1, 0, in_day));
}

namespace {

// The value a stored minute gives the report: its UV index (the instrument's, else 40 x E_g for
// archive minutes that carry none) and its global irradiance. Empty: nothing usable.
struct MinuteValue {
  double global_wm2 = 0, uvi = 0;
};
std::optional<MinuteValue> value_of(const store::MinuteRow& m) {
  if (m.status == store::MinuteStatus::missing) return std::nullopt;
  // SQLite keeps no NaN (it stores NULL), but a database written by another tool may hold
  // anything: a value that is not a finite irradiance is missing, not zero.
  if (!std::isfinite(m.e_g_wm2) || m.e_g_wm2 < 0) return std::nullopt;
  const double uvi = m.uvi && std::isfinite(*m.uvi) && *m.uvi >= 0 ? *m.uvi : kUviPerWm2 * m.e_g_wm2;
  return MinuteValue{m.e_g_wm2, uvi};
}

std::string local_hhmm(const TimeZone& zone, std::int64_t utc_s) {
  const auto local = zone.to_local(std::chrono::sys_seconds{std::chrono::seconds{utc_s}});
  const auto since_midnight = local - date::floor<date::days>(local);
  const date::hh_mm_ss<std::chrono::seconds> t{since_midnight};
  return fmt::format("{:02}:{:02}", t.hours().count(), t.minutes().count());
}

std::string day_text(date::year_month_day d) {
  return fmt::format("{:04}-{:02}-{:02}", int(d.year()), unsigned(d.month()), unsigned(d.day()));
}

// A day reads at most 1,500 rows; the limit keeps a corrupt key range from reading a year.
constexpr int kMaxRowsPerDay = 1500;

}  // namespace

std::uint32_t doubtful_flag_mask() {
  return sky::kFlagInvalidInput | sky::kFlagOutOfRange | sky::kFlagClosure | sky::kFlagDirectCapped |
         daemon::kLoopFlagInterpolated | daemon::kLoopFlagTemperatureOutOfBand | daemon::kLoopFlagInstrumentFault |
         daemon::kLoopFlagPartialSamples | daemon::kLoopFlagCalibrationOutOfRange;
}

void Totals::add(const DayReport& d) {
  ++days;
  expected_minutes += d.expected_minutes;
  stored_minutes += d.stored_minutes;
  missing_minutes += d.missing_minutes;
  flagged_minutes += d.flagged_minutes;
  if (!d.has_data()) return;
  ++days_with_data;
  if (d.complete()) ++complete_days;
  dose_jm2 += d.dose_jm2;
  if (!max_day_dose_jm2 || d.dose_jm2 > *max_day_dose_jm2) {
    max_day_dose_jm2 = d.dose_jm2;
    max_dose_day = day_text(d.day);
  }
  if (d.peak_uvi && (!peak_uvi || *d.peak_uvi > *peak_uvi)) {
    peak_uvi = d.peak_uvi;
    peak_day = day_text(d.day);
    peak_local_time = d.peak_local_time;
  }
  for (std::size_t b = 0; b < kUviBands.size(); ++b) {
    minutes_at_or_above[b] += d.minutes_at_or_above[b];
    if (d.peak_uvi && *d.peak_uvi >= kUviBands[b]) ++days_peak_at_or_above[b];
  }
}

void Totals::add(const Totals& o) {
  days += o.days;
  days_with_data += o.days_with_data;
  complete_days += o.complete_days;
  expected_minutes += o.expected_minutes;
  stored_minutes += o.stored_minutes;
  missing_minutes += o.missing_minutes;
  flagged_minutes += o.flagged_minutes;
  dose_jm2 += o.dose_jm2;
  if (o.max_day_dose_jm2 && (!max_day_dose_jm2 || *o.max_day_dose_jm2 > *max_day_dose_jm2)) {
    max_day_dose_jm2 = o.max_day_dose_jm2;
    max_dose_day = o.max_dose_day;
  }
  if (o.peak_uvi && (!peak_uvi || *o.peak_uvi > *peak_uvi)) {
    peak_uvi = o.peak_uvi;
    peak_day = o.peak_day;
    peak_local_time = o.peak_local_time;
  }
  for (std::size_t b = 0; b < kUviBands.size(); ++b) {
    minutes_at_or_above[b] += o.minutes_at_or_above[b];
    days_peak_at_or_above[b] += o.days_peak_at_or_above[b];
  }
}

std::optional<double> Totals::mean_day_dose_jm2() const {
  if (days_with_data == 0) return std::nullopt;
  return dose_jm2 / days_with_data;
}

namespace {

// A field of ASCII digits only ("2026", "06"); no sign, blank or other character.
std::optional<int> digits(std::string_view text) {
  if (text.empty() || text.size() > 4) return std::nullopt;
  int v = 0;
  for (char c : text) {
    if (c < '0' || c > '9') return std::nullopt;
    v = 10 * v + (c - '0');
  }
  return v;
}

}  // namespace

Result<date::year_month> parse_month(const std::string& text) {
  if (text.size() == 7 && text[4] == '-')
    if (const auto y = digits(std::string_view(text).substr(0, 4)), m = digits(std::string_view(text).substr(5, 2));
        y && m && *m >= 1 && *m <= 12)
      return date::year{*y} / date::month{static_cast<unsigned>(*m)};
  return make_error("month '" + text + "': expected YYYY-MM with a month 01 to 12, e.g. 2026-06");
}

Result<date::year> parse_year(const std::string& text) {
  if (const auto y = digits(text); y && text.size() == 4) return date::year{*y};
  return make_error("year '" + text + "': expected four digits, e.g. 2026");
}

Result<date::year_month_day> parse_day(const std::string& text) {
  // The calendar day parser every input uses (strict YYYY-MM-DD, a real date).
  if (const auto day = parse_iso_day(text)) return date::year_month_day{*day};
  return make_error("day '" + text + "': expected a calendar date YYYY-MM-DD, e.g. 2026-06-21");
}

DayReport day_report(store::Store& store, const TimeZone& zone, date::year_month_day day) {
  const DaySpan span = day_span(zone, day);
  DayReport out;
  out.day = day;
  out.expected_minutes = (span.end_utc_s - span.start_utc_s) / 60;
  const std::uint32_t doubtful = doubtful_flag_mask();
  for (const store::MinuteRow& m : store.minutes(span.start_utc_s, span.end_utc_s, kMaxRowsPerDay)) {
    const auto v = value_of(m);
    if (!v) continue;  // counted as missing below
    ++out.stored_minutes;
    if (m.flags & doubtful) ++out.flagged_minutes;
    out.dose_jm2 += v->global_wm2 * 60.0;
    if (!out.peak_uvi || v->uvi > *out.peak_uvi) {
      out.peak_uvi = v->uvi;
      out.peak_minute_utc_s = m.minute_utc_s;
    }
    for (std::size_t b = 0; b < kUviBands.size(); ++b)
      if (v->uvi >= kUviBands[b]) ++out.minutes_at_or_above[b];
  }
  out.missing_minutes = out.expected_minutes - out.stored_minutes;
  if (out.peak_uvi) out.peak_local_time = local_hhmm(zone, out.peak_minute_utc_s);
  return out;
}

MonthReport month_report(store::Store& store, const TimeZone& zone, date::year_month month) {
  MonthReport out;
  out.month = month;
  const unsigned last = unsigned((month / date::last).day());
  for (unsigned d = 1; d <= last; ++d) {
    out.days.push_back(day_report(store, zone, month / date::day{d}));
    out.totals.add(out.days.back());
  }
  return out;
}

YearReport year_report(store::Store& store, const TimeZone& zone, date::year year) {
  YearReport out;
  out.year = year;
  for (unsigned m = 1; m <= 12; ++m) {
    out.months.push_back(month_report(store, zone, year / date::month{m}));
    out.totals.add(out.months.back().totals);
  }
  return out;
}

std::vector<CurvePoint> day_curve(store::Store& store, const TimeZone& zone, date::year_month_day day) {
  const DaySpan span = day_span(zone, day);
  std::vector<CurvePoint> out(static_cast<std::size_t>((span.end_utc_s - span.start_utc_s) / 60));
  for (std::size_t i = 0; i < out.size(); ++i) out[i].minute_of_day = static_cast<int>(i);
  for (const store::MinuteRow& m : store.minutes(span.start_utc_s, span.end_utc_s, kMaxRowsPerDay)) {
    const auto i = static_cast<std::size_t>((m.minute_utc_s - span.start_utc_s) / 60);
    if (i >= out.size()) continue;
    if (const auto v = value_of(m)) out[i].uvi = v->uvi;
  }
  return out;
}

Result<store::Store> open_report_database(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    return make_error("database " + path + ": no such file");
  auto store = store::Store::open_read_only(path);
  if (!store) return store.error();
  try {
    auto tables = store->connection().prepare("SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = 'minute'");
    tables.step();
    const int version = store->schema_version();
    if (tables.int64(0) == 0 || version < 1)
      return make_error("database " + path + ": not a uvdose station database (no minute table, schema version " +
                        std::to_string(version) + ")");
    if (version > store::kSchemaVersion)
      return make_error("database " + path + ": schema version " + std::to_string(version) + " is newer than this uvdose (" +
                        std::to_string(store::kSchemaVersion) + ")");
  } catch (const store::SqliteError& e) {
    return make_error("database " + path + ": " + e.what());
  }
  return store;
}

}  // namespace uvdose::report
