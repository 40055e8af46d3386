// Reading of a campaign file with the project's strict TOML reader: unknown keys refused, every
// value range-checked, stations' archive options checked as `uvdose expose` checks its flags.
#include "campaign/campaign_file.hpp"

#include <cctype>
#include <filesystem>
#include <set>

#include "common/time.hpp"
#include "common/time_zone.hpp"
#include "common/toml_reader.hpp"

namespace uvdose::campaign {
namespace {

namespace fs = std::filesystem;

// A path of the campaign file, relative to the file's own folder unless absolute.
std::string resolve_path(const fs::path& base, const std::string& p) {
  if (p.empty()) return p;
  const fs::path path(p);
  return (path.is_absolute() ? path : base / path).lexically_normal().string();
}

// A TOML date (2020-01-01) or the same as a string.
date::year_month_day read_date(TomlReader& r, std::string_view key) {
  TomlValue v = r.required(key, "a date such as 2020-01-01");
  if (const auto* d = v.node().as_date()) {
    const toml::date t = d->get();
    const date::year_month_day ymd{date::year{t.year}, date::month{t.month}, date::day{t.day}};
    if (!ymd.ok()) v.fail("not a calendar date");
    return ymd;
  }
  if (v.node().is_string()) {
    if (auto day = parse_iso_day(v.string())) return date::year_month_day{*day};
    v.fail("'" + v.string() + "' is not a date such as 2020-01-01");
  }
  v.fail("expected a date such as 2020-01-01");
}

void check_id(TomlReader& r, std::string_view key, const std::string& id) {
  if (!is_identifier(id))
    r.fail(key, "'" + id + "' is not an identifier (1 to 64 of A-Z a-z 0-9 _ -): it names folders and shards");
}

StationSource read_station(TomlReader& r, const fs::path& base) {
  StationSource s;
  s.line = r.line();
  s.id = r.required_string("id");
  check_id(r, "id", s.id);
  for (const std::string& f : r.strings("files")) s.files.push_back(resolve_path(base, f));
  s.database = resolve_path(base, r.string("database", ""));
  if (s.files.empty() == s.database.empty())
    r.fail_table("give one of files = [...] (archive files, directories or globs) or database = \"...\"");
  cli::ArchiveCliOptions& a = s.archive;
  a.format = r.choice("format", "csv", {"woudc", "bsrn", "toa5", "inexes", "csv"});
  a.unit = r.choice("unit", "w/m2", {"w/m2", "mw/m2", "med/h", "uvi"});
  a.time_is = r.optional_choice("time_is", {"start", "end"}).value_or("");
  a.time_zone = r.string("time_zone", "");
  a.columns = r.strings("columns");
  if (auto w = r.get("weighting")) {
    if (w->node().is_string()) a.weighting = w->choice({"erythemal"});
    else a.weighting = std::to_string(w->number(0, 1e6));
  }
  a.max_step_min = static_cast<int>(r.integer("max_step_min", a.max_step_min, 1, 1440));
  a.use_file_sun = r.boolean("use_file_sun", false);
  s.station_config = resolve_path(base, r.string("station_config", ""));
  const bool has_site = r.has("latitude_deg") || r.has("longitude_deg") || r.has("elevation_m");
  if (has_site) {
    if (!s.station_config.empty()) r.fail("latitude_deg", "give station_config or latitude_deg/longitude_deg, not both");
    s.site = archive::FilePosition{r.required_number("latitude_deg", -90, 90), r.required_number("longitude_deg", -180, 180),
                                   r.number("elevation_m", 0, -1000, 9000)};
  }
  s.albedo = r.optional_number("albedo", 0, 1);
  s.diffuse_fraction = r.optional_number("diffuse_fraction", 0, 1);
  s.profile_time_zone = r.string("profile_time_zone", "");
  if (!s.profile_time_zone.empty() && !TimeZone::locate(s.profile_time_zone))
    r.fail("profile_time_zone", "unknown time zone '" + s.profile_time_zone + "' (an IANA name such as \"Australia/Sydney\")");
  // The same checks as the flags of `uvdose expose` (a TOA5 table without a column map, ...).
  archive::ReaderOptions reader;
  archive::ArchiveMerge::Period unused;
  if (auto st = cli::resolve(a, reader, unused); !st) r.fail_table(st.message());
  r.finish();
  return s;
}

EngineSettings read_engine(std::optional<TomlReader> r, const fs::path& base) {
  EngineSettings e;
  if (!r) return e;
  auto& b = e.body;
  b.body = *geometry::parse_body_kind(r->choice("body", std::string(to_string(b.body)), geometry::body_kind_names()));
  b.resolution = r->string("resolution", std::string(geometry::default_resolution(b.body)));
  b.height_m = r->number("height_m", b.height_m, 0.5, 2.5);
  b.build = r->number("build", b.build, 0.6, 1.6);
  b.visibility.directions = static_cast<int>(r->integer("directions", b.visibility.directions, 8, 65536));
  e.ground_directions = static_cast<int>(r->integer("ground_directions", 0, 0, 65536));
  b.visibility.threads = static_cast<int>(r->integer("threads", 1, 0, 1024));
  b.visibility.cache_dir = resolve_path(base, r->string("cache_dir", ""));
  e.mu_min = r->number("mu_min", e.mu_min, 0.001, 0.5);
  e.albedo = r->number("albedo", e.albedo, 0, 1);
  e.direct_table_step_deg = r->number("direct_table_step_deg", e.direct_table_step_deg, 0, 10);
  e.sky_model = *sky::parse_sky_model(r->choice("sky_model", std::string(sky::to_string(e.sky_model)), {"isotropic", "brunger_hooper"}));
  e.zones = r->strings("zones");
  if (auto s = exposure::check_body_settings(b); !s) r->fail("resolution", s.message());
  r->finish();
  return e;
}

SlurmSettings read_slurm(std::optional<TomlReader> r) {
  SlurmSettings s;
  if (!r) return s;
  s.max_parallel = static_cast<int>(r->integer("max_parallel", 0, 0, 1000000));
  s.partition = r->string("partition", "");
  s.account = r->string("account", "");
  s.modules = r->strings("modules");
  s.sbatch_extra = r->strings("sbatch_extra");
  for (const auto& line : s.sbatch_extra)
    if (line.rfind("--", 0) != 0 || line.find('\n') != std::string::npos)
      r->fail("sbatch_extra", "'" + line + "' is not one sbatch option such as --qos=short");
  s.time_limit_factor = r->number("time_limit_factor", s.time_limit_factor, 1, 100);
  s.min_time_limit_min = static_cast<int>(r->integer("min_time_limit_min", s.min_time_limit_min, 1, 100000));
  s.seconds_per_profile_year = r->optional_number("seconds_per_profile_year", 0.001, 1e7);
  if (auto m = r->optional_integer("memory_mb", 16, 10000000)) s.memory_mb = static_cast<int>(*m);
  r->finish();
  return s;
}

}  // namespace

namespace {

// The campaign of a parsed document (throws ConfigError).
Campaign read_campaign(const toml::table& root, const std::string& file) {
  TomlReader doc(root, file);
  Campaign c;
  c.file = fs::absolute(file).lexically_normal().string();
  const fs::path base = fs::path(c.file).parent_path();
  c.name = doc.string("name", fs::path(file).stem().string());
  if (!is_identifier(c.name, true)) doc.fail("name", "'" + c.name + "' is not a name of A-Z a-z 0-9 _ - . (it names the Slurm job)");
  c.output_dir = resolve_path(base, doc.required_string("output"));
  {
    TomlReader p = doc.required_table("period");
    c.from = read_date(p, "from");
    c.to = read_date(p, "to");
    if (date::sys_days(c.to) <= date::sys_days(c.from)) p.fail("to", "must be after period.from");
    p.finish();
  }
  if (auto p = doc.optional_table("plan")) {
    if (auto y = p->get("years_per_shard")) {
      if (y->node().is_string()) y->choice({"auto"});
      else c.years_per_shard = static_cast<int>(y->integer(1, 1000));
    }
    c.min_shard_seconds = p->number("min_shard_seconds", c.min_shard_seconds, 0, 1e7);
    p->finish();
  }
  std::set<std::string> ids;
  for (TomlReader& s : doc.required_tables("station")) {
    c.stations.push_back(read_station(s, base));
    if (!ids.insert(c.stations.back().id).second) s.fail("id", "station '" + c.stations.back().id + "' is given twice");
  }
  TomlValue profiles = doc.required("profiles", "a list of activity profile files");
  std::set<std::string> profile_ids;
  for (const TomlValue& p : profiles.array()) {
    ProfileEntry e;
    e.path = resolve_path(base, p.string());
    e.id = fs::path(e.path).stem().string();
    if (!is_identifier(e.id))
      p.fail("the file name '" + e.id + "' is not an identifier (A-Z a-z 0-9 _ -): it names folders and shards");
    if (!profile_ids.insert(e.id).second) p.fail("a second profile named '" + e.id + "'");
    if (!fs::is_regular_file(e.path)) p.fail(e.path + ": no such profile file");
    c.profiles.push_back(std::move(e));
  }
  if (c.profiles.empty()) profiles.fail("give at least one profile");
  c.engine = read_engine(doc.optional_table("engine"), base);
  c.slurm = read_slurm(doc.optional_table("slurm"));
  doc.finish();
  return c;
}

}  // namespace

Result<Campaign> parse_campaign(std::string_view toml_text, const std::string& file) {
  try {
    return read_campaign(parse_toml_text(toml_text, file), file);
  } catch (const ConfigError& e) {
    return make_error(e.what());
  }
}

bool is_identifier(std::string_view text, bool dots, std::size_t max_size) {
  if (text.empty() || text.size() > max_size) return false;
  for (char c : text)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-' && !(dots && c == '.')) return false;
  return true;
}

Result<Campaign> load_campaign(const std::string& path) {
  if (!fs::is_regular_file(path)) return make_error(path + ": cannot read the campaign file");
  try {
    return read_campaign(parse_toml_file(path), path);
  } catch (const ConfigError& e) {
    return make_error(e.what());
  }
}

}  // namespace uvdose::campaign
