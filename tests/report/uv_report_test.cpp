// The UV report over a real station database written through store/: a clear day, a day with a
// gap (minutes never stored and minutes stored as missing), a day with flagged minutes and a NaN
// UV index; the numbers against sums the test makes from those minutes, the station's local days
// (DST included), the text and HTML saying "no data" rather than 0, the PNGs decoded, the atomic
// writes into a directory that vanishes, and inputs that are not what they claim.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "engine/render/image.hpp"
#include "engine/sky/components.hpp"
#include "report/report_files.hpp"
#include "report/report_plots.hpp"
#include "report/report_text.hpp"
#include "report/uv_report.hpp"
#include "store/minute_row.hpp"
#include "store/store.hpp"

namespace uvdose::report {
namespace {

namespace fs = std::filesystem;
using date::June;
using date::March;

// 2026-06-10 00:00 local in Europe/Zurich (CEST, UTC+2) is 2026-06-09T22:00Z.
constexpr std::int64_t kJune10LocalMidnightUtcS = 1781042400;
constexpr std::int64_t kDayS = 86400;
constexpr int kCestOffsetMin = 120;

// A clear-sky-like bell of erythemal irradiance over the local day, 0 at night; peak 0.27 W/m2
// (UVI 10.8) at 13:30 local.
double bell_wm2(int minute_of_day) {
  const double hours = minute_of_day / 60.0;
  const double x = (hours - 13.5) / 3.2;
  const double v = 0.27 * std::exp(-x * x);
  return v < 0.001 ? 0.0 : v;
}

struct Expected {
  double dose_jm2 = 0;
  std::optional<double> peak_uvi;
  int peak_minute_of_day = -1;
  std::int64_t stored = 0, flagged = 0;
  std::array<std::int64_t, 3> above{};
  void add(int minute_of_day, double global_wm2, double uvi, bool doubtful) {
    ++stored;
    if (doubtful) ++flagged;
    dose_jm2 += global_wm2 * 60;
    if (!peak_uvi || uvi > *peak_uvi) {
      peak_uvi = uvi;
      peak_minute_of_day = minute_of_day;
    }
    for (int b = 0; b < 3; ++b)
      if (uvi >= std::array{3.0, 6.0, 8.0}[b]) ++above[b];
  }
};

store::MinuteRow row(std::int64_t t, double global_wm2, std::optional<double> uvi, std::uint32_t flags = 0,
                     store::MinuteStatus status = store::MinuteStatus::measured) {
  store::MinuteRow m;
  m.minute_utc_s = t;
  m.status = status;
  m.global_wm2 = global_wm2;
  m.e_g_wm2 = global_wm2;
  m.e_d_wm2 = global_wm2;
  m.uvi = uvi;
  m.flags = flags;
  m.sample_count = 6;
  return m;
}

class UvReportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("uvdose_report_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    path_ = (dir_ / "uvdose.db").string();
    auto s = store::Store::open(path_);
    ASSERT_TRUE(s) << s.message();
    std::vector<store::MinuteRow> rows;
    // 2026-06-10: every minute, the instrument's UVI stored.
    for (int i = 0; i < 1440; ++i) {
      const double g = bell_wm2(i);
      rows.push_back(row(kJune10LocalMidnightUtcS + 60 * i, g, 40 * g));
      clear_.add(i, g, 40 * g, false);
    }
    // 2026-06-11: no row at all 10:00-11:59, stored as missing 12:00-12:09 (the loop's backfill).
    const std::int64_t day11 = kJune10LocalMidnightUtcS + kDayS;
    for (int i = 0; i < 1440; ++i) {
      if (i >= 600 && i < 720) continue;
      const double g = bell_wm2(i) * 0.8;
      if (i >= 720 && i < 730) {
        rows.push_back(row(day11 + 60 * i, 0, std::nullopt, sky::kFlagMissing, store::MinuteStatus::missing));
        continue;
      }
      rows.push_back(row(day11 + 60 * i, g, 40 * g));
      gap_.add(i, g, 40 * g, false);
    }
    // 2026-06-12: archive minutes without UVI (40 x E_g is used), one a NaN UVI, one with an
    // instrument fault, one partial and night minutes flagged night only (not doubtful).
    const std::int64_t day12 = kJune10LocalMidnightUtcS + 2 * kDayS;
    for (int i = 0; i < 1440; ++i) {
      const double g = bell_wm2(i) * 0.5;
      std::uint32_t flags = g == 0 ? std::uint32_t{sky::kFlagNight} : 0u;
      std::optional<double> uvi;
      if (i == 800) uvi = std::nan("");
      if (i == 810) flags |= daemon::kLoopFlagInstrumentFault;
      if (i == 811) flags |= daemon::kLoopFlagPartialSamples;
      rows.push_back(row(day12 + 60 * i, g, uvi, flags));
      flagged_.add(i, g, 40 * g, i == 810 || i == 811);
    }
    ASSERT_EQ(s->import_minutes(rows), static_cast<std::int64_t>(rows.size()));
    auto z = TimeZone::locate("Europe/Zurich");
    ASSERT_TRUE(z) << z.message();
    zone_ = *z;
    context_ = ReportContext{"Testfeld", path_, zone_, "test"};
  }
  void TearDown() override {
    std::error_code ec;
    fs::permissions(dir_, fs::perms::owner_all, ec);
    fs::remove_all(dir_);
  }
  store::Store reader() {
    auto s = open_report_database(path_);
    EXPECT_TRUE(s) << s.message();
    return std::move(*s);
  }
  static std::string hhmm(int minute_of_day) {
    return fmt::format("{:02}:{:02}", minute_of_day / 60, minute_of_day % 60);
  }
  static void expect_day(const DayReport& d, const Expected& e, std::int64_t expected_missing) {
    EXPECT_NEAR(d.dose_jm2, e.dose_jm2, 1e-6 * e.dose_jm2);
    ASSERT_TRUE(d.peak_uvi);
    EXPECT_DOUBLE_EQ(*d.peak_uvi, *e.peak_uvi);
    EXPECT_EQ(d.peak_local_time, hhmm(e.peak_minute_of_day));
    EXPECT_EQ(d.stored_minutes, e.stored);
    EXPECT_EQ(d.flagged_minutes, e.flagged);
    EXPECT_EQ(d.missing_minutes, expected_missing);
    EXPECT_EQ(d.minutes_at_or_above, e.above);
  }

