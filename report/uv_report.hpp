// The station's UV climatology report (NOAA-style, as weewx publishes): per local day of the
// station the peak UV index and its time, the horizontal erythemal dose, minutes at or above UVI
// 3, 6 and 8 and how many minutes are stored, missing or flagged; per month and per year their
// totals. Computed from the stored minutes only (store/), so a missing minute stays missing.
#pragma once

#include <date/date.h>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/result.hpp"
#include "common/time_zone.hpp"
#include "store/store.hpp"

namespace uvdose::report {

// The UV index bands the report counts minutes and days in (WHO: moderate, high, very high).
inline constexpr std::array<double, 3> kUviBands = {3.0, 6.0, 8.0};
inline constexpr double kJm2PerSed = 100.0;
inline constexpr double kUviPerWm2 = 40.0;  // UVI = 40 m2/W x erythemal irradiance

// The flag bits that say a stored minute's value is doubtful (rejected or repaired input, an
// instrument fault, a capped or re-derived beam, an interpolated value). The bits that only say
// how components were split (night, low sun, derived direct, albedo) are not doubts about the
// global irradiance the report uses, so they do not make a minute "flagged".
std::uint32_t doubtful_flag_mask();

struct DayReport {
  date::year_month_day day;            // the station's local day
  std::int64_t expected_minutes = 0;   // in the local day: 1,440, or 1,380 / 1,500 across DST
  std::int64_t stored_minutes = 0;     // with a value (measured or interpolated)
  std::int64_t missing_minutes = 0;    // stored as missing, unusable, or not stored at all
  std::int64_t flagged_minutes = 0;    // stored with a doubtful flag (doubtful_flag_mask)
  double dose_jm2 = 0;                 // horizontal erythemal dose: sum of E_g x 60 s over stored minutes
  std::optional<double> peak_uvi;      // empty: no stored minute
  std::int64_t peak_minute_utc_s = 0;  // start of the first minute at the peak
  std::string peak_local_time;         // "HH:MM" of that minute in the station's zone
  std::array<std::int64_t, kUviBands.size()> minutes_at_or_above{};

  bool has_data() const { return stored_minutes > 0; }
  bool complete() const { return missing_minutes == 0; }
  double dose_sed() const { return dose_jm2 / kJm2PerSed; }
};

// The sum of a run of days (a month, or a year's months).
struct Totals {
  int days = 0, days_with_data = 0, complete_days = 0;
  std::int64_t expected_minutes = 0, stored_minutes = 0, missing_minutes = 0, flagged_minutes = 0;
  double dose_jm2 = 0;  // over the days with data (a missing minute adds nothing, and is counted)
  std::optional<double> peak_uvi;
  std::string peak_day;         // YYYY-MM-DD of the peak
  std::string peak_local_time;  // HH:MM
  std::array<std::int64_t, kUviBands.size()> minutes_at_or_above{};
  std::array<int, kUviBands.size()> days_peak_at_or_above{};  // days whose peak UVI reached the band
  // Highest daily dose and its day.
  std::optional<double> max_day_dose_jm2;
  std::string max_dose_day;

  void add(const DayReport& day);
  void add(const Totals& other);
  double dose_sed() const { return dose_jm2 / kJm2PerSed; }
  std::optional<double> mean_day_dose_jm2() const;  // over the days with data
};

struct MonthReport {
  date::year_month month;
  std::vector<DayReport> days;  // every day of the month, in order
  Totals totals;
};

struct YearReport {
  date::year year;
  std::vector<MonthReport> months;  // January to December
  Totals totals;
};

// One minute of a day's curve: the elapsed minutes since local midnight and its UV index (empty:
// missing or not stored).
struct CurvePoint {
  int minute_of_day = 0;
  std::optional<double> uvi;
};

// A local day of the station as its UTC span [start, end): 23, 24 or 25 hours.
struct DaySpan {
  std::int64_t start_utc_s = 0, end_utc_s = 0;
};
DaySpan day_span(const TimeZone& zone, date::year_month_day day);
// How many minutes of the day exist once the minute starting at `minute_utc_s` is: that minute and
// those before it (0 before the day, every minute after it).
int minutes_begun(const DaySpan& span, std::int64_t minute_utc_s);

// What every report says about where it came from.
struct ReportContext {
  std::string station;   // the station's name (may be empty)
  std::string database;  // the file the minutes were read from
  const TimeZone* zone = nullptr;
  std::string zone_note;  // why this zone, e.g. "[station] timezone of /etc/uvdose/uvdosed.toml"
};

// Parses "YYYY-MM", "YYYY" and "YYYY-MM-DD" strictly; the error says what was expected.
Result<date::year_month> parse_month(const std::string& text);
Result<date::year> parse_year(const std::string& text);
Result<date::year_month_day> parse_day(const std::string& text);

// The stored minutes of one local day of `zone`. Throws store::SqliteError.
DayReport day_report(store::Store& store, const TimeZone& zone, date::year_month_day day);
MonthReport month_report(store::Store& store, const TimeZone& zone, date::year_month month);
YearReport year_report(store::Store& store, const TimeZone& zone, date::year year);
std::vector<CurvePoint> day_curve(store::Store& store, const TimeZone& zone, date::year_month_day day);

// The database to report on: opened read-only (the daemon may be writing it; WAL readers see a
// committed state) and checked to be a uvdose database. The error names the file.
Result<store::Store> open_report_database(const std::string& path);

}  // namespace uvdose::report
