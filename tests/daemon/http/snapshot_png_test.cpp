// /snapshot.png's picture (daemon/http/snapshot_png.cpp) drawn directly: which profiles and
// zones it shows, so that a zone without a dose is never ranked among the "most exposed".
#include "daemon/http/snapshot_png.hpp"

#include <gtest/gtest.h>

#include "engine/render/image.hpp"

namespace uvdose::http {
namespace {

daemon::Snapshot snapshot_with(std::vector<daemon::ProfileSnapshot> profiles) {
  daemon::Snapshot s;
  s.station_name = "Test station";
  s.timezone = "Europe/Zurich";
  s.station_day = "2024-06-21";
  store::MinuteRow m;
  m.minute_utc_s = 1718964240;  // 2024-06-21T10:04:00Z, 12:04 in Zurich
  m.uvi = 7.2;
  s.minute = m;
  s.profiles = std::move(profiles);
  return s;
}

daemon::ProfileSnapshot profile(std::string name, std::vector<std::pair<std::string, double>> zone_doses_jm2) {
  daemon::ProfileSnapshot p;
  p.name = std::move(name);
  p.local_day = "2024-06-21";
  p.timezone = "Europe/Zurich";
  p.med_jm2 = 250;
  p.skin_type = 2;
  for (auto& [zone, dose_jm2] : zone_doses_jm2) {
    daemon::ZoneSnapshot z{};
    z.zone = zone;
    z.total_jm2 = dose_jm2;
    z.percent_med = 100 * dose_jm2 / p.med_jm2;
    p.zones.push_back(z);
  }
  return p;
}

render::Image picture(const daemon::Snapshot& s) {
  auto zone = TimeZone::locate("Europe/Zurich");
  EXPECT_TRUE(zone) << zone.message();
  auto png = render_snapshot_png(s, {}, **zone, date::year_month_day{date::year{2024} / 6 / 21});
  EXPECT_TRUE(png) << png.message();
  auto image = render::decode_png(*png);
  EXPECT_TRUE(image) << image.message();
  return *image;
}

TEST(SnapshotPng, ZonesWithoutADoseAreNotAmongTheMostExposed) {
  const auto with_zero = picture(snapshot_with({profile("gardener", {{"forehead", 42}, {"nose", 0}, {"chin", 0}})}));
  const auto without = picture(snapshot_with({profile("gardener", {{"forehead", 42}})}));
  ASSERT_EQ(with_zero.height_px, without.height_px) << "the zeros drew bars";
  EXPECT_EQ(with_zero.rgb, without.rgb);
}

TEST(SnapshotPng, AProfileWithoutAnyDoseYetSaysSoInOneLine) {
  const auto alone = picture(snapshot_with({profile("gardener", {{"forehead", 42}})}));
  const auto both =
      picture(snapshot_with({profile("gardener", {{"forehead", 42}}), profile("office", {{"forehead", 0}, {"nose", 0}})}));
  ASSERT_EQ(both.height_px, alone.height_px + kSnapshotNoDoseHeightPx);
  int dark = 0;  // the block has its title and line: dark pixels, not a blank band
  for (int y = alone.height_px; y < both.height_px; ++y)
    for (int x = 0; x < both.width_px; ++x) dark += both.at(x, y)[0] < 128 ? 1 : 0;
  EXPECT_GT(dark, 500);
}

}  // namespace
}  // namespace uvdose::http