  fs::path dir_;
  std::string path_;
  const TimeZone* zone_ = nullptr;
  ReportContext context_;
  Expected clear_, gap_, flagged_;
};

TEST_F(UvReportTest, MonthNumbersAreThoseOfTheStoredMinutes) {
  auto s = reader();
  const MonthReport m = month_report(s, *zone_, date::year{2026} / June);
  ASSERT_EQ(m.days.size(), 30u);
  expect_day(m.days[9], clear_, 0);
  expect_day(m.days[10], gap_, 130);  // 120 never stored + 10 stored as missing
  expect_day(m.days[11], flagged_, 0);
  EXPECT_GT(clear_.above[2], 0);  // the clear day reaches UVI 8: every band is exercised
  for (int d : {0, 8, 12, 29}) {
    EXPECT_FALSE(m.days[d].has_data());
    EXPECT_EQ(m.days[d].missing_minutes, 1440);
    EXPECT_FALSE(m.days[d].peak_uvi);
  }
  const Totals& t = m.totals;
  EXPECT_EQ(t.days, 30);
  EXPECT_EQ(t.days_with_data, 3);
  EXPECT_EQ(t.complete_days, 2);
  EXPECT_NEAR(t.dose_jm2, clear_.dose_jm2 + gap_.dose_jm2 + flagged_.dose_jm2, 1e-6 * t.dose_jm2);
  EXPECT_EQ(t.peak_day, "2026-06-10");
  EXPECT_EQ(t.peak_local_time, hhmm(clear_.peak_minute_of_day));
  EXPECT_EQ(t.missing_minutes, 30 * 1440 - clear_.stored - gap_.stored - flagged_.stored);
  EXPECT_EQ(t.minutes_at_or_above[0], clear_.above[0] + gap_.above[0] + flagged_.above[0]);
  // Days whose peak reached each band, from the test's own peaks.
  for (int b = 0; b < 3; ++b) {
    const double band = std::array{3.0, 6.0, 8.0}[b];
    const int days = (*clear_.peak_uvi >= band) + (*gap_.peak_uvi >= band) + (*flagged_.peak_uvi >= band);
    EXPECT_EQ(t.days_peak_at_or_above[b], days) << "band " << band;
  }
  EXPECT_EQ(t.max_dose_day, "2026-06-10");
}

TEST_F(UvReportTest, DaysAreTheStationsLocalDays) {
  auto s = reader();
  // In UTC, 2026-06-10 starts two hours after the Zurich day: its first 120 minutes are missing
  // and it takes the first 120 of the Zurich 11th.
  auto utc = TimeZone::locate("UTC");
  ASSERT_TRUE(utc);
  const DayReport d = day_report(s, **utc, date::year{2026} / June / 10);
  EXPECT_EQ(d.stored_minutes, 1440);  // 1320 of the 10th (Zurich) + the 11th's first 120
  EXPECT_EQ(d.peak_local_time, hhmm(clear_.peak_minute_of_day - kCestOffsetMin));
  // Across DST the local day has 23 and 25 hours.
  EXPECT_EQ(day_report(s, *zone_, date::year{2026} / date::March / 29).expected_minutes, 1380);
  EXPECT_EQ(day_report(s, *zone_, date::year{2026} / date::October / 25).expected_minutes, 1500);
}

TEST_F(UvReportTest, YearIsTheSumOfItsMonths) {
  auto s = reader();
  const YearReport y = year_report(s, *zone_, date::year{2026});
  ASSERT_EQ(y.months.size(), 12u);
  EXPECT_EQ(y.totals.days, 365);
  EXPECT_EQ(y.totals.days_with_data, 3);
  EXPECT_NEAR(y.totals.dose_jm2, y.months[5].totals.dose_jm2, 1e-9);
  EXPECT_EQ(y.months[4].totals.days_with_data, 0);
  const std::string text = year_text(y, context_);
  std::istringstream lines(text);
  std::string may;
  for (std::string line; std::getline(lines, line);)
    if (line.rfind("2026-05 ", 0) == 0) may = line;
  EXPECT_NE(may.find("no data"), std::string::npos) << text;
  EXPECT_EQ(may.find("0.00"), std::string::npos) << may;
  EXPECT_NE(text.find(fmt::format("{:.2f}", y.totals.dose_jm2 / 100)), std::string::npos) << text;
}

TEST_F(UvReportTest, TextSaysNoDataAndMarksIncompleteDays) {
  auto s = reader();
  const MonthReport m = month_report(s, *zone_, date::year{2026} / June);
  const std::string text = month_text(m, context_);
  std::istringstream lines(text);
  std::string line;
  std::map<std::string, std::string> by_day;
  while (std::getline(lines, line))
    if (line.size() > 3 && std::isdigit(static_cast<unsigned char>(line[0])) && line[2] == ' ') by_day[line.substr(0, 2)] = line;
  ASSERT_EQ(by_day.size(), 30u) << text;
  EXPECT_NE(by_day["01"].find("no data"), std::string::npos);
  EXPECT_EQ(by_day["01"].find("0.00"), std::string::npos) << "a day without data reads as a zero dose: " << by_day["01"];
  EXPECT_NE(by_day["10"].find(fmt::format("{:.2f}", clear_.dose_jm2 / 100)), std::string::npos) << by_day["10"];
  EXPECT_NE(by_day["10"].find(hhmm(clear_.peak_minute_of_day)), std::string::npos);
  EXPECT_EQ(by_day["11"].substr(0, 4), "11 *");  // the day with the gap is marked
  EXPECT_EQ(by_day["10"].substr(0, 4), "10  ");
  EXPECT_NE(text.find("Europe/Zurich"), std::string::npos);
  EXPECT_NE(text.find("Days with data: 3 of 30 (2 complete)"), std::string::npos) << text;

  const std::string html = month_html(m, context_);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html.find("<tr class=\"partial\"><td>11</td>"), std::string::npos);
  EXPECT_NE(html.find("<tr class=\"missing\"><td>01</td><td class=\"nodata\" colspan=\"6\">no data</td>"), std::string::npos);
  // Every <tr> closes: the page's tables stay aligned in a browser.
  std::size_t open = 0, close = 0;
  for (std::size_t p = 0; (p = html.find("<tr", p)) != std::string::npos; ++p) ++open;
  for (std::size_t p = 0; (p = html.find("</tr>", p)) != std::string::npos; ++p) ++close;
  EXPECT_EQ(open, close);
}

