// The merge: shards' yearly and monthly files concatenated per station and profile in time order,
// and per station, profile and zone the mean yearly dose across the years with its uncertainty.
#include "campaign/merge.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "common/atomic_file.hpp"
#include "campaign/merge_summary.hpp"
#include "campaign/shard_state.hpp"
#include "expose/expose_report.hpp"
#include "engine/dose/accumulator.hpp"
#include "engine/dose/uncertainty.hpp"

namespace uvdose::campaign {
namespace {

namespace fs = std::filesystem;

Result<std::string> read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(path + ": cannot read");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The rows of a shard's *_zone_doses.csv (its header checked), each prefixed "station,profile,".
Status append_rows(const std::string& path, const std::string& prefix, std::string& csv) {
  auto text = read_text(path);
  if (!text) return text.error();
  if (text->rfind(cli::kZoneDoseCsvHeader, 0) != 0) return make_error(path + ":1: not a zone dose CSV (unexpected header)");
  std::istringstream lines(text->substr(std::string_view(cli::kZoneDoseCsvHeader).size()));
  for (std::string line; std::getline(lines, line);)
    if (!line.empty()) csv += prefix + line + "\n";
  return Ok{};
}

Result<nlohmann::json> read_json(const std::string& path) {
  auto text = read_text(path);
  if (!text) return text.error();
  auto j = nlohmann::json::parse(*text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return make_error(path + ": not a JSON object");
  return j;
}

// Per zone across a station's and profile's years.
struct ZoneYears {
  int years = 0;
  long days = 0;
  double sum_total_jm2 = 0, min_total_jm2 = 0, max_total_jm2 = 0, sum_pct_med = 0;
  // The years' ambient outdoor doses: the campaign's exposure ratio is the sum of the zone's
  // yearly doses over the sum of these (a dose-weighted mean, not a mean of yearly ratios).
  // A shard written before the ambient existed has none: then the ratio is unknown (null).
  double sum_ambient_outdoor_jm2 = 0;
  bool ambient_known = true;
  // The years' budgets, source by source: a shard is one year of a station and profile, so the
  // years are disjoint sets of days and combine by the budget's own day-to-day rule (calibration,
  // cosine, view factors, body resolution, albedo linearly; split and bearings in quadrature). A
  // shard without u_jm2_by_source (written before the budget) makes the summary's U95 unknown.
  dose::UncertaintySum u_years;
  bool u_known = true;
};

// A shard's zone budget from its yearly JSON (u_jm2_by_source, per source by name); empty when absent.
std::optional<dose::ZoneUncertainty> zone_uncertainty(const nlohmann::json& zone) {
  const auto by_source = zone.find("u_jm2_by_source");
  if (by_source == zone.end() || !by_source->is_object()) return std::nullopt;
  dose::ZoneUncertainty u;
  for (int i = 0; i < dose::kUncertaintySourceCount; ++i) {
    const auto v = by_source->find(std::string(dose::to_string(static_cast<dose::UncertaintySource>(i))));
    if (v == by_source->end() || !v->is_number()) return std::nullopt;
    u.u_jm2_by_source[static_cast<std::size_t>(i)] = v->get<double>();
  }
  return u;
}

// The uncertainty of the mean yearly dose: the years' sum divided by their number.
std::optional<dose::ZoneUncertainty> mean_yearly_uncertainty(const ZoneYears& zy) {
  if (!zy.u_known || zy.years == 0) return std::nullopt;
  dose::ZoneUncertainty u = zy.u_years.total();
  for (double& x : u.u_jm2_by_source) x /= zy.years;
  return u;
}

// Empty when unknown or without an outdoor ambient (dose::exposure_ratio).
std::optional<double> mean_ratio(const ZoneYears& zy) {
  return zy.ambient_known ? dose::exposure_ratio(zy.sum_total_jm2, zy.sum_ambient_outdoor_jm2) : std::nullopt;
}

}  // namespace

int merge_campaign(const Manifest& m, std::ostream& out, std::ostream& err) {
  // Completeness first: nothing is written from a partial campaign.
  int missing = 0;
  for (const Shard& s : m.shards) {
    const ShardStatus st = shard_status(m, s);
    if (st.state == ShardState::done) continue;
    if (missing++ == 0) err << "uvdose campaign merge: the campaign is not complete:\n";
    err << fmt::format("  shard {} ({}): {}{}\n", s.index, s.id, to_string(st.state), st.detail.empty() ? "" : ": " + st.detail);
  }
  if (missing > 0) {
    err << fmt::format("uvdose campaign merge: {} of {} shards not done; run them (resubmit the array, or `uvdose campaign run`) "
                       "and merge again\n", missing, m.shards.size());
    return 1;
  }
  struct Series {
    std::string yearly_csv, monthly_csv;
    nlohmann::json years = nlohmann::json::array(), months = nlohmann::json::array();
    int skin_type = 0;
    std::vector<std::string> shards;
  };
  std::map<std::pair<std::string, std::string>, Series> series;  // (station, profile)
  std::map<std::tuple<std::string, std::string, std::string>, ZoneYears> zones;  // (station, profile, zone)
  const std::string csv_header = std::string("station,profile,") + cli::kZoneDoseCsvHeader;
  for (const Shard& s : m.shards) {
    const std::string dir = m.shard_dir(s);
    Series& ser = series[{s.station, s.profile}];
    const std::string prefix = s.station + "," + s.profile + ",";
    for (auto [name, csv] : {std::pair{"yearly", &ser.yearly_csv}, std::pair{"monthly", &ser.monthly_csv}})
      if (auto st = append_rows(dir + "/" + name + "_zone_doses.csv", prefix, *csv); !st) {
        err << "uvdose campaign merge: shard " << s.index << ": " << st.message() << "\n";
        return 1;
      }
    auto yearly = read_json(dir + "/yearly_zone_doses.json");
    auto monthly = read_json(dir + "/monthly_zone_doses.json");
    if (!yearly || !monthly) {
      err << "uvdose campaign merge: shard " << s.index << ": " << (!yearly ? yearly.message() : monthly.message()) << "\n";
      return 1;
    }
    try {
      ser.skin_type = yearly->at("skin_type").get<int>();
      for (const auto& y : yearly->at("years")) {
        ser.years.push_back(y);
        for (const auto& z : y.at("zones")) {
          ZoneYears& zy = zones[{s.station, s.profile, z.at("zone").get<std::string>()}];
          const double total = z.at("total_jm2").get<double>();
          zy.min_total_jm2 = zy.years == 0 ? total : std::min(zy.min_total_jm2, total);
          zy.max_total_jm2 = zy.years == 0 ? total : std::max(zy.max_total_jm2, total);
          ++zy.years;
          zy.days += y.at("days").get<long>();
          zy.sum_total_jm2 += total;
          zy.sum_pct_med += z.at("total_pct_med").get<double>();
          const auto ambient = y.find("ambient_outdoor_jm2");
          if (ambient != y.end() && ambient->is_number()) zy.sum_ambient_outdoor_jm2 += ambient->get<double>();
          else zy.ambient_known = false;
          if (const auto u = zone_uncertainty(z)) zy.u_years.add(*u);
          else zy.u_known = false;
        }
      }
      for (const auto& mo : monthly->at("months")) ser.months.push_back(mo);
    } catch (const nlohmann::json::exception& e) {  // a shard's JSON missing a key or of another shape
      err << "uvdose campaign merge: shard " << s.index << ": " << dir << "/yearly_zone_doses.json: " << e.what() << "\n";
      return 1;
    }
    ser.shards.push_back(s.id);
  }
  const fs::path merged = fs::path(m.output_dir) / "merged";
  auto write = [&](const fs::path& path, const std::string& text) -> bool {
    std::error_code ec;
    fs::create_directories(path.parent_path(), ec);
    if (auto st = write_file_atomically(path.string(), text); !st) {
      err << "uvdose campaign merge: " << st.message() << "\n";
      return false;
    }
    return true;
  };
  for (const auto& [key, ser] : series) {
    const fs::path dir = merged / key.first / key.second;
    const nlohmann::ordered_json head = {{"station", key.first}, {"profile", key.second}, {"skin_type", ser.skin_type}, {"shards", ser.shards}};
    nlohmann::ordered_json yearly = head, monthly = head;
    yearly["years"] = ser.years;
    monthly["months"] = ser.months;
    if (!write(dir / "yearly_zone_doses.csv", csv_header + ser.yearly_csv) ||
        !write(dir / "monthly_zone_doses.csv", csv_header + ser.monthly_csv) ||
        !write(dir / "yearly_zone_doses.json", yearly.dump(1) + "\n") || !write(dir / "monthly_zone_doses.json", monthly.dump(1) + "\n"))
      return 1;
  }
  // The summary across stations: per station, profile and zone, the mean yearly dose, each
  // series' zones highest dose first (the files and the table in that one order).
  std::vector<ZoneSummaryRow> summary_rows;
  for (const auto& [key, zy] : zones) {
    const auto& [station, profile, zone] = key;
    ZoneSummaryRow r{station, profile, zone, zy.years, zy.days, zy.sum_total_jm2 / zy.years, zy.sum_pct_med / zy.years,
                     zy.min_total_jm2, zy.max_total_jm2, std::nullopt, mean_ratio(zy), std::nullopt, std::nullopt};
    if (zy.ambient_known) r.mean_yearly_ambient_outdoor_jm2 = zy.sum_ambient_outdoor_jm2 / zy.years;
    if (const std::optional<dose::ZoneUncertainty> u = mean_yearly_uncertainty(zy)) {
      r.mean_yearly_u_jm2 = u->u_jm2();
      r.mean_yearly_U95_jm2 = u->U95_jm2();
    }
    summary_rows.push_back(std::move(r));
  }
  sort_by_dose(summary_rows);
  std::string csv = "station,profile,zone,years,days,mean_yearly_total_jm2,mean_yearly_total_sed,mean_yearly_total_pct_med,"
                    "min_yearly_total_jm2,max_yearly_total_jm2,mean_yearly_ambient_outdoor_jm2,exposure_ratio,mean_yearly_u_jm2,"
                    "mean_yearly_U95_jm2\n";
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  const auto text = [](const std::optional<double>& v, const char* spec) { return v ? fmt::format(fmt::runtime(spec), *v) : std::string(); };
  const auto json_of = [](const std::optional<double>& v) { return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr); };
  for (const ZoneSummaryRow& r : summary_rows) {
    const double mean = r.mean_yearly_jm2;
    csv += fmt::format("{},{},{},{},{},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{},{},{},{}\n", r.station, r.profile, r.zone, r.years,
                       r.days, mean, dose::jm2_to_sed(mean), r.mean_yearly_pct_med, r.min_yearly_jm2, r.max_yearly_jm2,
                       text(r.mean_yearly_ambient_outdoor_jm2, "{:.10g}"), text(r.exposure_ratio, "{:.6g}"),
                       text(r.mean_yearly_u_jm2, "{:.10g}"), text(r.mean_yearly_U95_jm2, "{:.10g}"));
    rows.push_back({{"station", r.station}, {"profile", r.profile}, {"zone", r.zone}, {"years", r.years}, {"days", r.days},
                    {"mean_yearly_total_jm2", mean}, {"mean_yearly_total_sed", dose::jm2_to_sed(mean)},
                    {"mean_yearly_total_pct_med", r.mean_yearly_pct_med}, {"min_yearly_total_jm2", r.min_yearly_jm2},
                    {"max_yearly_total_jm2", r.max_yearly_jm2}, {"mean_yearly_ambient_outdoor_jm2", json_of(r.mean_yearly_ambient_outdoor_jm2)},
                    {"exposure_ratio", json_of(r.exposure_ratio)}, {"mean_yearly_u_jm2", json_of(r.mean_yearly_u_jm2)},
                    {"mean_yearly_U95_jm2", json_of(r.mean_yearly_U95_jm2)}});
  }
  SkinTypes skin_types;
  for (const auto& [key, ser] : series) skin_types[key] = ser.skin_type;
  const std::string table = summary_table(summary_rows, skin_types);
  // Per series, its chart beside its merged files (the rows of one series are contiguous).
  for (std::size_t i = 0; i < summary_rows.size();) {
    std::size_t j = i;
    while (j < summary_rows.size() && summary_rows[j].station == summary_rows[i].station &&
           summary_rows[j].profile == summary_rows[i].profile)
      ++j;
    const std::vector<ZoneSummaryRow> one(summary_rows.begin() + static_cast<long>(i), summary_rows.begin() + static_cast<long>(j));
    auto png = zone_doses_png(one, skin_types[{one.front().station, one.front().profile}]);
    if (!png) {
      err << "uvdose campaign merge: " << one.front().station << "/" << one.front().profile << ": " << png.message() << "\n";
      return 1;
    }
    if (!write(merged / one.front().station / one.front().profile / "zone_doses.png", *png)) return 1;
    i = j;
  }
  const nlohmann::ordered_json summary = {{"campaign", m.campaign_name}, {"shards", m.shards.size()}, {"rows", rows}};
  if (!write(merged / "summary.csv", csv) || !write(merged / "summary.json", summary.dump(1) + "\n") ||
      !write(merged / "summary.txt", table))
    return 1;
  out << table << "\n";
  out << fmt::format("Merged {} shards of {} station-profile series into {}\n", m.shards.size(), series.size(), merged.string());
  return 0;
}

}  // namespace uvdose::campaign
