// The campaign merge's summary for people: per station and profile, zones sorted by dose (highest
// first) in a table whose headers carry their units, and a bar chart PNG of the same zones. The
// merge (merge.cpp) gathers the rows; this file orders and presents them.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "common/result.hpp"

namespace uvdose::campaign {

struct ZoneSummaryRow {
  std::string station, profile, zone;
  int years = 0;
  long days = 0;
  double mean_yearly_jm2 = 0, mean_yearly_pct_med = 0, min_yearly_jm2 = 0, max_yearly_jm2 = 0;
  std::optional<double> mean_yearly_ambient_outdoor_jm2, exposure_ratio;  // unknown for old shards
  // The shards' (years') uncertainty budgets combined (k = 1 and k = 2); unknown when a shard has none.
  std::optional<double> mean_yearly_u_jm2, mean_yearly_U95_jm2;
};

// Station, then profile (both ascending), then the mean yearly dose, highest first; a tie by zone.
void sort_by_dose(std::vector<ZoneSummaryRow>& rows);

// The text table: a heading per station and profile (its skin type's MED named), then one line
// per zone in the rows' order under headers with units (J/m2, SED, % MED, exposure ratio).
// `skin_types`: the Fitzpatrick type of each (station, profile) series' MED.
using SkinTypes = std::map<std::pair<std::string, std::string>, int>;
std::string summary_table(const std::vector<ZoneSummaryRow>& rows, const SkinTypes& skin_types);

// One series' chart: its rows (one station and profile, in the order to draw) as horizontal bars
// of the mean yearly dose in SED, each annotated with its MEDs per year; title and axis name with units.
Result<std::string> zone_doses_png(const std::vector<ZoneSummaryRow>& series_rows, int skin_type);

// "upper_arm_outer_left" -> "upper arm outer left": the chart's and table's words for a zone id.
std::string zone_words(const std::string& zone_id);

}  // namespace uvdose::campaign