TEST_F(UvReportTest, EmptyMonthIsNoDataThroughout) {
  auto s = reader();
  const MonthReport m = month_report(s, *zone_, date::year{2026} / date::February);
  EXPECT_EQ(m.totals.days_with_data, 0);
  EXPECT_EQ(m.totals.missing_minutes, 28 * 1440);
  const std::string text = month_text(m, context_);
  EXPECT_NE(text.find("No stored minutes in this month."), std::string::npos) << text;
  EXPECT_EQ(text.find("0.00"), std::string::npos) << text;
  auto png = month_png(m, context_);
  ASSERT_TRUE(png) << png.message();
}

// Ink: any pixel that is not the background white in the rectangle.
int ink(const render::Image& im, int x0, int y0, int x1, int y1) {
  int n = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const auto c = im.at(x, y);
      if (c != render::Rgb8{255, 255, 255}) ++n;
    }
  return n;
}

TEST_F(UvReportTest, PlotsHaveAxesLabelsAndShowMissingDaysAsSuch) {
  auto s = reader();
  const MonthReport m = month_report(s, *zone_, date::year{2026} / June);
  auto png = month_png(m, context_);
  ASSERT_TRUE(png) << png.message();
  auto im = render::decode_png(*png);
  ASSERT_TRUE(im) << im.message();
  EXPECT_EQ(im->width_px, kPlotWidthPx);
  EXPECT_EQ(im->height_px, kPlotHeightPx);
  const int bottom = kPlotHeightPx - kPlotBottomPx;
  EXPECT_GT(ink(*im, 0, kPlotTopPx, kPlotLeftPx - 10, bottom), 200) << "no tick labels on the dose axis";
  EXPECT_GT(ink(*im, kPlotWidthPx - kPlotRightPx + 10, kPlotTopPx, kPlotWidthPx, bottom), 200) << "no UVI axis labels";
  EXPECT_GT(ink(*im, kPlotLeftPx, bottom + 12, kPlotWidthPx - kPlotRightPx, bottom + 40), 300) << "no day labels";
  EXPECT_GT(ink(*im, 0, 0, kPlotWidthPx, kPlotTopPx - 30), 500) << "no title";
  // Day 1 (no data) is a grey band; day 10's bar is the dose colour just above the x axis.
  const int slot_w = (kPlotWidthPx - kPlotLeftPx - kPlotRightPx - 2) / 30;
  const auto day1 = im->at(kPlotLeftPx + 2 + slot_w / 3, kPlotTopPx + 5);
  EXPECT_EQ(day1, (render::Rgb8{200, 200, 200}));
  const auto day10 = im->at(kPlotLeftPx + 2 + 9 * slot_w + slot_w / 3, bottom - 4);
  EXPECT_EQ(day10, (render::Rgb8{31, 119, 180}));

  const YearReport y = year_report(s, *zone_, date::year{2026});
  auto year = render::decode_png(*year_png(y, context_));
  ASSERT_TRUE(year);
  EXPECT_GT(ink(*year, 0, kPlotTopPx, kPlotLeftPx - 10, bottom), 200);
  EXPECT_GT(ink(*year, kPlotLeftPx, bottom + 12, kPlotWidthPx - kPlotRightPx, bottom + 40), 300) << "no month labels";

  const auto curve = day_curve(s, *zone_, date::year{2026} / June / 11);
  ASSERT_EQ(curve.size(), 1440u);
  EXPECT_FALSE(curve[650].uvi);  // in the gap
  EXPECT_FALSE(curve[725].uvi);  // stored as missing
  ASSERT_TRUE(curve[700 + 100].uvi);
  EXPECT_DOUBLE_EQ(*curve[800].uvi, 40 * bell_wm2(800) * 0.8);
  auto day = render::decode_png(*day_png(curve, date::year{2026} / June / 11, context_));
  ASSERT_TRUE(day);
  EXPECT_GT(ink(*day, kPlotLeftPx, bottom + 12, kPlotWidthPx - kPlotRightPx, bottom + 40), 200) << "no hour labels";
  // The gap at 10:00-12:09 is grey at the top of the plot.
  const int gap_x = kPlotLeftPx + 2 + static_cast<int>(660.0 * (kPlotWidthPx - kPlotLeftPx - kPlotRightPx - 2) / 1440);
  EXPECT_EQ(day->at(gap_x, kPlotTopPx + 5), (render::Rgb8{200, 200, 200}));
}

