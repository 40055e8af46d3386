// Parsing of [station]: required keys, ranges, the IANA zone, and unknown keys rejected.
#include "daemon/config/station_config.hpp"

#include <date/tz.h>

#include <set>
#include <sstream>

namespace uvdose::config {
namespace {

std::string where(const std::string& file, const toml::node& node, const std::string& key) {
  std::ostringstream s;
  s << file << ":" << node.source().begin.line << ": station." << key;
  return s.str();
}

Status read_number(const toml::table& t, const std::string& file, const char* key, double lo, double hi,
                   bool required, double& out) {
  const toml::node* n = t.get(key);
  if (!n) {
    if (!required) return Ok{};
    std::ostringstream s;
    s << file << ":" << t.source().begin.line << ": [station] is missing required key '" << key << "'";
    return make_error(s.str());
  }
  auto v = n->value<double>();
  if (!v) return make_error(where(file, *n, key) + ": expected a number");
  if (*v < lo || *v > hi) {
    std::ostringstream s;
    s << where(file, *n, key) << ": " << *v << " is outside [" << lo << ", " << hi << "]";
    return make_error(s.str());
  }
  out = *v;
  return Ok{};
}

}  // namespace

Result<Station> parse_station(const toml::table& root, const std::string& file) {
  const toml::table* t = root["station"].as_table();
  if (!t) return make_error(file + ": missing table [station]");
  static const std::set<std::string> known = {"name", "latitude_deg", "longitude_deg", "elevation_m",
                                              "timezone", "pressure_hpa", "temperature_c"};
  for (auto&& [key, node] : *t) {
    if (!known.contains(std::string(key.str())))
      return make_error(where(file, node, std::string(key.str())) + ": unknown key");
  }
  Station s;
  if (const toml::node* n = t->get("name")) {
    auto v = n->value<std::string>();
    if (!v) return make_error(where(file, *n, "name") + ": expected a string");
    s.name = *v;
  }
  for (auto [key, lo, hi, required, out] :
       {std::tuple{"latitude_deg", -90.0, 90.0, true, &s.latitude_deg},
        std::tuple{"longitude_deg", -180.0, 180.0, true, &s.longitude_deg},
        std::tuple{"elevation_m", -1000.0, 9000.0, false, &s.elevation_m},
        std::tuple{"pressure_hpa", 1.0, 1200.0, false, &s.pressure_hpa},
        std::tuple{"temperature_c", -90.0, 70.0, false, &s.temperature_c}}) {
    if (auto st = read_number(*t, file, key, lo, hi, required, *out); !st) return st.error();
  }
  if (const toml::node* n = t->get("timezone")) {
    auto v = n->value<std::string>();
    if (!v) return make_error(where(file, *n, "timezone") + ": expected an IANA zone name");
    try {
      date::locate_zone(*v);
    } catch (const std::exception&) {
      return make_error(where(file, *n, "timezone") + ": unknown time zone '" + *v + "'");
    }
    s.timezone = *v;
  }
  return s;
}

Result<Station> load_station(const std::string& path) {
  try {
    toml::table root = toml::parse_file(path);
    return parse_station(root, path);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << path << ":" << e.source().begin.line << ":" << e.source().begin.column << ": " << e.description();
    return make_error(s.str());
  }
}

}  // namespace uvdose::config
