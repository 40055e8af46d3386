// The merge summary's order, table and chart (merge_summary.hpp); the chart is render's bar chart.
#include "campaign/merge_summary.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <tuple>

#include "engine/dose/accumulator.hpp"
#include "engine/dose/dose_text.hpp"
#include "engine/render/chart.hpp"

namespace uvdose::campaign {

void sort_by_dose(std::vector<ZoneSummaryRow>& rows) {
  std::sort(rows.begin(), rows.end(), [](const ZoneSummaryRow& a, const ZoneSummaryRow& b) {
    return std::tie(a.station, a.profile, b.mean_yearly_jm2, a.zone) < std::tie(b.station, b.profile, a.mean_yearly_jm2, b.zone);
  });
}

std::string zone_words(const std::string& zone_id) {
  std::string w = zone_id;
  std::replace(w.begin(), w.end(), '_', ' ');
  return w;
}

std::string summary_table(const std::vector<ZoneSummaryRow>& rows, const SkinTypes& skin_types) {
  std::string t;
  const std::pair<std::string, std::string>* last = nullptr;
  std::pair<std::string, std::string> key;
  for (const ZoneSummaryRow& r : rows) {
    if (!last || key != std::pair{r.station, r.profile}) {
      key = {r.station, r.profile};
      last = &key;
      const auto st = skin_types.find(key);
      const int skin = st == skin_types.end() ? 0 : st->second;
      const std::string med = skin >= 1 && skin <= 6
                                  ? fmt::format("skin type {}: 1 MED = {:g} J/m2", skin, dose::skin_type_med_jm2(skin))
                                  : std::string("skin type unknown");
      t += fmt::format("\nstation {}, profile {}: mean over {} year(s), highest dose first ({}; 1 SED = 100 J/m2)\n",
                       r.station, r.profile, r.years, med);
      t += fmt::format("  {:<26} {:>16} {:>14} {:>12} {:>12} {:>15}\n", "zone", "dose J/m2/year", "U95 J/m2/year",
                       "SED/year", "% MED/year", "exposure ratio");
    }
    t += fmt::format("  {:<26} {:>16.1f} {:>14} {:>12.2f} {:>12.1f} {:>15}\n", zone_words(r.zone), r.mean_yearly_jm2,
                     r.mean_yearly_U95_jm2 ? fmt::format("{:.1f}", *r.mean_yearly_U95_jm2) : std::string("-"),
                     dose::jm2_to_sed(r.mean_yearly_jm2), r.mean_yearly_pct_med,
                     r.exposure_ratio ? fmt::format("{:.3f}", *r.exposure_ratio) : std::string("-"));
  }
  return t;
}

Result<std::string> zone_doses_png(const std::vector<ZoneSummaryRow>& series_rows, int skin_type) {
  if (series_rows.empty()) return make_error("zone_doses_png: no zones to draw");
  const ZoneSummaryRow& first = series_rows.front();
  render::HorizontalBarChart chart;
  chart.title = fmt::format("Mean yearly UV dose per zone: {} at {}", first.profile, first.station);
  chart.subtitle = fmt::format("{} year(s), {} day(s). 1 SED = 100 J/m2{}", first.years, first.days,
                               skin_type >= 1 && skin_type <= 6
                                   ? fmt::format(", 1 MED = {:g} J/m2 (skin type {})", dose::skin_type_med_jm2(skin_type), skin_type)
                                   : std::string());
  chart.axis_name = "mean yearly dose, SED per year (erythemally weighted)";
  for (const ZoneSummaryRow& r : series_rows)
    chart.bars.push_back({zone_words(r.zone), dose::jm2_to_sed(r.mean_yearly_jm2), dose::rounded_not_zero(r.mean_yearly_pct_med / 100, 1) + " MED"});
  return render::horizontal_bars_png(chart);
}

}  // namespace uvdose::campaign