// Issue 27: the live snapshot's day is in progress. Its minutes after the present one are not
// yet: blank, with a "now" line, where a past day (uvdose report) shows them as missing.
TEST_F(UvReportTest, ADayInProgressLeavesItsLaterMinutesBlankNotMissing) {
  std::vector<CurvePoint> curve(1440);
  for (int i = 0; i < 1440; ++i) {
    curve[i].minute_of_day = i;
    if (i < 600 && i != 300) curve[i].uvi = 2.0;  // minute 300 lost, 600 onwards not (yet) stored
  }
  const int plot_w = kPlotWidthPx - kPlotLeftPx - kPlotRightPx;
  auto x_of = [&](int minute) { return kPlotLeftPx + 2 + static_cast<int>(std::lround(minute * (plot_w - 2) / 1440.0)); };
  const render::Rgb8 grey{200, 200, 200}, white{255, 255, 255}, now{44, 160, 44};
  const int y = kPlotTopPx + 5;  // above the curve (UVI 2 of an axis to at least 6)

  auto past = render::decode_png(*day_png(curve, date::year{2026} / June / 11, context_));
  ASSERT_TRUE(past);
  EXPECT_EQ(past->at(x_of(300), y), grey);
  EXPECT_EQ(past->at(x_of(900), y), grey) << "a past day: minutes without a value are missing";

  auto today = day_png(curve, date::year{2026} / June / 11, context_, 600);
  ASSERT_TRUE(today) << today.message();
  auto live = render::decode_png(*today);
  ASSERT_TRUE(live);
  EXPECT_EQ(live->at(x_of(300), y), grey) << "a minute that was, without a value, is still missing";
  EXPECT_EQ(live->at(x_of(900), y), white) << "a minute not yet come is not drawn as missing";
  EXPECT_EQ(live->at(x_of(1400), y), white);
  EXPECT_EQ(live->at(x_of(600), y), now) << "the present minute's line";
  int now_pixels = 0;
  for (int py = kPlotHeightPx - kPlotBottomPx; py < kPlotHeightPx; ++py)
    for (int px = 0; px < kPlotWidthPx; ++px) now_pixels += live->at(px, py) == now;
  EXPECT_GT(now_pixels, 20) << "the legend names the now line";
}

