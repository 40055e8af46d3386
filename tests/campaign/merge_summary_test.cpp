// The campaign merge's summary for people: zones highest dose first per station and profile,
// headers with units, the bar chart PNG (decoded), and the ETA arithmetic of the progress lines.
#include <gtest/gtest.h>

#include <cstdlib>

#include "campaign/eta.hpp"
#include "campaign/merge_summary.hpp"
#include "engine/render/image.hpp"

namespace uvdose::campaign {
namespace {

ZoneSummaryRow row(const std::string& station, const std::string& profile, const std::string& zone, double jm2) {
  ZoneSummaryRow r;
  r.station = station;
  r.profile = profile;
  r.zone = zone;
  r.years = 2;
  r.days = 731;
  r.mean_yearly_jm2 = jm2;
  r.mean_yearly_pct_med = jm2 / 250 * 100;
  r.exposure_ratio = jm2 / 200000;
  return r;
}

std::vector<ZoneSummaryRow> rows() {
  return {row("payerne", "walker", "chest", 30000), row("alpine", "sitter", "nose", 9000),
          row("payerne", "walker", "skull_top", 90000), row("payerne", "walker", "foot_sole_left", 10),
          row("alpine", "sitter", "ear_left", 12000), row("payerne", "walker", "cheek_right", 30000)};
}

TEST(MergeSummary, SortsEachSeriesByDoseHighestFirst) {
  auto r = rows();
  sort_by_dose(r);
  std::vector<std::string> order;
  for (const auto& x : r) order.push_back(x.station + "/" + x.zone);
  EXPECT_EQ(order, (std::vector<std::string>{"alpine/ear_left", "alpine/nose", "payerne/skull_top", "payerne/cheek_right",
                                             "payerne/chest", "payerne/foot_sole_left"}));  // a tie by zone name
}

TEST(MergeSummary, TableHasAHeadingPerSeriesAndUnitsInItsHeaders) {
  auto r = rows();
  sort_by_dose(r);
  const std::string t = summary_table(r, {{{"payerne", "walker"}, 2}, {{"alpine", "sitter"}, 1}});
  EXPECT_NE(t.find("station payerne, profile walker: mean over 2 year(s), highest dose first (skin type 2: 1 MED = 250 J/m2"),
            std::string::npos) << t;
  EXPECT_NE(t.find("skin type 1: 1 MED = 200 J/m2"), std::string::npos) << t;
  for (const char* header : {"dose J/m2/year", "U95 J/m2/year", "SED/year", "% MED/year", "exposure ratio"})
    EXPECT_NE(t.find(header), std::string::npos) << header;
  EXPECT_NE(t.find("foot sole left"), std::string::npos) << "zone ids in words, left and right spelled";
  EXPECT_LT(t.find("skull top"), t.find("chest"));
  EXPECT_NE(t.find("900.00"), std::string::npos) << "90000 J/m2 is 900 SED: " << t;
}

TEST(MergeSummary, ChartIsAPngOfOneBarPerZoneLongestFirst) {
  auto r = rows();
  sort_by_dose(r);
  const std::vector<ZoneSummaryRow> walker(r.begin() + 2, r.end());
  auto png = zone_doses_png(walker, 2);
  ASSERT_TRUE(png) << png.message();
  ASSERT_GT(png->size(), 8u);
  EXPECT_EQ(png->substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  auto img = render::decode_png(*png);
  ASSERT_TRUE(img) << img.message();
  EXPECT_EQ(img->width_px, 1200);
  if (const char* keep = std::getenv("UVDOSE_ARTEFACT_DIR")) (void)render::write_bytes(std::string(keep) + "/campaign_zone_doses.png", *png);
  // Bar-blue pixels per row: the top bar (skull top, 900 SED) is the longest, the last (0.1 SED) the shortest.
  std::vector<int> blue_per_row;
  for (int y = 0; y < img->height_px; ++y) {
    int n = 0;
    for (int x = 0; x < img->width_px; ++x) {
      const auto c = img->at(x, y);
      n += c == render::Rgb8{31, 119, 180};
    }
    if (n > 0) blue_per_row.push_back(n);
  }
  ASSERT_FALSE(blue_per_row.empty());
  EXPECT_GT(blue_per_row.front(), 100 * blue_per_row.back());
  EXPECT_GE(blue_per_row.back(), 2) << "a dose above zero stays visible";
  auto more = walker;
  for (int i = 0; i < 20; ++i) more.push_back(row("payerne", "walker", "z" + std::to_string(i), 5));
  auto taller = render::decode_png(*zone_doses_png(more, 2));
  ASSERT_TRUE(taller);
  EXPECT_EQ(taller->height_px - img->height_px, 20 * 22) << "22 px per bar";
  EXPECT_FALSE(zone_doses_png({}, 2));
}

TEST(CampaignEta, IsTheFinishedMeanTimesTheShardsLeftOverTheWorkers) {
  EXPECT_FALSE(eta_seconds(10, 0, 0, 4)) << "nothing finished: no estimate";
  EXPECT_DOUBLE_EQ(*eta_seconds(10, 4, 400, 1), 1000);  // mean 100 s
  EXPECT_DOUBLE_EQ(*eta_seconds(10, 4, 400, 4), 250);
  EXPECT_DOUBLE_EQ(*eta_seconds(10, 4, 400, 0), 1000) << "none running: one at a time";
  EXPECT_DOUBLE_EQ(*eta_seconds(0, 4, 400, 2), 0);
  EXPECT_EQ(format_duration(44.2), "45 s");
  EXPECT_EQ(format_duration(60), "1 min");
  EXPECT_EQ(format_duration(61), "2 min");
  EXPECT_EQ(format_duration(3 * 3600 + 5 * 60), "3 h 05 min");
  EXPECT_EQ(format_duration(50 * 3600), "2 d 02 h");
  EXPECT_EQ(format_duration(-1), "unknown");
}

}  // namespace
}  // namespace uvdose::campaign