TEST(DaySpan, MinutesBegunCountTheMinutesOfTheDayUpToThePresentOne) {
  auto zone = TimeZone::locate("Europe/Zurich");
  ASSERT_TRUE(zone);
  const DaySpan span = day_span(**zone, date::year{2024} / June / 21);
  EXPECT_EQ(span.end_utc_s - span.start_utc_s, 86400);
  EXPECT_EQ(minutes_begun(span, span.start_utc_s), 1);
  EXPECT_EQ(minutes_begun(span, span.start_utc_s + 724 * 60), 725);  // 12:04 local
  EXPECT_EQ(minutes_begun(span, span.start_utc_s - 60), 0);
  EXPECT_EQ(minutes_begun(span, span.end_utc_s + 3600), 1440);
  const DaySpan spring = day_span(**zone, date::year{2024} / March / 31);  // 23 hours
  EXPECT_EQ(minutes_begun(spring, spring.end_utc_s - 60), 23 * 60);
}

TEST(RoundAxis, TicksAtRoundValues) {
  const ValueAxis a = round_axis(10.7, 6, 10);
  EXPECT_DOUBLE_EQ(a.step, 2);
  EXPECT_DOUBLE_EQ(a.top, 12);
  const ValueAxis b = round_axis(47.3, 6, 10);
  EXPECT_DOUBLE_EQ(b.step, 10);
  EXPECT_DOUBLE_EQ(b.top, 50);
  const ValueAxis empty = round_axis(std::nan(""), 6, 10);
  EXPECT_DOUBLE_EQ(empty.top, 10);
  EXPECT_DOUBLE_EQ(round_axis(0.3, 6, 10).step, 0.05);
}

TEST_F(UvReportTest, FilesAreWrittenWholeAndAVanishedDirectoryIsAnError) {
  auto s = reader();
  auto files = month_files(s, context_, date::year{2026} / June);
  ASSERT_TRUE(files) << files.message();
  ASSERT_EQ(files->size(), 3u);
  const fs::path out = dir_ / "public";
  fs::create_directories(out);
  ASSERT_TRUE(write_files(out.string(), *files));
  for (const auto& f : *files) {
    std::ifstream in(out / f.name, std::ios::binary);
    const std::string got((std::istreambuf_iterator<char>(in)), {});
    EXPECT_EQ(got, f.bytes) << f.name;
  }
  // Nothing but the three files: no temporary left behind.
  EXPECT_EQ(std::distance(fs::directory_iterator(out), fs::directory_iterator{}), 3);
  fs::remove_all(out);
  const auto gone = write_files(out.string(), *files);
  ASSERT_FALSE(gone);
  EXPECT_NE(gone.message().find((out / "uv-2026-06.txt").string()), std::string::npos) << gone.message();
  if (::geteuid() != 0) {  // root writes anywhere
    fs::create_directories(out);
    fs::permissions(out, fs::perms::owner_read | fs::perms::owner_exec);
    const auto refused = write_files(out.string(), *files);
    EXPECT_FALSE(refused);
    EXPECT_NE(refused.message().find("Permission denied"), std::string::npos) << refused.message();
    fs::permissions(out, fs::perms::owner_all);
    EXPECT_EQ(std::distance(fs::directory_iterator(out), fs::directory_iterator{}), 0);
  }
}

TEST_F(UvReportTest, ReadsWhileTheDaemonHoldsAWriteTransaction) {
  auto writer = store::Store::open(path_);
  ASSERT_TRUE(writer);
  // A minute of the 1st, not committed: a reader sees the committed state and is not blocked.
  writer->connection().exec("BEGIN IMMEDIATE");
  writer->connection().exec(fmt::format(
      "INSERT INTO minute (minute_utc, status, global_wm2, uvi, e_b_wm2, e_d_wm2, e_r_wm2, e_g_wm2, flags, sample_count) "
      "VALUES ({}, 'measured', 0.2, 8, 0, 0.2, 0, 0.2, 0, 6)",
      kJune10LocalMidnightUtcS - 9 * kDayS));
  auto s = reader();
  const MonthReport m = month_report(s, *zone_, date::year{2026} / June);
  EXPECT_FALSE(m.days[0].has_data());
  EXPECT_EQ(m.totals.days_with_data, 3);
  writer->connection().exec("ROLLBACK");
}

TEST(ReportInput, BadPeriodsAreRefusedWithTheExpectedForm) {
  for (const char* bad : {"2026-13", "2026-00", "2026-6", "June", "2026-06-01"}) {
    auto m = parse_month(bad);
    ASSERT_FALSE(m) << bad;
    EXPECT_NE(m.message().find("expected YYYY-MM"), std::string::npos) << m.message();
  }
  EXPECT_TRUE(parse_month("2026-12"));
  EXPECT_FALSE(parse_year("26"));
  EXPECT_FALSE(parse_day("2026-02-30"));
  EXPECT_TRUE(parse_day("2028-02-29"));
}

TEST(ReportInput, AFileThatIsNotAStationDatabaseIsNamed) {
  const fs::path dir = fs::temp_directory_path() / ("uvdose_report_input_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path text = dir / "notes.db";
  std::ofstream(text) << "these are not the minutes you are looking for\n";
  auto a = open_report_database(text.string());
  ASSERT_FALSE(a);
  EXPECT_NE(a.message().find(text.string()), std::string::npos) << a.message();
  // Another application's SQLite file.
  const fs::path other = dir / "other.db";
  {
    auto c = store::Connection::open(other.string(), store::Connection::Mode::read_write_create);
    ASSERT_TRUE(c);
    c->exec("CREATE TABLE recipe (name TEXT)");
  }
  auto b = open_report_database(other.string());
  ASSERT_FALSE(b);
  EXPECT_NE(b.message().find("not a uvdose station database"), std::string::npos) << b.message();
  auto c = open_report_database((dir / "absent.db").string());
  ASSERT_FALSE(c);
  EXPECT_NE(c.message().find("no such file"), std::string::npos) << c.message();
  EXPECT_FALSE(fs::exists(dir / "absent.db"));  // a reader never creates a database
  fs::remove_all(dir);
}

}  // namespace
}  // namespace uvdose::report
